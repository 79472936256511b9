"""The contracts: tests every geometry backend, and every simulator, must pass unchanged.

A backend's test module subclasses :class:`BackendContract` and names the backend; a
:class:`~skelcsp.backends.simulator.Simulator` for
:class:`~skelcsp.backends.geometric.GeometricBackend` also subclasses
:class:`SimulatorContract` and names its class::

    from skelcsp.plugins.testing import BackendContract, SimulatorContract

    class TestMyEngine(BackendContract):
        backend_name = "my-engine"          # as registered in skelcsp.backends

    class TestMySimulator(SimulatorContract):
        simulator_class = MySimulator

Everything is built through the plugin registry and asked through the hooks of
:class:`skelcsp.backends.Backend`, on small scenes written here as :class:`Scene`
models: a mobile Panda ``r1`` before ``table1`` with the box ``box1`` on it, and a few
stations away from the table (a pen of walls, a ledge, a wall) for the cases a table
cannot show; for stacking, supports of every shape on a table
(:func:`stacking_scene`); for handing over, the two-armed PR2 (:func:`two_arm_scene`,
skipped without example-robot-data). Hand poses follow the samplers' convention (z approach, horizontal; y
closing, horizontal; x up), so the poses asked are the ones the compiler asks.

The optional helpers ``arm_ik`` and ``hand_pose_at`` (offered by every
:class:`~skelcsp.backends.geometric.GeometricBackend`) are used where a test needs the
configuration behind a verdict; a backend without them skips those checks only. The
simulator contract asks the primitives directly, on the same scene.
"""

from __future__ import annotations

import json
import math
import random
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from skelcsp.backends import TUCK, Backend, Held, Verdict, World
from skelcsp.backends.scene_model import PARKED_BELOW
from skelcsp.backends.simulator import Simulator
from skelcsp.plugins import load_backend, load_robot
from skelcsp.schemas.geometry import Pose, wrap_angle
from skelcsp.schemas.scene import Scene

__all__ = ["BackendContract", "SimulatorContract", "contract_scene", "stacking_scene", "two_arm_scene",
           "make_backend", "side_grasp",
           "facing", "ROBOT", "HAND", "OBJ"]

ROBOT = "r1"
HAND = "gripper"
OBJ = "box1"

# The pen (a goal no base path reaches): four 0.5 m walls around (-1.5, 1.5).
PEN_CENTER = (-1.5, 1.5)
# Station 2 (y = -2): a thin ledge just under a hand pose in the air.
LEDGE_HAND = (0.8, -2.0, 0.761)
# Station 3 (y = +2.5): a wall between the robot and a hand pose.
WALL_HAND = (0.8, 2.5, 0.661)


def side_grasp(theta: float = math.pi, d: float = 0.0, z: float = 0.0) -> Pose:
    """The hand in an object's frame, as the grasp sampler builds it (equation 3): at
    angle ``theta`` around the object's axis, approaching it horizontally, x up."""
    c, s = math.cos(theta), math.sin(theta)
    return Pose.from_matrix([[0.0, -s, -c, d * c],
                             [0.0, c, -s, d * s],
                             [1.0, 0.0, 0.0, z],
                             [0.0, 0.0, 0.0, 1.0]])


def facing(target_xy, distance: float, theta: float) -> Pose:
    """A base pose on a ring around ``target_xy``, facing it (equation 1)."""
    x = target_xy[0] + distance * math.cos(theta)
    y = target_xy[1] + distance * math.sin(theta)
    return Pose.from_xy_yaw(x, y, wrap_angle(theta + math.pi))


def contract_scene() -> Scene:
    cx, cy = PEN_CENTER
    half, t, h = 0.7, 0.1, 0.5
    obstacles = {
        "post": {"shape": "box", "size": [0.06, 0.06, 0.2], "on": "table1", "xy": [0.95, 0.25]},
        "pen_n": {"shape": "box", "size": [2 * half + 2 * t, t, h], "xyz": [cx, cy + half + t / 2, h / 2]},
        "pen_s": {"shape": "box", "size": [2 * half + 2 * t, t, h], "xyz": [cx, cy - half - t / 2, h / 2]},
        "pen_e": {"shape": "box", "size": [t, 2 * half, h], "xyz": [cx + half + t / 2, cy, h / 2]},
        "pen_w": {"shape": "box", "size": [t, 2 * half, h], "xyz": [cx - half - t / 2, cy, h / 2]},
        # Top 4.5 cm under the hand: clear of the empty hand, inside a held box1 (6 cm
        # below its centre).
        "ledge": {"shape": "box", "size": [0.06, 0.12, 0.02],
                  "xyz": [LEDGE_HAND[0], LEDGE_HAND[1], LEDGE_HAND[2] - 0.045 - 0.01]},
        "wall": {"shape": "box", "size": [0.02, 1.0, 1.5], "xyz": [0.65, WALL_HAND[1], 0.75]},
    }
    return Scene.model_validate({
        "robots": {ROBOT: {"plugin": "mobile-panda", "base": [0.0, 0.0, 0.0]}},
        "planes": {"table1": {"center": [1.0, 0.0], "size": [0.6, 0.8], "height": 0.6}},
        "objects": {OBJ: {"shape": "box", "size": [0.05, 0.05, 0.12], "on": "table1", "xy": [0.8, 0.0]},
                    "wide": {"shape": "box", "size": [0.1, 0.1, 0.1], "on": "table1", "xy": [1.15, -0.25]}},
        "obstacles": obstacles,
    })


def stacking_scene() -> Scene:
    """A block and the supports it may or may not stack on: a slab (a box wider than it),
    a can (a standing cylinder wider than it), a peg (too narrow) and a ball."""
    def on(shape, size, xy):
        return {"shape": shape, "size": size, "on": "table1", "xy": xy}
    return Scene.model_validate({
        "robots": {ROBOT: {"plugin": "mobile-panda", "base": [0.0, 0.0, 0.0]}},
        "planes": {"table1": {"center": [1.0, 0.0], "size": [0.6, 0.8], "height": 0.6}},
        "objects": {"block": on("box", [0.05, 0.05, 0.1], [0.8, 0.3]),
                    "slab": on("box", [0.1, 0.1, 0.1], [0.9, 0.0]),
                    "can": on("cylinder", [0.09, 0.1], [1.1, 0.2]),
                    "peg": on("box", [0.03, 0.03, 0.1], [0.9, -0.25]),
                    "ball": on("sphere", [0.08], [1.1, -0.2])},
    })


