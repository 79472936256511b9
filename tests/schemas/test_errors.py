"""Every class of bad input gets file, line, field and a suggestion, all in one report."""

import textwrap

import pytest

from skelcsp.compiler import compile_skeleton
from skelcsp.schemas.errors import Diagnostic, InputError
from skelcsp.schemas.load import builtin, load_domain, load_scene
from skelcsp.schemas.skeleton import load_skeleton

SCENE = builtin("examples/table2-scene.yaml").read_text()
DOMAIN = builtin("pick-place.yaml").read_text()


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def problems(excinfo):
    return excinfo.value.problems


def test_unknown_key_is_reported_with_line_and_suggestion(tmp_path):
    path = write(tmp_path, "scene.yaml", SCENE.replace("  table01: {center", "  table01: {centre"))
    with pytest.raises(InputError) as e:
        load_scene(path)
    (p,) = [p for p in problems(e) if "centre" in p.message]
    assert p.file == str(path) and p.line == SCENE.splitlines().index(
        next(l for l in SCENE.splitlines() if l.startswith("  table01"))) + 1
    assert p.field == "planes.table01.centre"
    assert "did you mean 'center'" in p.hint


def test_all_errors_of_a_file_come_together(tmp_path):
    text = SCENE.replace("height: 0.6}", "height: -1}", 1).replace("shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05",
                                                                   "shape: boxx, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05")
    path = write(tmp_path, "scene.yaml", text)
    with pytest.raises(InputError) as e:
        load_scene(path)
    fields = sorted(p.field for p in problems(e))
    assert "planes.table01.height" in fields and "objects.object01.shape" in fields
    assert all(p.line for p in problems(e))


def test_yaml_syntax_error_has_a_line(tmp_path):
    path = write(tmp_path, "scene.yaml", "robots:\n  r: [1, 2\nplanes: {}\n")
    with pytest.raises(InputError) as e:
        load_scene(path)
    assert problems(e)[0].line is not None and "syntax" in problems(e)[0].message


def test_duplicate_key(tmp_path):
    path = write(tmp_path, "scene.yaml", SCENE + "planes: {}\n")
    with pytest.raises(InputError) as e:
        load_scene(path)
    assert "duplicate key" in problems(e)[0].message


def test_plane_the_scene_lacks(tmp_path):
    path = write(tmp_path, "scene.yaml", SCENE.replace("on: table01, xy: [0.8", "on: tabel01, xy: [0.8"))
    with pytest.raises(InputError) as e:
        load_scene(path)
    (p,) = problems(e)
    assert p.field == "objects.object03.on" and "did you mean 'table01'" in p.hint


def test_unknown_robot_plugin_suggests(tmp_path):
    path = write(tmp_path, "scene.yaml", SCENE.replace("plugin: mobile-panda", "plugin: mobile-pande"))
    with pytest.raises(InputError) as e:
        compile_skeleton(builtin("examples/table2.yaml"), scene=path)
    (p,) = problems(e)
    assert p.field == "robots.robot.plugin" and "mobile-panda" in p.message


def test_predicate_not_in_catalogue(tmp_path):
    path = write(tmp_path, "domain.yaml", DOMAIN.replace("- reachableBasePose(robot", "- reachableBasPose(robot", 1)
                 .replace("catalogue: predicates.yaml", f"catalogue: {builtin('predicates.yaml')}"))
    with pytest.raises(InputError) as e:
        load_domain(path)
    (p,) = problems(e)
    assert "reachableBasPose" in p.message and "did you mean 'reachableBasePose'" in p.hint
    assert p.field == "actions.MoveBaseForPickUp.preconditions[2]"
    assert DOMAIN.splitlines()[p.line - 1].strip().startswith("- reachableBas")


def test_wrong_predicate_arity_in_domain(tmp_path):
    path = write(tmp_path, "domain.yaml", DOMAIN.replace("- reachableBasePose(robot, obj, objLoc, baseLoc1)",
                                                         "- reachableBasePose(robot, obj, baseLoc1)")
                 .replace("catalogue: predicates.yaml", f"catalogue: {builtin('predicates.yaml')}"))
    with pytest.raises(InputError) as e:
        load_domain(path)
    assert "takes 4 arguments" in problems(e)[0].message


SKELETON = """\
skeleton:
  - MoveBaseForPickUp(robot, object03, Binit, Breach)
  - PickUpGeneral(gripper, object03, Hinit, Hpre, Hgrasp, Hpost)
  - MoveBaseForPutDown(robot, gripper, object03, table02, Breach, Bplace)
  - PutDownGeneral(gripper, object03, table02, Oplace, Hinit, Hlow, Hplace, Hret)
"""


