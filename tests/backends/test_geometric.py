"""GeometricBackend's own machinery: staging, and simulators without the optional
capabilities (the built-in ones declare them all)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skelcsp.backends import TUCK, World
from skelcsp.backends.geometric import GeometricBackend
from skelcsp.backends.pybullet import PyBulletBackend, PyBulletSimulator
from skelcsp.backends.scene_model import PARKED_BELOW
from skelcsp.backends.simulator import Simulator
from skelcsp.plugins import load_robot
from skelcsp.plugins.testing import HAND, OBJ, ROBOT, BackendContract, contract_scene, facing, side_grasp
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.scene import Scene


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
    bounding_boxes = Simulator.bounding_boxes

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


# -- base clearance, floor maps, reach ---------------------------------------------------
def _scene(**extra) -> Scene:
    """The mobile Panda before a table with box1 on it, plus ``extra`` obstacles and planes."""
    data = {
        "robots": {ROBOT: {"plugin": "mobile-panda", "base": [-1.5, 0.0, 0.0]}},
        "planes": {"table1": {"center": [1.0, 0.0], "size": [0.6, 0.8], "height": 0.6}},
        "objects": {OBJ: {"shape": "box", "size": [0.05, 0.05, 0.12], "on": "table1", "xy": [0.8, 0.0]}},
        "obstacles": {},
    }
    for key, more in extra.items():
        data[key].update(more)
    return Scene.model_validate(data)


def _world(scene) -> World:
    return World(tuple((n, Pose(scene.body_center(n))) for n in scene.objects))


def test_a_base_pose_touching_a_post_face_to_face_is_refused():
    front = Pose.from_xy_yaw(0.2, 0.0, 0.0)            # base box x -0.05..0.45, y -0.25..0.25
    for gap, holds in ((0.0, False), (0.02, False), (0.04, True)):
        post = {"post": {"shape": "box", "size": [0.1, 0.1, 0.5], "xyz": [0.2, 0.25 + 0.05 + gap, 0.25]}}
        scene = _scene(obstacles=post)
        with PyBulletBackend(scene, _robots(scene)) as b:
            v = b.reachable_base_pose(_world(scene), robot=ROBOT, obj=OBJ, obj_pose=Pose(scene.body_center(OBJ)),
                                      base=front)
            assert bool(v) == holds, (gap, v.reason)
            if not holds:
                assert "post" in v.reason
        if gap == 0.02:
            with PyBulletBackend(scene, _robots(scene), base_clearance=0.01) as b:
                assert b.reachable_base_pose(_world(scene), robot=ROBOT, obj=OBJ,
                                             obj_pose=Pose(scene.body_center(OBJ)), base=front)


def _doorway(width: float) -> Scene:
    """A wall across the floor at x = -0.5 (and a room closing it) with a doorway of
    ``width`` at y = 0.5..0.5 + width: the robot starts behind it."""
    h, t = 1.0, 0.1
    y0, y1 = 0.5, 0.5 + width
    walls = {
        "wall_s": {"shape": "box", "size": [t, y0 + 2.0, h], "xyz": [-0.5, (y0 - 2.0) / 2, h / 2]},
        "wall_n": {"shape": "box", "size": [t, 2.0 - y1, h], "xyz": [-0.5, (y1 + 2.0) / 2, h / 2]},
        "room_n": {"shape": "box", "size": [4.2, t, h], "xyz": [-0.5, 2.05, h / 2]},
        "room_s": {"shape": "box", "size": [4.2, t, h], "xyz": [-0.5, -2.05, h / 2]},
        "room_e": {"shape": "box", "size": [t, 4.0, h], "xyz": [1.55, 0.0, h / 2]},
        "room_w": {"shape": "box", "size": [t, 4.0, h], "xyz": [-2.55, 0.0, h / 2]},
    }
    return _scene(obstacles=walls)


def test_a_doorway_the_base_fits_through_is_found_and_one_it_does_not_is_not_connected():
    goal = Pose.from_xy_yaw(0.2, 0.0, 0.0)
    wide = _doorway(0.75)
    with PyBulletBackend(wide, _robots(wide)) as b:
        world = _world(wide)
        v = b.valid_base_path(world, robot=ROBOT, start=Pose.from_xy_yaw(-1.5, 0.0, 0.0), goal=goal)
        assert v, v.reason
        (floor,) = b._floor_maps.values()       # the straight motion hits the wall: a map was needed
        # The search decided the nodes on its way, not the whole band around the walls.
        assert 0 < floor.checks < (floor.status == 0).sum()
        # Another query in the same world reads the same map.
        assert b.valid_base_path(world, robot=ROBOT, start=Pose.from_xy_yaw(-1.5, -1.0, 0.0), goal=goal)
        assert list(b._floor_maps.values()) == [floor]
        # What the outlines decided agrees with the simulator's check.
        rng = np.random.default_rng(0)
        decided = np.argwhere(floor.status != 0)
        for node in decided[rng.choice(len(decided), 300, replace=False)]:
            node = tuple(int(v) for v in node)
            assert floor._check(floor.state(node)) == (floor.status[node] == 1), node
    narrow = _doorway(0.40)
    with PyBulletBackend(narrow, _robots(narrow)) as b:
        v = b.valid_base_path(_world(narrow), robot=ROBOT, start=Pose.from_xy_yaw(-1.5, 0.0, 0.0), goal=goal)
        assert not v
        assert v.reason.startswith("base path: not connected at 0.05 m, 16 headings")
        assert "narrows to 0.40 m" in v.reason
        # The proof labelled the start's component: a second goal beyond the wall is
        # answered from the labels, without deciding another node.
        (floor,) = b._floor_maps.values()
        checks = floor.checks
        again = b.valid_base_path(_world(narrow), robot=ROBOT, start=Pose.from_xy_yaw(-1.5, 0.0, 0.0),
                                  goal=Pose.from_xy_yaw(0.3, -0.5, 0.0))
        assert again.reason.startswith("base path: not connected at 0.05 m") and floor.checks == checks


def test_a_floor_map_decided_lazily_answers_as_one_finished_at_once(monkeypatch):
    from skelcsp.backends._floor import FloorMap

    queries = [((-1.5, 0.0, 0.0), (0.2, 0.0, 0.0)), ((-1.5, -1.0, 1.0), (0.8, 1.2, 3.0)),
               ((0.3, -1.5, 0.0), (-1.8, 1.5, -1.5)), ((-1.5, 0.0, 0.0), (-1.0, 1.5, 0.5))]

    def answers():
        out = []
        for width in (0.75, 0.40):
            scene = _doorway(width)
            with PyBulletBackend(scene, _robots(scene)) as b:
                for s, g in queries:
                    v = b.valid_base_path(_world(scene), robot=ROBOT, start=Pose.from_xy_yaw(*s),
                                          goal=Pose.from_xy_yaw(*g))
                    out.append((v.holds, v.reason, v.path))
                assert b._floor_maps        # the straight motions and detours hit the wall
        return out

    # No exact part (as on the TIAGo, whose base is a mesh): every node near a wall is
    # unknown until the simulator is asked, so how much of the map is decided matters.
    build = FloorMap.__init__

    def inexact(self, *args, finish=False, **kwargs):
        build(self, *args[:7], (), *args[8:], **kwargs)
        if finish:
            self._complete()

    monkeypatch.setattr(FloorMap, "__init__", inexact)
    lazy = answers()
    assert any(holds for holds, *_ in lazy) and any(not holds for holds, *_ in lazy)
    monkeypatch.setattr(FloorMap, "__init__", lambda self, *a, **k: inexact(self, *a, finish=True, **k))
    assert answers() == lazy


def test_the_narrow_passage_example_is_infeasible_on_the_base_path():
    import skelcsp
    from skelcsp.schemas.load import builtin

    result = skelcsp.check(builtin("examples/table2.yaml"), scene=builtin("examples/narrow-passage.yaml"))
    assert result.status == "infeasible"
    assert result.failure["variable"] == "Breach"
    assert "validBasePath" in {c["predicate"] for c in result.failure["constraints"]}
    assert any(line.startswith(f"{n}x validBasePath: base path: not connected at 0.05 m")
               and "narrows to 0.40 m at (0.00, 1.00)" in line
               for line in result.to_dict()["details"] for n in range(1, 17))


def test_reach_comes_from_the_kinematic_chain_and_is_kept_on_disk(tmp_path, monkeypatch):
    from skelcsp.backends._reach import ArmIK

    monkeypatch.setenv("SKELCSP_CACHE_DIR", str(tmp_path))
    scene = contract_scene()
    with PyBulletBackend(scene, _robots(scene)) as b:
        reach = b._ik.reach(ROBOT, HAND)
    # The Panda stretched: 1.19 m from link0 to the flange, and the hand beyond it.
    assert 1.2 < reach < 1.4
    (kept,) = (tmp_path / "reach").iterdir()
    assert kept.suffix == ".json"

    def refuse(*args):
        raise AssertionError("computed again")

    monkeypatch.setattr(ArmIK, "_compute_reach", refuse)
    with PyBulletBackend(scene, _robots(scene)) as b:
        assert b._ik.reach(ROBOT, HAND) == reach


def test_the_disk_cache_computes_once_and_again_for_a_document_it_does_not_accept(tmp_path, monkeypatch):
    from skelcsp.backends._reach import disk_cached

    monkeypatch.setenv("SKELCSP_CACHE_DIR", str(tmp_path))
    calls = []

    def compute():
        calls.append(1)
        return (0.5, None)

    def cached():
        return disk_cached("probe", "d1", compute, lambda doc: (float(doc["a"]), doc["b"]),
                           lambda v: {"a": v[0], "b": v[1]})

    assert cached() == (0.5, None) and cached() == (0.5, None) and len(calls) == 1
    (tmp_path / "probe" / "d1.json").write_text('{"a": "not a number"}')
    assert cached() == (0.5, None) and len(calls) == 2
    monkeypatch.setenv("SKELCSP_CACHE_DIR", str(tmp_path / "probe" / "d1.json"))   # not a folder
    assert cached() == (0.5, None) and len(calls) == 3


def test_an_object_on_a_shelf_the_arm_reaches_is_within_reach():
    # The fixed 0.85 m radius from the mount refused this object on a 1.1 m shelf, near its
    # edge, which IK reaches collision-free.
    scene = _scene(planes={"shelf": {"center": [-1.0, -1.0], "size": [0.4, 0.6], "height": 1.1}},
                   objects={"high": {"shape": "box", "size": [0.05, 0.05, 0.12], "on": "shelf", "xy": [-1.1, -1.0]}})
    obj = Pose(scene.body_center("high"))
    base = facing(obj.xyz[:2], 0.6, math.pi)
    with PyBulletBackend(scene, _robots(scene)) as b:
        world = _world(scene)
        assert b.reachable_base_pose(world, robot=ROBOT, obj="high", obj_pose=obj, base=base)
        v = b.graspable_hand_pose(world, robot=ROBOT, hand=HAND, obj="high", obj_pose=obj, base=base,
                                  hand_pose=obj * side_grasp(math.pi))
        assert v, v.reason


def test_an_object_that_does_not_care_how_it_is_held_travels_tucked():
    scene = contract_scene()
    relaxed = scene.model_copy(update={"objects": {**scene.objects,
                                                   OBJ: scene.objects[OBJ].model_copy(update={"tilt": None})}})
    held = BackendContract().holding(_world(scene))
    with PyBulletBackend(relaxed, _robots(relaxed)) as b:
        assert b.travel_arm(held, ROBOT, HAND) == tuple(load_robot("mobile-panda").hands[HAND].tuck)
    with PyBulletBackend(scene, _robots(scene)) as b:
        assert b.travel_arm(held, ROBOT, HAND) != tuple(load_robot("mobile-panda").hands[HAND].tuck)


def test_from_above_comes_straight_down_onto_the_pose(scene):
    with PyBulletBackend(scene, _robots(scene)) as b:
        obj = Pose(scene.body_center(OBJ))
        front = facing(obj.xyz[:2], 0.6, math.pi)
        grasp = obj * side_grasp(math.pi)
        q = b.arm_ik(ROBOT, HAND, front, grasp)
        tuck = b.arm_ik(ROBOT, HAND, front, TUCK)
        assert q is not None
        way = b._ik.from_above(ROBOT, HAND, front, (tuck, q), grasp, 0.1)
        assert way
        heights = []
        for config in [*way, q]:
            b.sim.set_arm(ROBOT, HAND, config)
            ee = b.sim.end_effector(ROBOT, HAND)
            dist_xy = math.hypot(ee.xyz[0] - grasp.xyz[0], ee.xyz[1] - grasp.xyz[1])
            assert dist_xy < 2e-3 and ee.distance(grasp)[1] < 0.02
            heights.append(ee.xyz[2] - grasp.xyz[2])
        assert heights[0] == pytest.approx(0.1, abs=2e-3) and heights[-1] == pytest.approx(0.0, abs=2e-3)
        assert all(a > b for a, b in zip(heights, heights[1:]))


def test_no_ik_solution_says_when_the_solutions_found_hit_the_robot_itself():
    scene = contract_scene()
    with PyBulletBackend(scene, _robots(scene)) as b:
        # The hand pointing down beside the base box: descents converge into the base.
        into_base = Pose.from_axis_angle((0, 1, 0), math.pi / 2, (-0.2, 0.0, 0.2))
        assert b._ik.solve(ROBOT, HAND, Pose(), into_base) is None
        why = b._ik.failure(ROBOT, HAND, Pose(), into_base)
        assert why.startswith("no IK solution (10 restarts; the solutions found hit the robot itself: ")
        a, b_ = why.rsplit(": ", 1)[1].rstrip(")").split(" with ")
        assert a.startswith(f"{ROBOT}/") and b_.startswith(f"{ROBOT}/")
        # Out of reach: nothing converged, and the reason stays the plain one.
        far = Pose.from_axis_angle((0, 1, 0), math.pi / 2, (3.0, 0.0, 0.5))
        assert b._ik.solve(ROBOT, HAND, Pose(), far) is None
        assert b._ik.failure(ROBOT, HAND, Pose(), far) == "no IK solution (10 restarts)"