#: The two-armed robot's name in :func:`two_arm_scene`, its hands and the object they pass.
TWO_ARMS, GIVER, RECEIVER, BOTTLE = "r2", "rgripper", "lgripper", "bottle"


def two_arm_scene() -> Scene:
    """The PR2 at the origin and a flat bottle (5 x 10 x 20 cm) standing out of its way."""
    return Scene.model_validate({
        "robots": {TWO_ARMS: {"plugin": "pr2", "base": [0.0, 0.0, 0.0]}},
        "objects": {BOTTLE: {"shape": "box", "size": [0.05, 0.1, 0.2], "xyz": [3.0, 3.0, 0.101]}},
    })


def make_backend(name: str, seed: int = 0, scene: Scene | None = None):
    scene = scene or contract_scene()
    cls = load_backend(name)
    return cls(scene, {r: load_robot(s.plugin) for r, s in scene.robots.items()}, seed=seed)


def short(verdict: Verdict) -> bool:
    """A reason fit for one line of an explanation."""
    return 0 < len(verdict.reason) <= 120 and "\n" not in verdict.reason


class BackendContract:
    """Subclass and set ``backend_name``; every test must pass unchanged."""

    backend_name: str = ""

    # -- fixtures ---------------------------------------------------------------------
    @pytest.fixture(scope="class")
    @classmethod
    def backend(cls):
        b = make_backend(cls.backend_name)
        yield b
        b.close()

    @pytest.fixture(scope="class")
    @classmethod
    def scene(cls):
        return contract_scene()

    @pytest.fixture(scope="class")
    @classmethod
    def world(cls, scene):
        """Every object where the scene puts it, nothing held."""
        return World(tuple((n, Pose(scene.body_center(n))) for n in scene.objects))

    @pytest.fixture(scope="class")
    @classmethod
    def obj_pose(cls, scene):
        return Pose(scene.body_center(OBJ))

    @pytest.fixture(scope="class")
    @classmethod
    def front(cls, obj_pose):
        """The base on the 0.6 m ring in front of box1, facing it."""
        return facing(obj_pose.xyz[:2], 0.6, math.pi)

    @pytest.fixture(scope="class")
    @classmethod
    def grasp(cls, obj_pose):
        """The side grasp of box1 from the robot's side (theta = 180 deg)."""
        return obj_pose * side_grasp(math.pi)

    def holding(self, world: World, grasp_rel: Pose | None = None) -> World:
        """``world`` with box1 held by the gripper with ``grasp_rel`` (hand in object)."""
        rel = grasp_rel if grasp_rel is not None else side_grasp(math.pi)
        return World(tuple((n, p) for n, p in world.objects if n != OBJ), (Held(HAND, OBJ, rel),))

    # -- the backend itself -------------------------------------------------------------
    def test_is_a_backend_with_a_name(self, backend):
        assert isinstance(backend, Backend)
        assert backend.name == self.backend_name

    def test_close_is_idempotent(self):
        b = make_backend(self.backend_name)
        b.close()
        b.close()

    # -- base poses ---------------------------------------------------------------------
    def test_base_inside_the_table_fails_naming_it(self, backend, world, obj_pose):
        v = backend.reachable_base_pose(world, robot=ROBOT, obj=OBJ, obj_pose=obj_pose,
                                        base=Pose.from_xy_yaw(1.0, 0.0, math.pi))
        assert not v and short(v)
        assert "table1" in v.reason

    def test_base_in_free_space_near_the_object_holds(self, backend, world, obj_pose, front):
        assert backend.reachable_base_pose(world, robot=ROBOT, obj=OBJ, obj_pose=obj_pose, base=front)
        diagonal = facing(obj_pose.xyz[:2], 0.75, 0.75 * math.pi)
        assert backend.reachable_base_pose(world, robot=ROBOT, obj=OBJ, obj_pose=obj_pose, base=diagonal)

    def test_base_far_from_the_object_is_out_of_reach(self, backend, world, obj_pose):
        v = backend.reachable_base_pose(world, robot=ROBOT, obj=OBJ, obj_pose=obj_pose,
                                        base=Pose.from_xy_yaw(-0.8, 0.0, 0.0))
        assert not v and short(v)
        assert "reach" in v.reason

    def test_placeable_base_pose_needs_the_plane_within_reach(self, backend, world):
        held = self.holding(world)
        near = facing((1.0, 0.0), 0.6, math.pi)
        assert backend.placeable_base_pose(held, robot=ROBOT, obj=OBJ, plane="table1", base=near)
        far = Pose.from_xy_yaw(-1.0, -1.0, 0.0)
        v = backend.placeable_base_pose(held, robot=ROBOT, obj=OBJ, plane="table1", base=far)
        assert not v and "reach" in v.reason and short(v)

    # -- grasps -------------------------------------------------------------------------
    def test_grasp_in_front_holds_and_its_ik_reaches_the_pose(self, backend, world, obj_pose, front, grasp):
        v = backend.graspable_hand_pose(world, robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose,
                                        base=front, hand_pose=grasp)
        assert v, v.reason
        if not hasattr(backend, "arm_ik"):
            pytest.skip(f"{self.backend_name} offers no arm_ik helper")
        q = backend.arm_ik(ROBOT, HAND, front, grasp)
        assert q is not None and len(q) == 7
        reached = backend.hand_pose_at(ROBOT, HAND, front, q)
        dist, ang = reached.distance(grasp)
        assert dist <= 1e-3 + 1e-6 and ang <= 0.01 + 1e-6

    def test_unreachable_grasp_fails(self, backend, world, obj_pose, grasp):
        far = Pose.from_xy_yaw(-0.6, 0.0, 0.0)
        v = backend.graspable_hand_pose(world, robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose,
                                        base=far, hand_pose=grasp)
        assert not v and short(v)
        assert "IK" in v.reason

    def test_object_wider_than_the_opening_fails(self, backend, world, scene):
        wide = Pose(scene.body_center("wide"))
        base = facing(wide.xyz[:2], 0.75, -0.75 * math.pi)
        v = backend.graspable_hand_pose(world, robot=ROBOT, hand=HAND, obj="wide", obj_pose=wide,
                                        base=base, hand_pose=wide * side_grasp(-0.75 * math.pi))
        assert not v and "wide" in v.reason and short(v)

    def test_hand_beside_the_object_does_not_grasp_it(self, backend, world, obj_pose, front):
        beside = obj_pose * Pose((0.0, 0.0, 0.1)) * side_grasp(math.pi)
        v = backend.graspable_hand_pose(world, robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose,
                                        base=front, hand_pose=beside)
        assert not v and short(v)

    def test_pregrasp_is_the_grasp_backed_off(self, backend, world, obj_pose, front, grasp):
        args = dict(robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose, base=front, grasp=grasp)
        assert backend.pregraspable_hand_pose(world, hand_pose=grasp * Pose((0.0, 0.0, -0.1)), **args)
        for wrong in (grasp * Pose((0.0, 0.03, -0.1)),            # sideways
                      grasp * Pose((0.0, 0.0, 0.05)),             # further in, not back
                      Pose((0.0, 0.0, 0.1)) * grasp,              # lifted
                      grasp * Pose.from_axis_angle((0, 0, 1), 0.3, (0.0, 0.0, -0.1))):  # turned
            v = backend.pregraspable_hand_pose(world, hand_pose=wrong, **args)
            assert not v and short(v)

    def test_postgrasp_is_the_grasp_lifted_carrying_the_object(self, backend, world, obj_pose, front, grasp):
        args = dict(robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose, base=front, grasp=grasp)
        assert backend.postgraspable_hand_pose(world, hand_pose=Pose((0.0, 0.0, 0.1)) * grasp, **args)
        v = backend.postgraspable_hand_pose(world, hand_pose=grasp * Pose((0.0, 0.0, -0.1)), **args)
        assert not v and short(v)

    # -- placements ---------------------------------------------------------------------
    def test_placement_on_the_table_holds(self, backend, world, scene):
        z = scene.body_center(OBJ)[2]
        assert backend.placeable_object_pose(world, obj=OBJ, plane="table1",
                                             obj_pose=Pose.from_xy_yaw(1.1, 0.1, 0.4, z=z))

    def test_placement_off_the_table_or_floating_fails(self, backend, world, scene):
        z = scene.body_center(OBJ)[2]
        off = backend.placeable_object_pose(world, obj=OBJ, plane="table1", obj_pose=Pose((0.2, 0.0, z)))
        assert not off and short(off)
        edge = backend.placeable_object_pose(world, obj=OBJ, plane="table1", obj_pose=Pose((1.29, 0.0, z)))
        assert not edge and short(edge)
        floating = backend.placeable_object_pose(world, obj=OBJ, plane="table1", obj_pose=Pose((1.1, 0.1, z + 0.1)))
        assert not floating and short(floating)

    def test_placement_overlapping_an_obstacle_fails_naming_it(self, backend, world, scene):
        z = scene.body_center(OBJ)[2]
        v = backend.placeable_object_pose(world, obj=OBJ, plane="table1", obj_pose=Pose((0.95, 0.23, z)))
        assert not v and "post" in v.reason and short(v)
        w = backend.placeable_object_pose(world, obj=OBJ, plane="table1", obj_pose=Pose((1.15, -0.22, z)))
        assert not w and "wide" in w.reason

    def test_place_lower_retract_relations(self, backend, world, scene):
        z = scene.body_center(OBJ)[2]
        target = Pose((0.85, -0.1, z))
        base = facing(target.xyz[:2], 0.6, math.pi)
        held = self.holding(world)
        place = target * side_grasp(math.pi)
        args = dict(robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=target, base=base)
        assert backend.placeable_hand_pose(held, hand_pose=place, **args)
        # The held grasp would put the object 3 cm beside the placement.
        v = backend.placeable_hand_pose(held, hand_pose=place * Pose((0.0, 0.03, 0.0)), **args)
        assert not v and short(v)
        assert backend.lowerable_hand_pose(held, place=place, hand_pose=Pose((0.0, 0.0, 0.1)) * place, **args)
        v = backend.lowerable_hand_pose(held, place=place, hand_pose=place * Pose((0.0, 0.0, -0.1)), **args)
        assert not v and short(v)
        placed = World(held.objects + ((OBJ, target),))
        assert backend.retractable_hand_pose(placed, place=place, hand_pose=place * Pose((0.0, 0.0, -0.1)), **args)
        v = backend.retractable_hand_pose(placed, place=place, hand_pose=Pose((0.0, 0.0, 0.1)) * place, **args)
        assert not v and short(v)

    # -- stacking -----------------------------------------------------------------------
    @pytest.fixture(scope="class")
    @classmethod
    def stacking(cls):
        b = make_backend(cls.backend_name, scene=stacking_scene())
        yield b
        b.close()

    @staticmethod
    def on_top(scene: Scene, support: str, support_pose: Pose | None = None, dx: float = 0.0,
               dz: float = 0.0) -> tuple[World, Pose, Pose]:
        """The world of the stacking scene, the support's pose and the block's pose
        resting centred on its top (moved by ``dx`` along x, ``dz`` up)."""
        under = scene.objects[support]
        pose = support_pose or Pose(scene.body_center(support))
        top = pose * Pose((dx, 0.0, under.height / 2 + scene.objects["block"].height / 2 + 0.001 + dz))
        objects = tuple((n, pose if n == support else Pose(scene.body_center(n))) for n in scene.objects)
        return World(objects), pose, top

    def test_a_block_rests_on_a_flat_top_wide_enough(self, stacking):
        scene = stacking_scene()
        for support in ("slab", "can"):
            world, pose, top = self.on_top(scene, support)
            v = stacking.stackable_object_pose(world, obj="block", support=support, support_pose=pose, obj_pose=top)
            assert v, (support, v.reason)

    def test_a_top_too_small_or_not_flat_is_refused_saying_so(self, stacking):
        scene = stacking_scene()
        world, pose, top = self.on_top(scene, "peg")
        v = stacking.stackable_object_pose(world, obj="block", support="peg", support_pose=pose, obj_pose=top)
        assert not v and "too small" in v.reason and "peg" in v.reason and short(v)
        world, pose, top = self.on_top(scene, "ball")
        v = stacking.stackable_object_pose(world, obj="block", support="ball", support_pose=pose, obj_pose=top)
        assert not v and "flat" in v.reason and "sphere" in v.reason and short(v)

    def test_a_block_overhanging_floating_or_sunk_on_a_top_fails(self, stacking):
        scene = stacking_scene()
        args = dict(obj="block", support="slab")
        for dx, dz, word in ((0.04, 0.0, "overhangs"), (0.0, 0.02, "does not rest"), (0.0, -0.01, "sinks")):
            world, pose, top = self.on_top(scene, "slab", dx=dx, dz=dz)
            v = stacking.stackable_object_pose(world, support_pose=pose, obj_pose=top, **args)
            assert not v and word in v.reason and short(v), (dx, dz, v.reason)

    def test_stacking_follows_the_support_and_sees_other_objects(self, stacking):
        scene = stacking_scene()
        moved = Pose.from_xy_yaw(1.15, -0.05, 0.5, z=scene.body_center("slab")[2])
        world, pose, top = self.on_top(scene, "slab", support_pose=moved)
        assert stacking.stackable_object_pose(world, obj="block", support="slab", support_pose=pose, obj_pose=top)
        # Where the slab stood before, the block has nothing under it.
        _, _, old = self.on_top(scene, "slab")
        v = stacking.stackable_object_pose(world, obj="block", support="slab", support_pose=pose, obj_pose=old)
        assert not v and short(v)
        # The peg standing on the slab's top is in the way.
        crowded = World(tuple((n, top * Pose((0.03, 0.0, 0.0)) if n == "peg" else p) for n, p in world.objects))
        v = stacking.stackable_object_pose(crowded, obj="block", support="slab", support_pose=pose, obj_pose=top)
        assert not v and "peg" in v.reason and short(v)

    # -- handing over -----------------------------------------------------------------
    @pytest.fixture(scope="class")
    @classmethod
    def two_arms(cls):
        from skelcsp.backends.robot_files import package_installed

        if not package_installed("example-robot-data"):
            pytest.skip("needs example-robot-data (the PR2): pip install 'skelcsp[robots]'")
        b = make_backend(cls.backend_name, scene=two_arm_scene())
        yield b
        b.close()

    @staticmethod
    def exchange() -> tuple[World, Pose, Pose, Pose, Pose]:
        """The bottle held out by the right gripper before the PR2's chest (on the -y
        face, 5 cm below the middle), where the left one takes it (on the +y face, 5 cm
        above, wrist rolled): world, object pose, giving and taking hand poses, and the
        grasp the giver holds."""
        roll = Pose.from_axis_angle((0, 0, 1), math.pi)
        grasp = side_grasp(3 * math.pi / 2, z=-0.05)
        obj = Pose.from_xy_yaw(0.45, -0.15, 0.0, z=1.0)
        world = World((), (Held(GIVER, BOTTLE, grasp),))
        return world, obj, obj * grasp, obj * side_grasp(math.pi / 2, z=0.05) * roll, grasp

    def test_exchange_pose_before_the_chest_holds_inside_the_robot_or_far_fails(self, two_arms):
        world, obj, _, _, _ = self.exchange()
        args = dict(robot=TWO_ARMS, obj=BOTTLE, base=Pose())
        assert two_arms.exchangeable_object_pose(world, obj_pose=obj, **args)
        v = two_arms.exchangeable_object_pose(world, obj_pose=Pose((0.0, -0.1, 1.0)), **args)
        assert not v and "collides" in v.reason and short(v)
        v = two_arms.exchangeable_object_pose(world, obj_pose=Pose((2.0, 0.0, 1.0)), **args)
        assert not v and "reach" in v.reason and short(v)

    def test_two_hands_hold_the_bottle_at_one_pose_and_their_arms_must_not_collide(self, two_arms):
        world, obj, give, take, _ = self.exchange()
        args = dict(robot=TWO_ARMS, hand=GIVER, receiver=RECEIVER, obj=BOTTLE, obj_pose=obj, base=Pose())
        v = two_arms.givable_hand_pose(world, take=take, hand_pose=give, **args)
        assert v, v.reason
        # The left gripper where the right one holds: the two grippers collide.
        same = obj * side_grasp(math.pi / 2, z=-0.05) * Pose.from_axis_angle((0, 0, 1), math.pi)
        v = two_arms.givable_hand_pose(world, take=same, hand_pose=give, **args)
        assert not v and "r2/l_" in v.reason and "r2/r_" in v.reason and short(v)
        # The giving hand must hold the bottle at the exchange pose with its grasp.
        v = two_arms.givable_hand_pose(world, take=take, hand_pose=give * Pose((0.0, 0.03, 0.0)), **args)
        assert not v and "away" in v.reason and short(v)
        v = two_arms.givable_hand_pose(world, take=take, hand_pose=give, **{**args, "base": Pose.from_xy_yaw(-1.0, 0, 0)})
        assert not v and "IK" in v.reason and short(v)

    def test_an_arm_moves_beside_the_other_held_out(self, two_arms):
        world, obj, give, take, grasp = self.exchange()
        args = dict(robot=TWO_ARMS, base=Pose())
        assert two_arms.valid_hand_path(world, hand=GIVER, start=TUCK, goal=give, **args)
        # Up to the taking pose backed off (a straight motion: no sampling planner, whose
        # answer within its time limit depends on the machine's load).
        v = two_arms.valid_hand_path_beside(world, other=GIVER, other_pose=give, hand=RECEIVER, start=TUCK,
                                            goal=take * Pose((0.0, 0.0, -0.1)), **args)
        assert v, v.reason
        # Into the giver's grip: blocked by the giving arm held out, free with it tucked.
        same = obj * side_grasp(math.pi / 2, z=-0.05) * Pose.from_axis_angle((0, 0, 1), math.pi)
        v = two_arms.valid_hand_path_beside(world, other=GIVER, other_pose=give, hand=RECEIVER, start=TUCK,
                                            goal=same, **args)
        assert not v and "collides" in v.reason
        assert two_arms.valid_hand_path(world, hand=RECEIVER, start=TUCK, goal=same, **args)

    # -- carrying upright -------------------------------------------------------------------
    def test_a_side_grasp_has_an_upright_carry(self, backend, world, obj_pose, grasp):
        v = backend.upright_carry(world, robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose, grasp=grasp)
        assert v, v.reason
        if not hasattr(backend, "travel_arm"):
            pytest.skip(f"{self.backend_name} offers no travel_arm helper")
        held = self.holding(world)
        q = backend.travel_arm(held, ROBOT, HAND)
        carried = backend.hand_pose_at(ROBOT, HAND, Pose(), q) * side_grasp(math.pi).inverse()
        # box1's z axis within 15 degrees (its default tilt bound) of the vertical.
        assert carried.rotation()[2, 2] >= math.cos(math.radians(15.0))
        assert backend.travel_arm(world, ROBOT, HAND) == tuple(load_robot("mobile-panda").hands[HAND].tuck)

    def test_a_hand_path_that_would_tip_the_held_object_fails(self, backend, world, front, grasp):
        held = self.holding(world)
        post = Pose((0.0, 0.0, 0.1)) * grasp
        # The same hand position, the hand rolled a quarter turn about its approach: box1
        # would lie on its side, beyond its 15 degree bound.
        rolled = post * Pose.from_axis_angle((0, 0, 1), math.pi / 2)
        v = backend.valid_hand_path(held, robot=ROBOT, hand=HAND, base=front, start=post, goal=rolled)
        assert not v and short(v)
        assert OBJ in v.reason and "tilt" in v.reason

    # -- paths --------------------------------------------------------------------------
    def test_base_path_through_free_space_holds(self, backend, world, front):
        assert backend.valid_base_path(world, robot=ROBOT, start=Pose(), goal=front)
        # Around the table, to its far side.
        assert backend.valid_base_path(world, robot=ROBOT, start=Pose(), goal=facing((1.0, 0.0), 0.8, 0.0))

    def test_base_path_into_a_walled_pen_fails(self, backend, world):
        inside = Pose.from_xy_yaw(*PEN_CENTER, 0.0)
        v = backend.valid_base_path(world, robot=ROBOT, start=Pose(), goal=inside)
        assert not v and short(v)
        # The goal itself is free: the walls, not the pose, make it infeasible.
        assert not v.reason.startswith("goal")

    def test_base_path_into_the_table_fails_naming_it(self, backend, world):
        v = backend.valid_base_path(world, robot=ROBOT, start=Pose(), goal=Pose.from_xy_yaw(1.0, 0.0, 0.0))
        assert not v and "table1" in v.reason and short(v)

    def test_hand_paths_of_a_pick_up_hold(self, backend, world, front, grasp):
        pre = grasp * Pose((0.0, 0.0, -0.1))
        post = Pose((0.0, 0.0, 0.1)) * grasp
        held = self.holding(world)
        for w, start, goal in ((world, TUCK, pre), (world, pre, grasp), (held, grasp, post), (held, post, TUCK)):
            v = backend.valid_hand_path(w, robot=ROBOT, hand=HAND, base=front, start=start, goal=goal)
            assert v, (start, goal, v.reason)

    def test_hand_path_through_a_wall_fails_naming_it(self, backend, world):
        base = Pose.from_xy_yaw(0.2, WALL_HAND[1], 0.0)
        goal = Pose(WALL_HAND) * side_grasp(math.pi)
        v = backend.valid_hand_path(world, robot=ROBOT, hand=HAND, base=base, start=TUCK, goal=goal)
        assert not v and "wall" in v.reason and short(v)

    def test_held_object_collides_where_the_empty_hand_passes(self, backend, world):
        base = Pose.from_xy_yaw(0.2, LEDGE_HAND[1], 0.0)
        goal = Pose(LEDGE_HAND) * side_grasp(math.pi)
        empty = backend.valid_hand_path(world, robot=ROBOT, hand=HAND, base=base, start=TUCK, goal=goal)
        assert empty, empty.reason
        carrying = backend.valid_hand_path(self.holding(world), robot=ROBOT, hand=HAND, base=base,
                                           start=TUCK, goal=goal)
        assert not carrying and short(carrying)
        assert OBJ in carrying.reason and "ledge" in carrying.reason
        # The tucked arm carries the object clear of its own body and base.
        assert backend.placeable_base_pose(self.holding(world), robot=ROBOT, obj=OBJ, plane="table1",
                                           base=facing((1.0, 0.0), 0.6, math.pi))

    def test_path_verdicts_carry_their_path_from_start_to_goal(self, backend, world, obj_pose, front, grasp):
        v = backend.valid_base_path(world, robot=ROBOT, start=Pose(), goal=front)
        assert v, v.reason
        if v.path is None:
            pytest.skip(f"{self.backend_name} returns no paths")
        assert v.path[0] == pytest.approx((0.0, 0.0, 0.0), abs=1e-6)
        assert v.path[-1] == pytest.approx((front.xyz[0], front.xyz[1], front.yaw), abs=1e-6)
        pre = grasp * Pose((0.0, 0.0, -0.1))
        h = backend.valid_hand_path(world, robot=ROBOT, hand=HAND, base=front, start=TUCK, goal=pre)
        assert h and len(h.path[0]) == 7 and len(h.resolution) == 7
        if hasattr(backend, "arm_ik"):
            assert h.path[0] == pytest.approx(backend.arm_ik(ROBOT, HAND, front, TUCK))
            assert h.path[-1] == pytest.approx(backend.arm_ik(ROBOT, HAND, front, pre))
            g = backend.graspable_hand_pose(world, robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose,
                                            base=front, hand_pose=grasp)
            assert g.configuration == pytest.approx(backend.arm_ik(ROBOT, HAND, front, grasp))

    def test_proximity_replays_joint_values_without_ik(self, backend, world, front, grasp):
        if not callable(getattr(type(backend), "proximity", None)) or not hasattr(backend, "arm_ik"):
            pytest.skip(f"{self.backend_name} offers no proximity or arm_ik")
        q = backend.arm_ik(ROBOT, HAND, front, grasp)
        at_grasp = backend.proximity(world, robot=ROBOT, base=front, arms={HAND: q})
        # The open fingers around box1: close to it, touching nothing.
        assert at_grasp.penetrations == () and 0.0 < at_grasp.clearance < 0.05
        inside = backend.proximity(world, robot=ROBOT, base=Pose.from_xy_yaw(1.0, 0.0, math.pi), arms={})
        assert inside.clearance == 0.0
        assert any("table1" in (a, b) and (depth is None or depth > 0) for a, b, depth in inside.penetrations)
        # Held at the grasp, box1 is part of what is measured: 1 mm above the table.
        carrying = backend.proximity(self.holding(world), robot=ROBOT, base=front, arms={HAND: q})
        assert carrying.penetrations == () and carrying.clearance < 0.002
        assert set(carrying.nearest) == {OBJ, "table1"}

    # -- determinism --------------------------------------------------------------------
    def queries(self, scene):
        """A fixed list of (hook, world, kwargs) covering every kind of check."""
        world = World(tuple((n, Pose(scene.body_center(n))) for n in scene.objects))
        obj_pose = Pose(scene.body_center(OBJ))
        front = facing(obj_pose.xyz[:2], 0.6, math.pi)
        diag = facing(obj_pose.xyz[:2], 0.6, 0.75 * math.pi)
        g = obj_pose * side_grasp(0.75 * math.pi)
        pre = g * Pose((0.0, 0.0, -0.05))
        return [
            ("reachable_base_pose", world, dict(robot=ROBOT, obj=OBJ, obj_pose=obj_pose, base=diag)),
            ("graspable_hand_pose", world, dict(robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose,
                                                base=diag, hand_pose=g)),
            ("pregraspable_hand_pose", world, dict(robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose,
                                                   base=diag, grasp=g, hand_pose=pre)),
            ("valid_hand_path", world, dict(robot=ROBOT, hand=HAND, base=diag, start=TUCK, goal=pre)),
            ("valid_base_path", world, dict(robot=ROBOT, start=Pose(), goal=front)),
            ("graspable_hand_pose", world, dict(robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose,
                                                base=front, hand_pose=obj_pose * side_grasp(0.0))),
        ]

    def test_same_query_same_verdict_whatever_came_before(self, backend, scene, world, obj_pose, front, grasp):
        qs = self.queries(scene)
        fresh = make_backend(self.backend_name)
        try:
            # The class backend has answered other tests' queries by now; the fresh one
            # answers some unrelated ones first, and in reverse order.
            fresh.graspable_hand_pose(world, robot=ROBOT, hand=HAND, obj=OBJ, obj_pose=obj_pose,
                                      base=front, hand_pose=grasp)
            fresh.valid_hand_path(world, robot=ROBOT, hand=HAND, base=front, start=TUCK,
                                  goal=grasp * Pose((0.0, 0.0, -0.1)))
            answers = {i: getattr(fresh, h)(w, **kw) for i, (h, w, kw) in reversed(list(enumerate(qs)))}
            for i, (h, w, kw) in enumerate(qs):
                assert getattr(backend, h)(w, **kw) == answers[i], h
                assert getattr(backend, h)(w, **kw) == answers[i], h   # and asked again
            if hasattr(backend, "arm_ik"):
                g = qs[1][2]["hand_pose"]
                assert backend.arm_ik(ROBOT, HAND, qs[1][2]["base"], g) == fresh.arm_ik(ROBOT, HAND, qs[1][2]["base"], g)
        finally:
            fresh.close()

    def test_same_seed_same_answers_in_another_process(self, scene):
        code = textwrap.dedent(f"""
            import json, sys
            from skelcsp.plugins.testing import BackendContract, make_backend, contract_scene
            scene = contract_scene()
            b = make_backend({self.backend_name!r}, seed=3)
            out = []
            for hook, world, kw in BackendContract().queries(scene):
                v = getattr(b, hook)(world, **kw)
                out.append([hook, v.holds, v.reason])
            if hasattr(b, "arm_ik"):
                q = b.arm_ik("r1", "gripper", BackendContract().queries(scene)[1][2]["base"],
                             BackendContract().queries(scene)[1][2]["hand_pose"])
                out.append(None if q is None else [round(x, 9) for x in q])
            b.close()
            print(json.dumps(out))
        """)
        runs = []
        for _ in range(2):
            done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
            assert done.returncode == 0, done.stderr
            runs.append(json.loads(done.stdout.strip().splitlines()[-1]))
        assert runs[0] == runs[1]


