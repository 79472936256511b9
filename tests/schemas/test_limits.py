"""Hostile files are bad input with file:line, field and hint: bounded reading, numbers in
range, scenes that make physical sense (docs/limits.md)."""

import math
import os
import re
import textwrap
from pathlib import Path

import pytest
import yaml

from skelcsp.schemas import RobotDescription, limits
from skelcsp.schemas.errors import Diagnostic, InputError
from skelcsp.schemas.load import builtin, load_domain, load_scene, load_yaml
from skelcsp.schemas.skeleton import load_skeleton, parse_plan_text

SCENE = builtin("examples/table2-scene.yaml").read_text()
DOMAIN = builtin("pick-place.yaml").read_text()
ROBOT = Path(builtin("").parent.parent, "plugins", "robots", "mobile-panda.yaml")


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def problem_of(call, *args) -> Diagnostic:
    with pytest.raises(InputError) as e:
        call(*args)
    assert len(e.value.problems) >= 1
    return e.value.problems[0]


# -- reading -----------------------------------------------------------------------------
@pytest.mark.parametrize("text, message", [
    ("robots: &r [*r]\n", "inside the anchor it names"),
    ("robots: &r {a: *r}\n", "inside the anchor it names"),
    ("robots: " + "[" * 800 + "]" * 800 + "\n", f"nest more than {limits.MAX_DEPTH} deep"),
    # libyaml's composer overflows the C stack some 100,000 levels down.
    ("robots: " + "[" * 100_000 + "]" * 100_000 + "\n", f"nest more than {limits.MAX_DEPTH} deep"),
    ("".join("  " * i + f"k{i}:\n" for i in range(100)) + "  " * 100 + "v\n", "nest more than"),
    ("robots: {r: {plugin: mobile-panda, base: [" + "1" * 5000 + ", 0, 0]}}\n", "at most 4300 digits"),
    ("a: 2001-02-30\n", "day is out of range"),
    ("? [a, b]\n: 1\n", "a key must be a name or a number"),
    ("robots:\x00\n", "is not allowed in YAML"),
])
def test_hostile_yaml_is_a_diagnostic_with_a_line(tmp_path, text, message):
    p = problem_of(load_yaml, write(tmp_path, "f.yaml", text))
    assert message in p.message and p.line is not None


def test_an_alias_bomb_stops_at_the_value_limit(tmp_path):
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    p = problem_of(load_yaml, write(tmp_path, "bomb.yaml", "\n".join(lines)))
    assert f"more than {limits.MAX_VALUES} values" in p.message and "alias" in p.hint


def test_aliases_within_the_limit_still_work(tmp_path):
    data = load_yaml(write(tmp_path, "ok.yaml", "a: &x [1, 2]\nb: *x\n")).data
    assert data == {"a": [1, 2], "b": [1, 2]}


@pytest.mark.parametrize("make, message", [
    (lambda d: Path("/dev/zero"), "not a regular file"),
    (lambda d: (os.mkfifo(d / "fifo"), d / "fifo")[1], "not a regular file"),   # no writer: no wait
    (lambda d: d, "is a folder"),
    (lambda d: d / ("n" * 300 + ".yaml"), "file name too long"),
    (lambda d: ((d / "a").symlink_to(d / "b"), (d / "b").symlink_to(d / "a"), d / "a")[2],
     "too many levels of symbolic links"),
    (lambda d: write(d, "big.yaml", "# " + "x" * limits.MAX_FILE_BYTES), "file larger than 1024 KiB"),
    (lambda d: write(d, "latin.yaml", b"robots: \xff\n"), "not UTF-8"),
    (lambda d: d / "missing.yaml", "file not found"),
])
def test_files_that_cannot_be_read_say_why(tmp_path, make, message):
    assert message in problem_of(load_yaml, make(tmp_path)).message


def test_a_top_level_key_with_a_bracket_is_an_unknown_key(tmp_path):
    p = problem_of(load_scene, write(tmp_path, "s.yaml", SCENE + "planes[0]: {}\n"))
    assert p.field == "planes[0]" and p.message == "unknown key 'planes[0]'" and "'planes'" in p.hint


def test_a_nested_key_with_a_bracket_is_a_bad_name(tmp_path):
    text = SCENE.replace("  table02: {center", "  table02[0]: {center")
    p = problem_of(load_scene, write(tmp_path, "s.yaml", text))
    assert p.field == "planes.table02[0]" and p.message == "bad name 'table02[0]'" and p.line == 13


def test_a_key_cannot_forge_a_line_of_the_report(tmp_path):
    path = write(tmp_path, "s.yaml", SCENE + '"x\\e[31m\\nverdict: FEASIBLE": 1\n')
    text = str(problem_of(load_scene, path))
    assert "\n" not in text and "\x1b" not in text and "\\x1b[31m\\nverdict" in text


def test_a_list_too_short_says_how_many_values_it_needs(tmp_path):
    p = problem_of(load_scene, write(tmp_path, "s.yaml", SCENE.replace("center: [1.0, 0.0]", "center: [1.0]")))
    assert p.field == "planes.table01.center" and p.message == "expected 2 values, got 1"


