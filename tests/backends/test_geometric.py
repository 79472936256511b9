"""GeometricBackend's own machinery: staging, and simulators without the optional
capabilities (the built-in ones declare them all)."""

from __future__ import annotations

import math

import pytest

from skelcsp.backends import TUCK, World
from skelcsp.backends.geometric import GeometricBackend
from skelcsp.backends.pybullet import PyBulletBackend, PyBulletSimulator
from skelcsp.backends.scene_model import PARKED_BELOW
from skelcsp.backends.simulator import Simulator
from skelcsp.plugins import load_robot
from skelcsp.plugins.testing import HAND, OBJ, ROBOT, BackendContract, contract_scene, facing, side_grasp
from skelcsp.schemas.geometry import Pose


class CountingSimulator(PyBulletSimulator):
    """PyBullet, counting the state writes that reach it."""

    def __init__(self):
        super().__init__()
        self.writes = 0

    def set_base(self, robot, base):
        self.writes += 1
        super().set_base(robot, base)

    def set_arm(self, robot, hand, q):
        self.writes += 1
        super().set_arm(robot, hand, q)

    def set_object_pose(self, name, pose):
        self.writes += 1
        super().set_object_pose(name, pose)


class CountingBackend(GeometricBackend):
    name = "counting"
    simulator_class = CountingSimulator


class PlainSimulator(PyBulletSimulator):
    """PyBullet declaring none of the optional capabilities, recording what it is asked."""

    single_descent_ik = False
    skips_self_collisions = False
    set_object_relative = Simulator.set_object_relative   # the protocol's defaults
    proximity = Simulator.proximity

    def __init__(self):
        super().__init__()
        self.ik_calls: list[dict] = []
        self.collision_calls: list[dict] = []

    def solve_ik(self, robot, hand, target, rng, **kw):
        self.ik_calls.append(kw)
        return super().solve_ik(robot, hand, target, rng, **kw)

    def collisions(self, bodies=None, margin=0.0, ignore=frozenset(), **kw):
        self.collision_calls.append(kw)
        return super().collisions(bodies, margin, ignore, **kw)


class PlainBackend(GeometricBackend):
    name = "plain"
    simulator_class = PlainSimulator


def _robots(scene):
    return {r: load_robot(s.plugin) for r, s in scene.robots.items()}


@pytest.fixture(scope="module")
def scene():
    return contract_scene()


def test_staging_writes_only_what_changes(scene):
    with CountingBackend(scene, _robots(scene)) as b:
        world = World(tuple((n, Pose(scene.body_center(n))) for n in scene.objects))
        b.stage(world, ROBOT, Pose.from_xy_yaw(-1.0, 0.0, 0.0))
        before = b.sim.writes
        b.stage(world, ROBOT, Pose.from_xy_yaw(-1.0, 0.0, 0.0))
        assert b.sim.writes == before
        b.stage(world, ROBOT, Pose.from_xy_yaw(-1.2, 0.0, 0.0))
        assert b.sim.writes == before + 1                    # the base only
        # An IK solve leaves the arm where the solver stopped: the next stage sets it.
        obj = Pose(scene.body_center(OBJ))
        base = facing(obj.xyz[:2], 0.6, math.pi)
        assert b.arm_ik(ROBOT, HAND, base, obj * side_grasp(math.pi)) is not None
        b.stage(world, ROBOT, base)
        writes = b.sim.writes
        b.stage(world, ROBOT, base)
        assert b.sim.writes == writes


def _record_holds(backend) -> int:
    """Assert that every arm and object staging names is where its record says; returns
    how many were checked."""
    from skelcsp.backends._staging import _UNKNOWN

    checked = 0
    for key, value in backend._staging._written.items():
        if value is _UNKNOWN:
            continue
        if key[0] == "arm":
            assert backend.sim.arm_config(key[1], key[2]) == pytest.approx(value, abs=1e-12), key
            checked += 1
        elif key[0] == "object":
            at = backend.sim.object_pose(key[1])
            assert at.xyz[2] < PARKED_BELOW if value is None else at.distance(value)[0] < 1e-6, key
            checked += 1
    return checked