def test_unknown_action_suggests_the_closest(tmp_path):
    path = write(tmp_path, "s.yaml", SKELETON.replace("PickUpGeneral", "PickupGenral"))
    with pytest.raises(InputError) as e:
        compile_skeleton(path)
    (p,) = problems(e)
    assert p.line == 3 and "did you mean 'PickUpGeneral'" in p.hint


def test_wrong_argument_count(tmp_path):
    path = write(tmp_path, "s.yaml", SKELETON.replace("(robot, object03, Binit, Breach)", "(robot, object03, Breach)"))
    with pytest.raises(InputError) as e:
        compile_skeleton(path)
    (p,) = problems(e)
    assert p.line == 2 and "takes 4 arguments" in p.message


def test_pose_reference_used_at_two_types(tmp_path):
    path = write(tmp_path, "s.yaml", SKELETON.replace("Hinit, Hpre, Hgrasp, Hpost)", "Hinit, Hpre, Breach, Hpost)"))
    with pytest.raises(InputError) as e:
        compile_skeleton(path)
    assert any("'Breach' is a base_pose" in p.message and p.line == 3 for p in problems(e))


def test_object_the_scene_lacks_and_all_steps_reported(tmp_path):
    text = SKELETON.replace("(robot, object03, Binit", "(robot, object3, Binit").replace("table02, Breach", "table2, Breach")
    path = write(tmp_path, "s.yaml", text)
    with pytest.raises(InputError) as e:
        compile_skeleton(path)
    msgs = {p.line: p for p in problems(e)}
    assert "did you mean 'object03'" in msgs[2].hint
    assert "did you mean 'table02'" in msgs[4].hint


def test_state_precondition_that_does_not_hold(tmp_path):
    # picking up again what the hand already holds
    text = SKELETON.replace("  - MoveBaseForPutDown", "  - PickUpGeneral(gripper, object03, Hinit, Hpre2, Hgrasp2, Hpost2)\n  - MoveBaseForPutDown")
    path = write(tmp_path, "s.yaml", text)
    with pytest.raises(InputError) as e:
        compile_skeleton(path)
    assert problems(e) and all(p.line == 4 and "does not hold" in p.message for p in problems(e))
    assert any("objectAt(object03" in p.message for p in problems(e))


def test_plan_text_errors_have_lines(tmp_path):
    path = write(tmp_path, "plan", "; header\n(movebaseforpickup robot object03 binit breach)\n(pickup gripper\n")
    with pytest.raises(InputError) as e:
        load_skeleton(path)
    assert problems(e)[0].line == 3


def test_misspelt_initial_reference_is_explained(tmp_path):
    path = write(tmp_path, "s.yaml", SKELETON.replace("Binit, Breach)", "Bint, Breach)"))
    with pytest.raises(InputError) as e:
        compile_skeleton(path)
    assert any("Bint" in p.message for p in problems(e))


def test_only_state_preconditions_are_negated_and_a_negated_one_binds_nothing(tmp_path):
    base = DOMAIN.replace("catalogue: predicates.yaml", f"catalogue: {builtin('predicates.yaml')}")
    path = write(tmp_path, "domain.yaml", base.replace("- reachableBasePose(robot", "- not reachableBasePose(robot", 1))
    with pytest.raises(InputError) as e:
        load_domain(path)
    (p,) = problems(e)
    assert "only a state precondition can be negated" in p.message and p.line is not None
    # `above` in `not stackedOn(above, obj)` matches anything: a pose precondition may not use it.
    path = write(tmp_path, "domain.yaml", base.replace("      - handAt(hand, handPose0)\n      - graspableHandPose(robot, hand, obj, objLoc, baseLoc, handPose2)",
                                                       "      - handAt(hand, handPose0)\n      - graspableHandPose(robot, hand, above, objLoc, baseLoc, handPose2)", 1))
    with pytest.raises(InputError) as e:
        load_domain(path)
    assert any("'above' is neither a parameter nor bound" in p.message for p in problems(e))


def test_an_input_error_reports_its_count_then_each_problem_up_to_a_limit():
    err = InputError([Diagnostic("a.yaml", k, 1, f"f{k}", "bad") for k in (1, 2, 3)])
    lines = err.report()
    assert lines[0] == "3 problems in the input:" and len(lines) == 4
    assert all(line.startswith("  a.yaml:") for line in lines[1:])
    assert err.report(2)[1:] == lines[1:3] + ["  ... and 1 more"]
    assert InputError([Diagnostic("a.yaml", 1, 1, "f", "bad")]).report()[0] == "1 problem in the input:"
