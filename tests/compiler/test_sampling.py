"""Grasp sampling: a box is held across two opposite faces, a cylinder from any angle, and
put-down hand poses are the grasps of the object held."""

import math
import textwrap

import numpy as np
import pytest

from skelcsp.backends.protocol import Verdict
from skelcsp.compiler import check, compile_skeleton
from skelcsp.compiler._sampling import grasps
from skelcsp.schemas.errors import InputError
from skelcsp.schemas.load import builtin, load_scene
from skelcsp.schemas.scene import Body, Grasp

from .fake_backend import FakeBackend, fake_robot

SCENE = builtin("examples/table2-scene.yaml").read_text()
OBJECT03 = "  object03: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.8, 0.0], pose_ref: Oinit}"


def body(shape="box", size=(0.05, 0.05, 0.12)):
    return Body(shape=shape, size=size, xyz=(0.0, 0.0, 0.0))


def axes(cand):
    r = cand.rel.rotation()
    return r[:, 0], r[:, 1], r[:, 2]   # x, closing, approach


def scene_file(tmp_path, object03=OBJECT03, sampling="sampling:\n  preset: D1\n"):
    text = SCENE.replace(OBJECT03, object03)
    text = text[:text.index("sampling:")] + textwrap.dedent(sampling)
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    return path


def compile_with(path):
    from skelcsp.compiler import CompiledProblem
    from skelcsp.compiler._compile import build_model
    from skelcsp.schemas.load import load_domain
    from skelcsp.schemas.skeleton import load_skeleton

    scene = load_scene(path)
    domain = load_domain()
    model = build_model(domain, scene, load_skeleton(builtin("examples/table2.yaml")),
                        {r: fake_robot() for r in scene.robots})
    return CompiledProblem(model, scene, domain)


def sizes(compiled):
    return {n: len(v.domain) for n, v in compiled.model.variables.items()}


def test_box_side_grasps_close_across_opposite_faces():
    cands = grasps(Grasp(), body(), 0.08, "O")
    assert len(cands) == 8  # 4 faces x 2 rolls
    rotations = set()
    for c in cands:
        x, closing, approach = axes(c)
        # approach along a face normal, closing along the other horizontal axis: never diagonal
        assert approach[2] == pytest.approx(0.0, abs=1e-5) and closing[2] == pytest.approx(0.0, abs=1e-5)
        assert max(abs(approach[:2])) == pytest.approx(1.0, abs=1e-5)
        assert max(abs(closing[:2])) == pytest.approx(1.0, abs=1e-5)
        assert abs(x[2]) == pytest.approx(1.0, abs=1e-5)   # up, or down when rolled
        assert (x[2] < 0) == ("rolled" in c.note)
        rotations.add(tuple(np.round(c.rel.rotation(), 6).ravel()))
    assert len(rotations) == 8


def test_a_face_pair_wider_than_the_opening_gives_no_grasp():
    cands = grasps(Grasp(), body(size=(0.05, 0.10, 0.12)), 0.08, "O")
    # only the +-y faces are approached: their pads close across the 5 cm x extent
    assert sorted({c.note.split()[1] for c in cands}) == ["+y", "-y"]
    for c in cands:
        assert abs(axes(c)[1][0]) == pytest.approx(1.0, abs=1e-5)
    assert grasps(Grasp(), body(size=(0.10, 0.10, 0.12)), 0.08, "O") == []


def test_cylinder_grasps_come_from_every_angle():
    cands = grasps(Grasp(angles=6, rolls=1), body("cylinder", (0.06, 0.12)), 0.08, "O")
    headings = sorted(round(math.degrees(math.atan2(-axes(c)[2][1], -axes(c)[2][0])) % 360) for c in cands)
    assert headings == [0, 60, 120, 180, 240, 300]
    assert grasps(Grasp(), body("cylinder", (0.09, 0.12)), 0.08, "O") == []


def test_top_grasps_come_straight_down_onto_the_top():
    b = body(size=(0.05, 0.04, 0.12))
    top = [c for c in grasps(Grasp(types=("side", "top"), depths=(0.02,)), b, 0.08, "O") if c.note.startswith("top")]
    assert len(top) == 4  # 2 face pairs x 2 rolls
    for c in top:
        x, closing, approach = axes(c)
        assert tuple(approach) == pytest.approx((0.0, 0.0, -1.0), abs=1e-5)
        assert max(abs(closing[:2])) == pytest.approx(1.0, abs=1e-5)
        assert c.rel.xyz == pytest.approx((0.0, 0.0, 0.06 - 0.02), abs=1e-5)
    cyl = grasps(Grasp(types=("top",), angles=3, rolls=2), body("cylinder", (0.06, 0.12)), 0.08, "O")
    assert len(cyl) == 6 and all(c.note.startswith("top") for c in cyl)


