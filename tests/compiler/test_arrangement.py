"""A scene that cannot exist is an input error at its line: floating, sunk, overhanging or
overlapping objects, a robot starting inside a table."""

import pytest

from skelcsp.compiler import check_scene, compile_skeleton, load_robots, scene_problems
from skelcsp.schemas.errors import InputError
from skelcsp.schemas.load import builtin, load_scene

SCENE = builtin("examples/table2-scene.yaml").read_text()
OBJECT01 = "  object01: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05, 0.25]}"


def problems_of(tmp_path, text):
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    scene = load_scene(path)
    return scene_problems(scene, load_robots(scene)), text.splitlines()


def line_of(lines, start):
    return next(i for i, l in enumerate(lines) if l.startswith(start)) + 1


@pytest.mark.parametrize("example", ["table2-scene.yaml", "table2-O2.yaml", "table2-O3.yaml",
                                     "table2-blocked.yaml", "table3-blocked.yaml", "table3-infeasible.yaml"])
def test_the_shipped_scenes_are_possible(example):
    scene = load_scene(builtin(f"examples/{example}"))
    assert scene_problems(scene, load_robots(scene)) == []


@pytest.mark.parametrize("replacement, message", [
    ("on: table01, xy: [1.05, 0.25]", None),
    ("xyz: [1.05, 0.25, 0.661]", None),                       # resting, given by xyz
    ("xyz: [1.05, 0.25, 0.75]", "floats 0.090 m above table table01"),
    ("xyz: [1.05, 0.25, 0.63]", "sinks 0.030 m into table01"),
    ("xyz: [0.0, 2.0, 0.5]", "floats 0.440 m above the floor"),
    ("xyz: [0.0, 2.0, 0.06]", None),                           # on the floor
    ("on: table01, xy: [1.29, 0.25]", "overhangs the edge of table01 by 0.015 m"),
])
def test_an_object_rests_on_its_plane(tmp_path, replacement, message):
    text = SCENE.replace(OBJECT01, OBJECT01.replace("on: table01, xy: [1.05, 0.25]", replacement))
    found, lines = problems_of(tmp_path, text)
    if message is None:
        assert found == []
        return
    (p,) = found
    assert message in p.message and p.line == line_of(lines, "  object01")
    assert p.field.startswith("objects.object01.xy")


def test_a_rotated_box_overhangs_by_its_corner(tmp_path):
    # 0.15 m from the edge: a 0.6 m plank along x fits, turned 45 degrees its corner
    # reaches 0.25 + (0.3 + 0.025) sin 45 = 0.480 m out, 0.080 m beyond the edge.
    plank = "  object01: {shape: box, size: [0.6, 0.05, 0.12], on: table01, xy: [1.0, 0.25]}"
    assert problems_of(tmp_path, SCENE.replace(OBJECT01, plank))[0] == []
    text = SCENE.replace(OBJECT01, plank.replace("[1.0, 0.25]}", "[1.1, 0.25], yaw: 0.785398}"))
    (p,) = problems_of(tmp_path, text)[0]
    assert "overhangs the edge of table01 by 0.080 m" in p.message


def test_overlapping_objects_and_obstacles(tmp_path):
    text = SCENE.replace(OBJECT01, "  object01: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.82, 0.0]}")
    text += "obstacles:\n  can: {shape: cylinder, size: [0.06, 0.15], on: table01, xy: [1.15, -0.16]}\n"
    found, lines = problems_of(tmp_path, text)
    messages = sorted(p.message for p in found)
    assert messages == ["object object01 overlaps object object03 by 0.030 m",
                        "object object02 overlaps obstacle can by 0.015 m"]
    # touching is not overlapping
    text = SCENE.replace(OBJECT01, "  object01: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.85, 0.0]}")
    assert problems_of(tmp_path, text)[0] == []


def test_a_robot_starting_inside_a_table(tmp_path):
    text = SCENE.replace("base: [0.0, 0.0, 0.0]", "base: [0.5, 0.0, 0.785]")
    found = problems_of(tmp_path, text)[0]
    # the 0.5 m base turned 45 degrees reaches 0.354 m out: 0.154 m into table01 (edge at
    # 0.7); its corner covers the whole 0.05 m width of object03 standing at the edge
    assert [p.message.split(" overlaps ")[1] for p in found] == ["table table01 by 0.154 m",
                                                                 "object object03 by 0.050 m"]
    assert {(p.field, p.line) for p in found} == {("robots.robot.base", line_of(text.splitlines(), "    base:"))}
    assert found[0].message.startswith("robot robot starts in collision")


def test_check_and_validate_refuse_an_impossible_scene(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE.replace("base: [0.0, 0.0, 0.0]", "base: [0.6, 0.0, 0.0]"))
    with pytest.raises(InputError) as e:
        compile_skeleton(scene=path)
    assert "starts in collision" in e.value.problems[0].message
    scene = load_scene(path)
    with pytest.raises(InputError):
        check_scene(scene, load_robots(scene))


def test_two_robots_starting_on_top_of_each_other(tmp_path):
    text = SCENE.replace("robots:\n", "robots:\n  other: {plugin: mobile-panda, base: [0.3, 0.0, 0.0], pose_ref: B2,"
                                      " hands: {gripper: {pose_ref: H2}}}\n", 1)
    (p,) = problems_of(tmp_path, text)[0]
    assert p.field == "robots.robot.base" and "overlaps robot other's by 0.200 m" in p.message


def test_two_tables_cannot_stand_in_one_place(tmp_path):
    text = SCENE.replace("table02: {center: [-1.0, 0.0]", "table02: {center: [1.2, 0.1]")
    problems, lines = problems_of(tmp_path, text)
    (p,) = [p for p in problems if "table02" in p.field]
    assert p.field == "planes.table02" and p.line == line_of(lines, "  table02")
    assert p.message == "table table02 overlaps table table01 by 0.400 m"


def test_tables_may_touch_along_an_edge(tmp_path):
    problems, _ = problems_of(tmp_path, SCENE.replace("table02: {center: [-1.0, 0.0]", "table02: {center: [1.6, 0.0]"))
    assert problems == []


def test_an_obstacle_on_a_plane_stands_on_its_top(tmp_path):
    text = SCENE + "obstacles:\n  box1: {shape: box, size: [0.06, 0.06, 0.15], on: table01, xy: [5, 5]}\n"
    problems, lines = problems_of(tmp_path, text)
    (p,) = problems
    assert p.field == "obstacles.box1.xy" and p.line == line_of(lines, "  box1")
    assert p.message.startswith("obstacle box1 overhangs the edge of table01 by 4.")