def test_what_staging_remembers_is_what_the_simulator_holds(scene):
    # Staging skips a write its record says changes nothing: after every kind of check,
    # each arm and object it names must be where the record says.
    contract = BackendContract()
    world = World(tuple((n, Pose(scene.body_center(n))) for n in scene.objects))
    obj = Pose(scene.body_center(OBJ))
    front = facing(obj.xyz[:2], 0.6, math.pi)
    grasp = obj * side_grasp(math.pi)
    pre, post = grasp * Pose((0.0, 0.0, -0.1)), Pose((0.0, 0.0, 0.1)) * grasp
    queries = contract.queries(scene) + [
        ("valid_hand_path", contract.holding(world), dict(robot=ROBOT, hand=HAND, base=front,
                                                          start=grasp, goal=post)),
        ("valid_base_path", contract.holding(world), dict(robot=ROBOT, start=front, goal=Pose())),
    ]
    with PyBulletBackend(scene, _robots(scene)) as b:
        for hook, w, kw in queries:
            getattr(b, hook)(w, **kw)
            assert _record_holds(b), hook
        # The straight hand line between two hand poses: IK steps from each waypoint.
        ends = (b.arm_ik(ROBOT, HAND, front, pre), b.arm_ik(ROBOT, HAND, front, grasp))
        assert b._ik.cartesian(ROBOT, HAND, front, pre, grasp, ends)
        assert _record_holds(b)


def test_a_simulator_without_the_optional_capabilities(scene):
    with PlainBackend(scene, _robots(scene)) as b:
        world = World(tuple((n, Pose(scene.body_center(n))) for n in scene.objects))
        obj = Pose(scene.body_center(OBJ))
        front = facing(obj.xyz[:2], 0.6, math.pi)
        grasp = obj * side_grasp(math.pi)
        assert b.graspable_hand_pose(world, robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj,
                                     base=front, hand_pose=grasp)
        held = BackendContract().holding(world)
        post = Pose((0.0, 0.0, 0.1)) * grasp
        assert b.valid_hand_path(held, robot=ROBOT, hand=HAND, base=front, start=post, goal=TUCK)
        assert b.valid_base_path(held, robot=ROBOT, start=front, goal=Pose.from_xy_yaw(-0.5, 0.0, 0.0))
        # IK runs the simulator's own restarts; no query skips self-collisions.
        assert b.sim.ik_calls and all("restarts" not in kw for kw in b.sim.ik_calls)
        assert all("self_collisions" not in kw for kw in b.sim.collision_calls)


def test_the_default_proximity_bisects_collisions(scene):
    """The protocol's proximity, from collisions() alone, finds what PyBullet measures:
    the clearance to 1/1000 of the horizon, the pairs in contact without their depth."""
    with PlainBackend(scene, _robots(scene)) as plain, PyBulletBackend(scene, _robots(scene)) as native:
        world = World(tuple((n, Pose(scene.body_center(n))) for n in scene.objects))
        obj = Pose(scene.body_center(OBJ))
        front = facing(obj.xyz[:2], 0.6, math.pi)
        q = native.arm_ik(ROBOT, HAND, front, obj * side_grasp(math.pi))
        for base, arms in ((front, {HAND: q}), (Pose.from_xy_yaw(1.0, 0.0, math.pi), {})):
            a = plain.proximity(world, robot=ROBOT, base=base, arms=arms, horizon=0.05)
            b = native.proximity(world, robot=ROBOT, base=base, arms=arms, horizon=0.05)
            assert a.clearance == pytest.approx(b.clearance, abs=1e-4)
            assert {p[:2] for p in a.penetrations} == {p[:2] for p in b.penetrations}
            assert all(depth is None for _, _, depth in a.penetrations)


def test_a_simulator_class_must_be_a_simulator(scene):
    class NotOne:
        pass

    class Broken(GeometricBackend):
        name = "broken"
        simulator_class = NotOne

    with pytest.raises(TypeError, match="Simulator"):
        Broken(scene, _robots(scene))