class SimulatorContract:
    """Subclass and set ``simulator_class``; every test must pass unchanged.

    Each test gets a fresh simulator with :func:`contract_scene` loaded (the mobile Panda
    ``r1`` at the origin, tucked) and asks only the
    :class:`~skelcsp.backends.simulator.Simulator` primitives; the optional capabilities
    are tested when the class declares them. ``arm_config`` and ``object_pose``, where a
    simulator offers them, are read back too.
    """

    simulator_class: type | None = None

    @pytest.fixture(scope="class")
    @classmethod
    def desc(cls):
        return load_robot("mobile-panda")

    @pytest.fixture()
    def sim(self, desc):
        s = self.simulator_class()
        s.load(contract_scene(), {ROBOT: desc})
        yield s
        s.close()

    # -- the simulator itself ---------------------------------------------------------
    def test_is_a_simulator(self, sim):
        assert isinstance(sim, Simulator)

    def test_close_is_idempotent(self, desc):
        s = self.simulator_class()
        s.load(contract_scene(), {ROBOT: desc})
        s.close()
        s.close()

    def test_initial_state_is_tucked_and_collision_free(self, sim, desc):
        tucked = sim.end_effector(ROBOT, HAND)
        sim.set_arm(ROBOT, HAND, [0.0] * len(desc.hands[HAND].tuck))
        sim.set_arm(ROBOT, HAND, desc.hands[HAND].tuck)
        assert sim.end_effector(ROBOT, HAND) == tucked
        if hasattr(sim, "arm_config"):
            assert sim.arm_config(ROBOT, HAND) == pytest.approx(desc.hands[HAND].tuck)
        assert sim.collisions([ROBOT]) == []
        assert sim.collisions([ROBOT], margin=0.01) == []

    # -- kinematics -------------------------------------------------------------------
    def test_ik_round_trip_respects_limits(self, sim, desc):
        sim.set_base(ROBOT, Pose.from_xy_yaw(0.3, -0.2, 0.4))
        limits = sim.arm_limits(ROBOT, HAND)
        assert len(limits) == len(desc.hands[HAND].arm_joints) and all(lo < hi for lo, hi in limits)
        rng = random.Random(1)
        solved = 0
        for k in range(30):
            sim.set_arm(ROBOT, HAND, [rng.uniform(lo, hi) for lo, hi in limits])
            target = sim.end_effector(ROBOT, HAND)
            sim.set_arm(ROBOT, HAND, desc.hands[HAND].tuck)
            found = sim.solve_ik(ROBOT, HAND, target, random.Random(k))
            if found is None:
                continue
            solved += 1
            assert all(lo <= v <= hi for v, (lo, hi) in zip(found, limits))
            # Left at the solution, which forward kinematics verifies.
            dist, ang = sim.end_effector(ROBOT, HAND).distance(target)
            assert dist <= 1e-3 + 1e-6 and ang <= 0.01 + 1e-5
            if hasattr(sim, "arm_config"):
                assert sim.arm_config(ROBOT, HAND) == pytest.approx(found)
        assert solved >= 27

    def test_end_effector_rotation_is_the_end_effector_pose_s(self, sim, desc):
        rng = random.Random(3)
        sim.set_base(ROBOT, Pose.from_xy_yaw(0.3, -0.2, 0.4))
        for _ in range(5):
            sim.set_arm(ROBOT, HAND, [rng.uniform(lo, hi) for lo, hi in sim.arm_limits(ROBOT, HAND)])
            assert np.allclose(sim.end_effector_rotation(ROBOT, HAND), sim.end_effector(ROBOT, HAND).rotation(),
                               atol=1e-5)

    def test_ik_is_a_function_of_start_target_and_rng(self, sim, desc):
        sim.set_arm(ROBOT, HAND, [0.3, -0.2, 0.1, -2.0, 0.2, 1.9, 0.5])
        target = sim.end_effector(ROBOT, HAND)
        answers = []
        for _ in range(2):
            sim.set_arm(ROBOT, HAND, desc.hands[HAND].tuck)
            answers.append(sim.solve_ik(ROBOT, HAND, target, random.Random(42)))
        assert answers[0] is not None and answers[0] == answers[1]

    def test_ik_out_of_reach_fails_and_restores_the_arm(self, sim, desc):
        sim.set_arm(ROBOT, HAND, desc.hands[HAND].tuck)
        before = sim.end_effector(ROBOT, HAND)
        assert sim.solve_ik(ROBOT, HAND, Pose((5.0, 0.0, 1.0)), random.Random(0), restarts=2) is None
        assert sim.end_effector(ROBOT, HAND) == before

    def test_single_descent_ik_starts_from_the_arm(self, sim, desc):
        if not self.simulator_class.single_descent_ik:
            pytest.skip("the simulator declares no single-descent IK")
        # A target a little off the tuck: one descent from the tuck lands next to it.
        sim.set_arm(ROBOT, HAND, desc.hands[HAND].tuck)
        target = sim.end_effector(ROBOT, HAND) * Pose((0.0, 0.0, -0.02))
        q = sim.solve_ik(ROBOT, HAND, target, random.Random(0), restarts=0)
        assert q is not None
        assert max(abs(a - b) for a, b in zip(q, desc.hands[HAND].tuck)) < 0.3

    # -- collisions -------------------------------------------------------------------
    def test_table_legs_collide(self, sim):
        base = f"{ROBOT}/base"
        # Under the top's middle the low base box is free, and the arm hits the top; at
        # a corner the box hits a leg.
        sim.set_base(ROBOT, Pose.from_xy_yaw(1.0, 0.0, 0.0))
        assert (base, "table1") not in sim.collisions([base])
        assert any("table1" in pair for pair in sim.collisions([ROBOT]))
        sim.set_base(ROBOT, Pose.from_xy_yaw(0.7, 0.4, 0.0))
        assert sim.collisions([base]) == [(base, "table1")]

    def test_margin_is_a_distance_and_resting_objects_touch_nothing(self, sim):
        sim.set_base(ROBOT, Pose.from_xy_yaw(-3.0, -3.0, 0.0))
        # Objects stand 1 mm above the table top: within a 2 mm margin, not in contact.
        assert ("box1", "table1") not in sim.collisions(["box1"])
        assert ("box1", "table1") in sim.collisions(["box1"], margin=0.002)
        assert ("box1", "table1") not in sim.collisions(["box1"], margin=0.0005)
        # The base box's +x face 5 mm from the pen's west wall (its far side at x = -2.3).
        wall_x = PEN_CENTER[0] - 0.7 - 0.1
        sim.set_base(ROBOT, Pose.from_xy_yaw(wall_x - 0.25 - 0.005, PEN_CENTER[1], 0.0))
        pair = ("pen_w", f"{ROBOT}/base")
        assert sim.collisions([ROBOT]) == []
        assert sim.collisions([ROBOT], margin=0.004) == []
        assert sim.collisions([ROBOT], margin=0.006) == [pair]
        assert sim.collisions([ROBOT], margin=0.006, ignore=frozenset({frozenset(pair)})) == []
        if self.simulator_class.skips_self_collisions:
            assert sim.collisions([ROBOT], margin=0.006, self_collisions=False) == [pair]

    def test_margin_leaves_a_robots_own_pairs_to_contact(self, sim, desc):
        # The tuck holds the hand about 2-3 cm from link6 and link5: contact only.
        sim.set_base(ROBOT, Pose.from_xy_yaw(-3.0, -3.0, 0.0))
        sim.set_arm(ROBOT, HAND, desc.hands[HAND].tuck)
        assert sim.collisions([ROBOT], margin=0.05) == []

    def test_self_collisions_are_reported_and_allowed_pairs_never(self, sim, desc):
        """Random arm configurations far from everything: self-collisions show up, but
        never a pair the description allows nor adjacent links (link6-link7)."""
        sim.set_base(ROBOT, Pose.from_xy_yaw(-3.0, -3.0, 0.0))
        rng = random.Random(5)
        limits = sim.arm_limits(ROBOT, HAND)
        allowed = {frozenset((f"{ROBOT}/{a}", f"{ROBOT}/{b}")) for a, b in desc.allowed_collisions}
        adjacent = frozenset((f"{ROBOT}/panda_link6", f"{ROBOT}/panda_link7"))
        seen = 0
        for _ in range(300):
            sim.set_arm(ROBOT, HAND, [rng.uniform(lo, hi) for lo, hi in limits])
            for a, b in sim.collisions([ROBOT]):
                assert a < b
                if a.startswith(f"{ROBOT}/") and b.startswith(f"{ROBOT}/"):
                    seen += 1
                    assert frozenset((a, b)) not in allowed
                    # Adjacent links are filtered, through shapeless links too (link7-hand).
                    assert frozenset((a, b)) != adjacent
        assert seen > 10

    def test_self_collisions_can_be_left_out(self, sim):
        if not self.simulator_class.skips_self_collisions:
            pytest.skip("the simulator declares no skipping of self-collisions")
        # The base box in the pen's west wall, the arm folding into itself.
        sim.set_base(ROBOT, Pose.from_xy_yaw(PEN_CENTER[0] - 0.75, PEN_CENTER[1], 0.0))
        rng = random.Random(5)
        limits = sim.arm_limits(ROBOT, HAND)
        mine = f"{ROBOT}/"
        for _ in range(300):
            sim.set_arm(ROBOT, HAND, [rng.uniform(lo, hi) for lo, hi in limits])
            pairs = sim.collisions([ROBOT])
            own = [p for p in pairs if p[0].startswith(mine) and p[1].startswith(mine)]
            if own and len(own) < len(pairs):
                break
        else:
            pytest.fail("no configuration with both self and world collisions")
        world = [p for p in pairs if p not in own]
        assert sim.collisions([ROBOT], self_collisions=False) == world
        near = sim.collisions([ROBOT], margin=0.01, self_collisions=False)
        assert set(world) <= set(near) and not set(own) & set(near)

    # -- proximity (replay) -----------------------------------------------------------
    def test_proximity_measures_clearance_and_contact_depth(self, sim):
        sim.set_base(ROBOT, Pose.from_xy_yaw(-3.0, -3.0, 0.0))
        far = sim.proximity([ROBOT], 0.05)
        assert far.clearance == 0.05 and far.nearest is None and far.penetrations == ()
        # The base box's +x face 5 mm from the pen's west wall, then 15 mm into it.
        wall_x = PEN_CENTER[0] - 0.7 - 0.1
        pair = ("pen_w", f"{ROBOT}/base")
        sim.set_base(ROBOT, Pose.from_xy_yaw(wall_x - 0.25 - 0.005, PEN_CENTER[1], 0.0))
        near = sim.proximity([ROBOT], 0.05)
        assert near.clearance == pytest.approx(0.005, abs=1e-3) and near.nearest == pair
        assert near.penetrations == ()
        assert sim.proximity([ROBOT], 0.05, ignore=frozenset({frozenset(pair)})).clearance > 0.006
        sim.set_base(ROBOT, Pose.from_xy_yaw(wall_x - 0.25 + 0.015, PEN_CENTER[1], 0.0))
        into = sim.proximity([ROBOT], 0.05)
        assert into.clearance == 0.0
        depth = {p[:2]: p[2] for p in into.penetrations}[pair]
        assert depth is None or depth == pytest.approx(0.015, abs=2e-3)

    def test_proximity_reports_self_contacts_as_collisions_does(self, sim):
        sim.set_base(ROBOT, Pose.from_xy_yaw(-3.0, -3.0, 0.0))
        rng = random.Random(5)
        limits = sim.arm_limits(ROBOT, HAND)
        mine = f"{ROBOT}/"
        for _ in range(300):
            sim.set_arm(ROBOT, HAND, [rng.uniform(lo, hi) for lo, hi in limits])
            own = [p for p in sim.collisions([ROBOT]) if p[0].startswith(mine) and p[1].startswith(mine)]
            if own:
                break
        else:
            pytest.fail("no self-colliding configuration")
        seen = sim.proximity([ROBOT], 0.05)
        assert seen.clearance == 0.0
        assert {p[:2] for p in seen.penetrations} >= set(own)
        assert all(depth is None or depth >= 0.0 for _, _, depth in seen.penetrations)

    # -- movable objects --------------------------------------------------------------
    def test_parked_object_touches_nothing(self, sim):
        sim.set_object_pose(OBJ, Pose((0.95, 0.25, 0.7)))     # into the post
        assert (OBJ, "post") in sim.collisions([OBJ])
        sim.set_object_pose(OBJ, None)
        assert sim.collisions([OBJ]) == []
        if hasattr(sim, "object_pose"):
            assert sim.object_pose(OBJ).xyz[2] < PARKED_BELOW

    def test_object_rides_with_the_hand(self, sim):
        if not hasattr(sim, "object_pose"):
            pytest.skip("the simulator offers no object_pose to read back")
        rel = Pose.from_axis_angle((0, 1, 0), 0.5, (0.01, 0.0, 0.02))
        sim.set_arm(ROBOT, HAND, [0.3, -0.2, 0.1, -2.0, 0.2, 1.9, 0.5])
        sim.set_object_relative(OBJ, ROBOT, HAND, rel)
        dist, ang = sim.object_pose(OBJ).distance(sim.end_effector(ROBOT, HAND) * rel)
        assert dist < 1e-5 and ang < 1e-4