def test_d1_box_sizes_come_from_faces_and_rolls(tmp_path):
    compiled = compile_with(scene_file(tmp_path))
    assert sizes(compiled) == {"Breach": 16, "Hgrasp": 8, "Hpre": 24, "Hpost": 24, "Oplace": 10,
                               "Bplace": 16, "Hplace": 8, "Hlow": 24, "Hret": 24}


def test_object_grasp_settings_replace_the_scene_s_key_by_key(tmp_path):
    obj = OBJECT03[:-1] + ", grasp: {rolls: 1, types: [side, top]}}"
    path = scene_file(tmp_path, obj, "sampling:\n  preset: D1\n  grasp: {heights: [0.01]}\n")
    compiled = compile_with(path)
    # 4 faces + 2 top face pairs, one roll each
    assert sizes(compiled)["Hgrasp"] == 6 and sizes(compiled)["Hpre"] == 18 and sizes(compiled)["Hplace"] == 6
    side = [c for c in compiled.model.variables["Hgrasp"].domain if c.note.startswith("side")]
    assert all(c.rel.xyz[2] == pytest.approx(0.01) for c in side)  # the scene's height stays


def test_put_down_hand_poses_are_the_grasps_of_the_object_held(tmp_path):
    # Any grasp settings: the place candidates around the placement are the same
    # transforms as the grasp candidates around the object.
    obj = OBJECT03[:-1] + ", grasp: {heights: [0.03], distances: [0.01], types: [side, top]}}"
    compiled = compile_with(scene_file(tmp_path, obj))
    held = compiled.model.variables["Hgrasp"].domain
    place = compiled.model.variables["Hplace"].domain
    assert [c.rel for c in place] == [c.rel for c in held]
    assert {c.anchor for c in place} == {"Oplace"}
    lower = compiled.model.variables["Hlow"].domain
    assert len(lower) == 3 * len(held)

    def consistent(world, *, hand, obj, obj_pose, hand_pose, **_):
        h = world.held_by(hand)
        put = hand_pose * h.grasp.inverse()
        return Verdict(max(put.distance(obj_pose)) < 1e-4, "the grasp held puts the object elsewhere")

    # Only one grasp survives: the placement must find the matching place pose.
    only = held[5].rel
    rules = {"graspable_hand_pose": lambda world, *, obj_pose, hand_pose, **_:
             Verdict(max((obj_pose.inverse() * hand_pose).distance(only)) < 1e-4, "not this grasp"),
             "placeable_hand_pose": consistent}
    result = check(compiled, FakeBackend(compiled.scene, None, rules=rules))
    assert result.status == "feasible"
    assert result.solution["Hgrasp"].rel == only, result.solution["Hgrasp"].note
    assert result.solution["Hplace"].rel == only


def test_the_retired_place_settings_are_refused_with_the_reason(tmp_path):
    path = scene_file(tmp_path, sampling="sampling:\n  preset: D1\n  place: {angles: 8}\n")
    with pytest.raises(InputError) as e:
        load_scene(path)
    (p,) = e.value.problems
    assert p.field == "sampling.place" and p.line == path.read_text().splitlines().index("  place: {angles: 8}") + 1
    assert "follow" in p.message and "grasp" in p.message


def test_angles_of_derived_hand_poses_are_refused(tmp_path):
    path = scene_file(tmp_path, sampling="sampling:\n  pregrasp: {distances: [0.05], angles: 8}\n")
    with pytest.raises(InputError) as e:
        load_scene(path)
    (p,) = e.value.problems
    assert p.field == "sampling.pregrasp.angles" and "grasp" in p.message


def test_obstacles_take_no_grasp(tmp_path):
    path = scene_file(tmp_path, sampling="obstacles:\n  crate: {size: [0.1, 0.1, 0.1], on: table02, "
                      "xy: [-1.0, 0.0], grasp: {rolls: 1}}\n")
    with pytest.raises(InputError) as e:
        load_scene(path)
    assert e.value.problems[0].field == "obstacles.crate.grasp"


