import math

import pytest

from skelcsp.compiler import compile_skeleton
from skelcsp.schemas.load import builtin, load_scene
from skelcsp.schemas.skeleton import parse_plan_text

TABLE10_D1 = {"Breach": 16, "Hgrasp": 8, "Hpre": 24, "Hpost": 24, "Oplace": 10,
              "Bplace": 16, "Hplace": 8, "Hlow": 24, "Hret": 24}


def sizes(compiled):
    return {v["name"]: v["domain_size"] for v in compiled.describe()["variables"]}


def test_d1_gives_table10_sizes():
    compiled = compile_skeleton(builtin("examples/table2.yaml"))
    assert sizes(compiled) == TABLE10_D1


def test_d2_doubles_every_row():
    scene = load_scene(builtin("examples/table2-scene.yaml"))
    d2 = scene.model_copy(update={"sampling": scene.sampling.model_copy(update={"preset": "D2"})})
    assert d2.source is scene.source  # a copy keeps where the scene was read from
    compiled = compile_skeleton(builtin("examples/table2.yaml"), scene=d2)
    assert sizes(compiled) == {k: 2 * v for k, v in TABLE10_D1.items()}


def test_initial_poses_are_constants_and_shared_references_one_variable():
    compiled = compile_skeleton(builtin("examples/table2.yaml"))
    names = [v["name"] for v in compiled.describe()["variables"]]
    assert "Binit" not in names and "Hinit" not in names and "Oinit" not in names
    assert names.count("Breach") == 1  # used by three actions, one variable
    assert set(compiled.model.constants) >= {"Binit", "Hinit", "Oinit"}


def test_plan_text_matches_case_insensitively():
    text = builtin("examples/table2.txt").read_text()
    compiled = compile_skeleton(parse_plan_text(text, "table2.txt"))
    assert sorted(s.lower() for s in sizes(compiled)) == sorted(k.lower() for k in TABLE10_D1)
    assert sorted(sizes(compiled).values()) == sorted(TABLE10_D1.values())


def test_constraints_follow_table6():
    d = compile_skeleton(builtin("examples/table2.yaml")).describe()
    by_pred = {}
    for c in d["constraints"]:
        by_pred.setdefault(c["predicate"], []).append(c)
    assert [c["variables"] for c in by_pred["reachableBasePose"]] == [["Breach"]]
    assert [c["variables"] for c in by_pred["placeableObjectPose"]] == [["Oplace"]]
    # unary constraints are the ones node consistency handles (section 4.2)
    unary = sorted(c["predicate"] for c in d["constraints"] if len(c["scope"]) == 1)
    assert unary == ["placeableObjectPose", "reachableBasePose", "uprightCarry", "validBasePath"]
    assert len(by_pred["validHandPath"]) == 8 and len(by_pred["validBasePath"]) == 2
    kinds = {c["predicate"]: c["kind"] for c in d["constraints"]}
    assert kinds["validHandPath"] == kinds["validBasePath"] == "path"
    assert kinds["graspableHandPose"] == "pose"
    # the held object's grasp is read by every check made while carrying it
    carry = [c for c in d["constraints"] if c["step"] == 3]
    assert all("Hgrasp" in c["scope"] for c in carry)


def test_paper_order_matches_table8():
    d = compile_skeleton(builtin("examples/table2.yaml")).describe()
    order = d["order"]
    assert order[0] == "Breach" and order[1] == "Hgrasp"
    assert set(order[2:4]) == {"Hpre", "Hpost"}
    assert order[4:7] == ["Oplace", "Bplace", "Hplace"]
    assert set(order[7:]) == {"Hlow", "Hret"}


def test_grasp_candidates_face_the_object():
    compiled = compile_skeleton(builtin("examples/table2.yaml"))
    var = compiled.model.variables["Hgrasp"]
    obj = compiled.model.constants["Oinit"]
    for cand in var.domain:
        world = obj * cand.rel
        approach = world.rotation()[:, 2]
        to_obj = [o - w for o, w in zip(obj.xyz, world.xyz)]
        # at d = 0 the hand sits at the centre, so check the approach is horizontal
        assert abs(approach[2]) < 1e-5
        assert math.isclose(sum(a * a for a in approach), 1.0, rel_tol=1e-5)
        assert max(abs(t) for t in to_obj) < 1e-5


def test_pregrasp_candidates_back_off_along_approach():
    compiled = compile_skeleton(builtin("examples/table2.yaml"))
    grasps = {c.note: c.rel for c in compiled.model.variables["Hgrasp"].domain}
    for cand in compiled.model.variables["Hpre"].domain:
        grasp, back = cand.note.rsplit(" back ", 1)
        offset = grasps[grasp].inverse() * cand.rel
        assert offset.xyz == pytest.approx((0.0, 0.0, -float(back)), abs=1e-5)


def test_placements_lie_inside_the_padding():
    compiled = compile_skeleton(builtin("examples/table2.yaml"))
    plane = compiled.scene.planes["table02"]
    for cand in compiled.model.variables["Oplace"].domain:
        x, y, z = cand.rel.xyz
        assert abs(x - plane.center[0]) <= plane.size[0] / 2 - 0.1 + 1e-9
        assert abs(y - plane.center[1]) <= plane.size[1] / 2 - 0.1 + 1e-9
        assert z > plane.height


def test_compile_json_shape():
    d = compile_skeleton(builtin("examples/table2.yaml")).describe()
    assert set(d) >= {"variables", "constraints", "order"}
    assert set(d["variables"][0]) >= {"name", "type", "domain_size"}
    assert set(d["constraints"][0]) >= {"predicate", "kind", "variables"}
