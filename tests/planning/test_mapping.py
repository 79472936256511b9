"""The PDDL-to-YAML mapping file on its own, the skeletons it builds, and the missing
extra. Nothing here needs unified-planning or a simulator."""

import sys

import pytest

from skelcsp.cli import main
from skelcsp.compiler import compile_skeleton, load_robots
from skelcsp.schemas.errors import InputError
from skelcsp.schemas.load import builtin, load_scene
from skelcsp.schemas.skeleton import load_skeleton
from skelcsp.tamp.loop import SkeletonBuilder, skeleton_text
from skelcsp.tamp.mapping import default_mapping_path, load_mapping

PDDL = builtin("pddl")
MAPPING = PDDL / "pick-place.mapping.yaml"


def write_mapping(tmp_path, old, new):
    text = MAPPING.read_text().replace("domain: ../pick-place.yaml", f"domain: {builtin('pick-place.yaml')}")
    assert old in text
    path = tmp_path / "m.mapping.yaml"
    path.write_text(text.replace(old, new))
    return path


def problems_of(path):
    with pytest.raises(InputError) as info:
        load_mapping(path)
    return info.value.problems


def test_shipped_mapping_loads_and_sits_next_to_the_domain():
    assert default_mapping_path(PDDL / "pick-place.pddl") == MAPPING
    m = load_mapping(MAPPING)
    move = m.actions["movebaseforpickup"]
    assert move.schema == "MoveBaseForPickUp"
    assert [(y, s.kind) for y, s in move.sources.items()] == [
        ("robot", "param"), ("obj", "param"), ("baseLoc0", "current"), ("baseLoc1", "new")]
    assert m.actions["putdowngeneral"].learn["*"][0][0].ground(("robot", "gripper", "object03", "table02")) == (
        "blocked-placement", ("object03", "table02"))


def test_unknown_yaml_action_and_parameter_name_the_line_and_the_closest_name(tmp_path):
    path = write_mapping(tmp_path, "action: PutDownGeneral", "action: PutDownGenerl")
    (p,) = problems_of(path)
    assert p.line is not None and "actions.putdowngeneral.action" in str(p)
    assert "did you mean 'PutDownGeneral'" in str(p)
    path = write_mapping(tmp_path, "handPose3: new Hpost}", "handPose3: new Hpost, hnad: h}")
    (p,) = problems_of(path)
    assert "PickUpGeneral has no parameter 'hnad'" in str(p) and "'hand'" in str(p)


def test_every_schema_parameter_needs_a_source_of_its_kind(tmp_path):
    path = write_mapping(tmp_path, "obj: o, baseLoc0: current, baseLoc1: new Breach}",
                         "baseLoc0: current, baseLoc1: o}")
    text = "\n".join(map(str, problems_of(path)))
    assert "MoveBaseForPickUp's obj is not mapped" in text
    assert "baseLoc1 is a base_pose" in text and "`current` or `new <Name>`" in text
    path = write_mapping(tmp_path, "handPose1: new Hpre", "handPose1: current")
    (p,) = problems_of(path)
    assert "`current` needs a state precondition of PickUpGeneral that names handPose1" in str(p)
    path = write_mapping(tmp_path, "{hand: h, obj: o, handPose0", "{hand: x, obj: o, handPose0")
    (p,) = problems_of(path)
    assert "'x' is not one of this action's parameters (r, h, o, p)" in str(p)


def test_learn_rules_are_checked(tmp_path):
    path = write_mapping(tmp_path, '"*": (ungraspable ?h ?o)', 'graspableHandPos: (ungraspable ?h ?x)')
    (p,) = problems_of(path)
    assert "unknown predicate 'graspableHandPos'" in str(p) and "graspableHandPose" in str(p)
    path = write_mapping(tmp_path, '"*": (ungraspable ?h ?o)', 'placeableObjectPose: (ungraspable ?h ?o)')
    (p,) = problems_of(path)
    assert "placeableObjectPose is not a pose or path precondition of PickUpGeneral" in str(p)
    path = write_mapping(tmp_path, '"*": (ungraspable ?h ?o)', '"*": (ungraspable ?h ?x)')
    (p,) = problems_of(path)
    assert "?x is not one of this action's parameters" in str(p)
    path = write_mapping(tmp_path, '"*": (ungraspable ?h ?o)', '"*": ungraspable(h, o)')
    (p,) = problems_of(path)
    assert "expected a PDDL fact" in str(p) and p.line is not None


TABLE2_PLAN = [("movebaseforpickup", ("robot", "start", "object03", "table01")),
               ("pickupgeneral", ("robot", "gripper", "object03", "table01")),
               ("movebaseforputdown", ("robot", "object03", "gripper", "object03", "table02")),
               ("putdowngeneral", ("robot", "gripper", "object03", "table02"))]


def builder(scene=None):
    scene = load_scene(scene)
    return SkeletonBuilder(load_mapping(MAPPING), scene, load_robots(scene)), scene


def test_the_table2_plan_becomes_the_papers_skeleton():
    b, _ = builder()
    skeleton = b.build(TABLE2_PLAN, "<plan>")
    paper = load_skeleton(builtin("examples/table2.yaml"))
    assert [(s.action, s.args) for s in skeleton.steps] == [(s.action, s.args) for s in paper.steps]


def test_two_pick_and_places_get_fresh_references_and_track_the_base():
    b, scene = builder()
    plan = TABLE2_PLAN + [("movebaseforpickup", ("robot", "table02", "object01", "table01")),
                          ("pickupgeneral", ("robot", "gripper", "object01", "table01")),
                          ("movebaseforputdown", ("robot", "object01", "gripper", "object01", "table02")),
                          ("putdowngeneral", ("robot", "gripper", "object01", "table02"))]
    skeleton = b.build(plan, "<plan>")
    assert skeleton_text(skeleton)[4:] == [
        "(MoveBaseForPickUp robot object01 Bplace Breach2)",
        "(PickUpGeneral gripper object01 Hinit Hpre2 Hgrasp2 Hpost2)",
        "(MoveBaseForPutDown robot gripper object01 table02 Breach2 Bplace2)",
        "(PutDownGeneral gripper object01 table02 Oplace2 Hinit Hlow2 Hplace2 Hret2)"]
    compiled = compile_skeleton(skeleton, scene=scene)
    assert len(compiled.model.variables) == 18


def test_a_plan_the_yaml_domain_does_not_allow_is_reported_at_its_step():
    b, scene = builder()
    skeleton = b.build([TABLE2_PLAN[3]], "<plan 1 of p.pddl>")
    with pytest.raises(InputError) as info:
        compile_skeleton(skeleton, scene=scene)
    text = str(info.value)
    assert "<plan 1 of p.pddl>:1" in text and "graspedBy" in text


def test_without_the_planning_extra_plan_says_which_extra_to_install(monkeypatch, capsys):
    # A None entry in sys.modules makes `import unified_planning` raise ImportError.
    monkeypatch.setitem(sys.modules, "unified_planning", None)
    code = main(["plan", str(PDDL / "pick-place.pddl"), str(PDDL / "table2.pddl")])
    err = capsys.readouterr().err
    assert code == 2 and "skelcsp[planning]" in err and "unified-planning" in err