# -- numbers --------------------------------------------------------------------------------
@pytest.mark.parametrize("old, new, field, message", [
    ("base: [0.0, 0.0, 0.0]", "base: [.nan, 0.0, 0.0]", "robots.robot.base[0]", "finite"),
    ("base: [0.0, 0.0, 0.0]", "base: [0.0, 0.0, .inf]", "robots.robot.base[2]", "finite"),
    ("base: [0.0, 0.0, 0.0]", "base: [1.0e+6, 0.0, 0.0]", "robots.robot.base[0]", "less than or equal to 50"),
    ("center: [1.0, 0.0]", "center: [.inf, 0.0]", "planes.table01.center[0]", "finite"),
    ("height: 0.6}", "height: 0.6, yaw: .nan}", "planes.table01.yaw", "finite"),
    ("size: [0.6, 0.8]", "size: [0.0, 0.8]", "planes.table01.size[0]", "greater than or equal to 0.001"),
    ("height: 0.6}", "height: 1.0e-9}", "planes.table01.height", "greater than or equal to 0.001"),
    ("height: 0.6}", "height: 0.6, thickness: 0.7}", "planes.table01", "below the floor"),
    ("preset: D1", "preset: D1\n  base_reach: {distances: [0.6], angles: 100000}",
     "sampling.base_reach.angles", "less than or equal to 360"),
    ("preset: D1", "preset: D1\n  grasp: {angles: 300, distances: [0.0, 0.01, 0.02, 0.03]}",
     "sampling", f"at most {limits.MAX_CANDIDATES} candidates per variable"),
    ("preset: D1", "preset: D1\n  placement: {rows: 2147483648, columns: 5}",
     "sampling.placement.rows", "less than or equal to 100"),
])
def test_scene_numbers_are_checked_where_they_are_written(tmp_path, old, new, field, message):
    assert old in SCENE
    p = problem_of(load_scene, write(tmp_path, "s.yaml", SCENE.replace(old, new, 1)))
    assert p.field == field and message in p.message and p.line is not None


@pytest.mark.parametrize("old, new, field", [
    ("opening: 0.08", "opening: 1.0e-320", "hands.gripper.opening"),
    ("end_effector: panda_grasptarget", "end_effector: panda_grasptarget\n    tool_frame: {xyz: [.nan, 0, 0]}",
     "hands.gripper.tool_frame.xyz[0]"),
    ("end_effector: panda_grasptarget", "end_effector: panda_grasptarget\n    tool_frame: {rpy: [0, .inf, 0]}",
     "hands.gripper.tool_frame.rpy[1]"),
    ("reach_radius: 0.85", "reach_radius: -1", "reach_radius"),
])
def test_robot_numbers_are_checked(tmp_path, old, new, field):
    text = ROBOT.read_text()
    assert old in text
    p = problem_of(RobotDescription.from_yaml, write(tmp_path, "r.yaml", text.replace(old, new)))
    assert p.field == field


# -- names ---------------------------------------------------------------------------------
def test_a_scene_name_is_one_a_skeleton_can_write(tmp_path):
    p = problem_of(load_scene, write(tmp_path, "s.yaml", SCENE.replace("  table02:", "  'table 02':")))
    assert p.field == "planes.table 02" and p.message == "bad name 'table 02'"


# -- domains and skeletons --------------------------------------------------------------
def test_a_during_atom_may_use_only_bound_variables(tmp_path):
    data = yaml.safe_load(DOMAIN)
    pre = data["actions"]["PickUpGeneral"]["preconditions"]
    i = next(i for i, p in enumerate(pre) if isinstance(p, dict) and p.get("during"))
    pre[i]["during"] = list(pre[i]["during"]) + ["graspedBy(ghost, hand, handPose2)"]
    (tmp_path / "predicates.yaml").write_text(builtin("predicates.yaml").read_text())
    p = problem_of(load_domain, write(tmp_path, "d.yaml", yaml.safe_dump(data, sort_keys=False)))
    assert p.field.endswith(".during[2]") and "'ghost' is neither a parameter" in p.message


def test_a_skeleton_has_at_most_the_stated_number_of_actions(tmp_path):
    text = "(movebaseforpickup robot object03 binit breach)\n" * (limits.MAX_STEPS + 1)
    p = problem_of(parse_plan_text, text, "plan.txt")
    assert p.line == limits.MAX_STEPS + 1 and f"at most {limits.MAX_STEPS} actions" in p.message


def test_a_step_keeps_its_number_after_a_bad_one():
    with pytest.raises(InputError) as e:
        parse_plan_text("(a b)\n(((\n(c d)\n)))\n", "plan.txt")
    assert [p.field for p in e.value.problems] == ["step 2", "step 4"]


def test_a_long_run_of_spaces_is_read_in_linear_time(tmp_path):
    # The call pattern once had a lazy group between optional spaces: seconds per step.
    path = write(tmp_path, "s.yaml", "- 'F(" + " " * 200_000 + "x'\n")
    p = problem_of(load_skeleton, path)
    assert "cannot read action" in p.message and len(str(p)) < 800


def test_names_are_matched_whole():
    with pytest.raises(InputError):
        parse_plan_text("(a b\x0b)\n", "plan.txt")


def test_the_limits_are_documented():
    doc = (Path(__file__).parents[2] / "docs" / "limits.md").read_text()
    for name in limits.__all__:
        assert f"`{name}`" in doc, name
    assert re.search(r"\b1 MiB\b", doc) and f"{limits.MAX_VALUES:,}" in doc
