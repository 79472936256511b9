"""A fake backend for the compiler's unit tests: planar rules instead of a simulator.

A base collides with a plane when its centre is within 0.25 m of the plane's rectangle;
everything else holds unless a test passes a rule for the hook. User-facing paths never
use it: the CLI and end-to-end tests run on a real backend.
"""

from __future__ import annotations

from collections import Counter

from skelcsp.backends.protocol import Verdict


class FakeBackend:
    name = "fake"

    def __init__(self, scene, robots, seed=0, rules=None):
        self.scene = scene
        self.rules = rules or {}
        self.calls = Counter()

    def close(self):
        pass

    def _base_free(self, base):
        x, y = base.xyz[0], base.xyz[1]
        for name, plane in self.scene.planes.items():
            hx, hy = plane.size[0] / 2 + 0.25, plane.size[1] / 2 + 0.25
            if abs(x - plane.center[0]) < hx and abs(y - plane.center[1]) < hy:
                return Verdict.fail(f"base collides with {name}")
        return Verdict.ok()

    def __getattr__(self, hook):
        if hook.startswith("_"):
            raise AttributeError(hook)

        def call(world, **kwargs):
            self.calls[hook] += 1
            if hook in self.rules:
                return self.rules[hook](world, **kwargs)
            if hook in ("reachable_base_pose", "placeable_base_pose"):
                return self._base_free(kwargs["base"])
            return Verdict.ok()
        return call


def fake_robot():
    """A one-hand robot description; the fake backend never loads its URDF."""
    from skelcsp.schemas import RobotDescription

    return RobotDescription(
        name="fake", urdf={"path": "unused.urdf"}, base={"size": (0.5, 0.5, 0.3), "mount": (0, 0, 0.3)},
        hands={"gripper": {"arm_joints": ["j1"], "end_effector": "ee", "opening": 0.08, "tuck": [0.0]}},
        reach_radius=0.85)


def compile_fake(skeleton="examples/table2.yaml", scene="examples/table2-scene.yaml"):
    """Compile a shipped skeleton and scene against the fake robot."""
    from skelcsp.compiler import CompiledProblem
    from skelcsp.compiler._compile import build_model
    from skelcsp.schemas.load import builtin, load_domain, load_scene
    from skelcsp.schemas.skeleton import load_skeleton

    sc = load_scene(builtin(scene))
    domain = load_domain()
    model = build_model(domain, sc, load_skeleton(builtin(skeleton)), {r: fake_robot() for r in sc.robots})
    return CompiledProblem(model, sc, domain)