def test_an_object_no_hand_can_hold_is_infeasible_before_any_check(tmp_path):
    # A verdict, not bad input: the skeleton is well formed, the object is too wide.
    obj = OBJECT03.replace("[0.05, 0.05, 0.12]", "[0.10, 0.10, 0.12]")
    compiled = compile_with(scene_file(tmp_path, obj))
    result = check(compiled, FakeBackend(compiled.scene, None))
    assert result.status == "infeasible"
    assert result.reason.startswith("sampling gives Hgrasp no candidate: ")
    assert "object03" in result.reason and "opening of 0.080 m" in result.reason
    assert result.stats["pose_checks"] == result.stats["path_checks"] == 0
    assert result.failure["stage"] == "sampling" and result.failure["variable"] == "Hgrasp"
    assert [(c["predicate"], c["step"]) for c in result.failure["constraints"]] == [("graspableHandPose", 2)]
    # The place's hand poses are derived from the same grasps: one cause, one line.
    assert len(result.details) == 1 and "Hplace" in result.details[0] and "(step 4)" in result.details[0]


def test_a_plane_too_small_for_a_placement_is_infeasible_naming_the_plane(tmp_path):
    path = scene_file(tmp_path)
    table02 = "table02: {center: [-1.0, 0.0], size: [0.6, 0.8]"
    assert table02 in path.read_text()
    path.write_text(path.read_text().replace(table02, "table02: {center: [-1.0, 0.0], size: [0.04, 0.04]"))
    compiled = compile_with(path)
    result = check(compiled, FakeBackend(compiled.scene, None))
    assert result.status == "infeasible" and result.failure["variable"] == "Oplace"
    assert "table02" in result.reason and "padding" in result.reason
    described = {v["name"]: v for v in compiled.describe()["variables"]}
    assert described["Oplace"]["domain_size"] == 0 and "table02" in described["Oplace"]["why_empty"]


# -- beyond the paper: stacking and handing over ----------------------------------------------
def test_stack_candidates_lie_on_the_top_of_the_support_in_its_frame():
    from skelcsp.compiler._sampling import stack_grid
    from skelcsp.schemas.scene import Grid

    support, block = body(size=(0.1, 0.1, 0.1)), body(size=(0.05, 0.05, 0.1))
    (centre,) = stack_grid(Grid(rows=1, columns=1, padding=0.0), support, "slab", block, "Oslab")
    assert centre.anchor == "Oslab" and centre.note == "on slab"
    assert centre.rel.xyz == pytest.approx((0.0, 0.0, 0.05 + 0.05 + 0.001))
    grid = stack_grid(Grid(rows=2, columns=3, padding=0.0), support, "slab", block, "Oslab")
    assert len(grid) == 6
    assert max(abs(c.rel.xyz[0]) for c in grid) == pytest.approx(0.025)   # the block's edge on the top's
    # A top too narrow for the block: its centre alone, for the check to refuse.
    peg = body(size=(0.03, 0.03, 0.1))
    assert [c.rel.xyz[:2] for c in stack_grid(Grid(rows=2, columns=2, padding=0.0), peg, "peg", block, "Opeg")] == [(0.0, 0.0)]


def test_exchange_poses_lie_ahead_of_the_base_turned_about_the_vertical():
    from skelcsp.compiler._sampling import exchange_poses
    from skelcsp.schemas.scene import Handover

    poses = exchange_poses(Handover(distances=(0.5,), offsets=(-0.1, 0.1), heights=(1.0,), turns=4), "Breach")
    assert len(poses) == 8 and {c.anchor for c in poses} == {"Breach"}
    assert {c.rel.xyz for c in poses} == {(0.5, -0.1, 1.0), (0.5, 0.1, 1.0)}
    assert sorted(round(math.degrees(c.rel.yaw)) % 360 for c in poses[:4]) == [0, 90, 180, 270]


def test_a_base_ring_around_a_placed_object_follows_it_on_the_floor():
    from skelcsp.compiler._constraints import resolve
    from skelcsp.compiler._sampling import PoseCandidate, base_ring
    from skelcsp.schemas.geometry import Pose
    from skelcsp.schemas.scene import Ring

    ring = base_ring(Ring(distances=(0.6,), angles=4), (0.0, 0.0), "box2", "Ostack")
    placed = PoseCandidate("object_pose", Pose.from_xy_yaw(1.0, 0.5, math.pi / 2, z=0.75))

    class Model:
        constants = {}

    pose = resolve("B", {"B": ring[0], "Ostack": placed}, Model())
    # On the floor 0.6 m from the object along its own x axis (turned to world +y), facing it.
    assert pose.xyz == pytest.approx((1.0, 1.1, 0.0), abs=1e-6)
    assert pose.yaw == pytest.approx(-math.pi / 2, abs=1e-6)
