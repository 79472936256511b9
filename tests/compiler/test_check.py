"""The compile -> solve -> explain pipeline on the fake backend."""

import math

from skelcsp.backends.protocol import Verdict
from skelcsp.compiler import PRESETS, VerdictMemo, check, options_from
from skelcsp.compiler._constraints import PredicateConstraint

from .fake_backend import FakeBackend, compile_fake


def every_constraint_holds(compiled, backend, solution):
    memo = VerdictMemo(backend)
    return all(PredicateConstraint(s, compiled.model, memo).evaluate(solution).holds
               for s in compiled.model.constraints)


def test_feasible_solution_satisfies_every_constraint():
    compiled = compile_fake()
    backend = FakeBackend(compiled.scene, None)
    for name in PRESETS:
        result = check(compiled, backend, options_from(name))
        assert result.status == "feasible", name
        assert set(result.bindings) == set(compiled.model.variables)
        assert every_constraint_holds(compiled, FakeBackend(compiled.scene, None), result.solution)


def test_bindings_are_world_poses():
    compiled = compile_fake()
    result = check(compiled, FakeBackend(compiled.scene, None))
    oplace = result.bindings["Oplace"]["xyz"]
    hplace = result.bindings["Hplace"]["xyz"]
    # the hand at the place pose sits at the placed object's centre (grasp d = 0)
    assert math.dist(oplace, hplace) < 1e-6
    assert result.bindings["Breach"]["xyz"][2] == 0.0


def test_infeasible_by_preprocessing_names_variable_constraint_and_reasons():
    compiled = compile_fake()
    rules = {"reachable_base_pose": lambda world, **k: Verdict.fail("robot/base collides with wall")}
    result = check(compiled, FakeBackend(compiled.scene, None, rules=rules))
    assert result.status == "infeasible"
    assert "Breach" in result.reason and "reachableBasePose" in result.reason and "16" in result.reason
    assert result.details == ["16x reachableBasePose: robot/base collides with wall"]


def test_infeasible_in_search_names_the_emptied_domain():
    compiled = compile_fake()
    rules = {"graspable_hand_pose": lambda world, **k: Verdict.fail("no IK solution")}
    result = check(compiled, FakeBackend(compiled.scene, None, rules=rules))
    assert result.status == "infeasible"
    assert "Hgrasp" in result.reason and "graspableHandPose" in result.reason
    assert any("no IK solution" in d for d in result.details)


def test_side_grasps_that_hit_the_objects_table_suggest_top_grasps():
    compiled = compile_fake()
    hit = {"graspable_hand_pose": lambda world, **k: Verdict.fail("robot/ee collides with table01")}
    result = check(compiled, FakeBackend(compiled.scene, None, rules=hit))
    assert result.status == "infeasible"
    assert result.details[-1].startswith("object03's side grasps put the gripper into table01, which object03 stands on")
    assert "objects.object03.grasp: {types: [side, top]}" in result.details[-1]
    # The arm, not the gripper, or another body: no such hint.
    for reason in ("robot/link5 collides with table01", "robot/ee collides with table02"):
        other = {"graspable_hand_pose": lambda world, reason=reason, **k: Verdict.fail(reason)}
        result = check(compiled, FakeBackend(compiled.scene, None, rules=other))
        assert result.status == "infeasible" and not any("side grasps" in d for d in result.details), reason


def test_no_top_grasp_hint_when_most_grasps_find_no_ik():
    # A robot that cannot reach down to a low table: most grasps have no IK, a finger
    # grazes the table in one. The object is not what is low.
    compiled = compile_fake()
    calls = []

    def mostly_out_of_reach(world, **k):
        calls.append(1)
        return Verdict.fail("robot/ee collides with table01" if len(calls) % 4 == 0 else "no IK solution")

    result = check(compiled, FakeBackend(compiled.scene, None, rules={"graspable_hand_pose": mostly_out_of_reach}))
    assert result.status == "infeasible"
    assert any("no IK solution" in d for d in result.details)
    assert any("collides with table01" in d for d in result.details)
    assert not any("side grasps" in d for d in result.details)


def test_solving_twice_gives_the_same_answer_and_counts():
    compiled = compile_fake()
    first = check(compiled, FakeBackend(compiled.scene, None))
    second = check(compiled, FakeBackend(compiled.scene, None))
    assert first.bindings == second.bindings
    drop = lambda s: {k: v for k, v in s.items() if not k.startswith("seconds")}
    assert drop(first.stats) == drop(second.stats)


def test_pose_only_forward_checking_makes_no_path_check_on_a_rejected_pose():
    compiled = compile_fake()
    # only one grasp angle works: forward checking removes the others before any path check
    rules = {"graspable_hand_pose": lambda world, **k: Verdict(abs(k["hand_pose"].xyz[1]) < 1e-6
                                                              and k["hand_pose"].rotation()[0, 2] > 0.5, "no IK")}
    backend = FakeBackend(compiled.scene, None, rules=rules)
    result = check(compiled, backend)
    assert result.status == "feasible"
    assert result.stats["path_checks"] <= result.stats["path_constraints"]


def test_a_placed_object_is_an_obstacle_for_the_next_placement():
    compiled = compile_fake("examples/p2.yaml")

    def apart(world, obj, plane, obj_pose):
        for other, pose in world.objects:
            if other != obj and math.dist(pose.xyz, obj_pose.xyz) < 0.1:
                return Verdict.fail(f"{obj} collides with {other}")
        return Verdict.ok()

    result = check(compiled, FakeBackend(compiled.scene, None, rules={"placeable_object_pose": apart}))
    assert result.status == "feasible"
    assert math.dist(result.bindings["Oplace1"]["xyz"], result.bindings["Oplace2"]["xyz"]) >= 0.1
    # the second placement's check reads the first placement
    spec = [c for c in compiled.model.constraints if c.predicate == "placeableObjectPose"][1]
    assert "Oplace1" in spec.scope


def test_held_object_travels_with_the_hand_in_checks():
    compiled = compile_fake()
    seen = []

    def record(world, **k):
        seen.append(world.held)
        return Verdict.ok()

    check(compiled, FakeBackend(compiled.scene, None, rules={"valid_base_path": record}))
    # first base move carries nothing, second carries object03 with the chosen grasp
    assert () in seen and any(h and h[0].obj == "object03" for h in seen)


def test_progress_is_reported_before_every_backend_question():
    compiled = compile_fake()
    seen = []
    result = check(compiled, FakeBackend(compiled.scene, None), progress=seen.append)
    assert len(seen) == result.stats["pose_checks"] + result.stats["path_checks"]
    # each report comes before its question: the counts so far, then one more
    assert [p.pose_checks + p.path_checks for p in seen] == list(range(len(seen)))
    assert seen[0].binding is None and seen[0].nodes == 0   # node consistency first
    assert {p.binding for p in seen if p.nodes} <= set(compiled.model.variables)
    nodes = [p.nodes for p in seen]
    assert nodes == sorted(nodes) and nodes[-1] <= result.stats["nodes"]
    assert {p.asking for p in seen} >= {"reachable_base_pose", "graspable_hand_pose", "valid_hand_path"}
