"""Which step of a failed skeleton the loop learns from, on the compiler's fake backend
(planar rules, no simulator, no planner)."""

import pytest

from skelcsp.backends.protocol import Verdict
from skelcsp.compiler import VerdictMemo, check, compile_skeleton, load_robots, options_from
from skelcsp.schemas.load import builtin, load_scene
from skelcsp.tamp.loop import SkeletonBuilder, blame
from skelcsp.tamp.mapping import load_mapping
from tests.compiler.fake_backend import FakeBackend
from tests.scenes import too_wide_to_grasp

MAPPING = load_mapping(builtin("pddl/pick-place.mapping.yaml"))
SCENE = load_scene(builtin("examples/table3-blocked.yaml"))
ROBOTS = load_robots(SCENE)


def plan_to(table):
    return [("movebaseforpickup", ("robot", "start", "object03", "table01")),
            ("pickupgeneral", ("robot", "gripper", "object03", "table01")),
            ("movebaseforputdown", ("robot", "object03", "gripper", "object03", table)),
            ("putdowngeneral", ("robot", "gripper", "object03", table))]


def run(rules, table="table03"):
    skeleton = SkeletonBuilder(MAPPING, SCENE, ROBOTS).build(plan_to(table), "<plan>")
    compiled = compile_skeleton(skeleton, scene=SCENE, domain=MAPPING.domain)
    backend = FakeBackend(SCENE, ROBOTS, rules=rules)
    options = options_from("paper", seed=0)
    result = check(compiled, backend, options)
    return result, blame(skeleton, result, SCENE, MAPPING.domain, backend, options), backend


def next_to_table03(pose):
    # On one of the rings the base poses for table03 are sampled on (0.6 and 0.75 m).
    d = ((pose.xyz[0] - 0.0) ** 2 + (pose.xyz[1] - 1.4) ** 2) ** 0.5
    return min(abs(d - 0.6), abs(d - 0.75)) < 1e-6


def test_no_base_pose_at_the_goal_table_blames_the_move_not_the_grasp():
    # Every base pose next to table03 fails, and one grasp fails too, so the search's
    # first dead end can be in the pick-up; the prefixes say the move is to blame.
    rules = {"placeable_base_pose": lambda world, **kw: Verdict.fail("fenced in") if kw["plane"] == "table03"
             else Verdict.ok()}
    result, found, _ = run(rules)
    assert result.status == "infeasible" and result.failure["stage"] == "search"
    assert found.step == 3 and found.predicates[0] == "placeableBasePose"
    assert found.prefix_checks >= 1 and "steps 1-2 are motion-feasible together" in found.evidence
    assert found.reasons and "fenced in" in found.reasons[0]


def test_a_blocked_path_is_told_from_a_missing_base_pose():
    rules = {"valid_base_path": lambda world, **kw: Verdict.fail("door closed") if next_to_table03(kw["goal"])
             else Verdict.ok()}
    result, found, _ = run(rules)
    assert result.status == "infeasible"
    assert found.step == 3 and found.predicates[0] == "validBasePath"


def test_node_consistency_failures_need_no_prefix_checks():
    rules = {"placeable_object_pose": lambda world, **kw: Verdict.fail("crate")}
    result, found, _ = run(rules, table="table02")
    assert result.failure["stage"] == "preprocessing"
    assert found.step == 4 and found.predicates == ["placeableObjectPose"] and found.prefix_checks == 0


def test_an_impossible_first_step():
    rules = {"reachable_base_pose": lambda world, **kw: Verdict.fail("no room")}
    result, found, _ = run(rules)
    assert result.failure["stage"] == "preprocessing"
    assert found.step == 1 and found.predicates == ["reachableBasePose"] and found.prefix_checks == 0


def test_the_memo_answers_prefix_checks_from_the_full_check():
    rules = {"placeable_base_pose": lambda world, **kw: Verdict.fail("fenced in") if kw["plane"] == "table03"
             else Verdict.ok()}
    skeleton = SkeletonBuilder(MAPPING, SCENE, ROBOTS).build(plan_to("table03"), "<plan>")
    compiled = compile_skeleton(skeleton, scene=SCENE, domain=MAPPING.domain)
    fake = FakeBackend(SCENE, ROBOTS, rules=rules)
    memo = VerdictMemo(fake)
    options = options_from("paper", seed=0)
    result = check(compiled, memo, options)
    asked = sum(fake.calls.values())
    found = blame(skeleton, result, SCENE, MAPPING.domain, memo, options)
    assert found.step == 3 and memo.hits > 0
    # The prefixes ask the backend little that the full check had not asked already.
    assert sum(fake.calls.values()) - asked < asked


@pytest.mark.parametrize("predicates, fact", [
    (["placeableBasePose", "validBasePath"], ("no-base-near", ("robot", "table03"))),
    (["validBasePath", "placeableBasePose"], ("no-base-path", ("robot", "object03", "table03"))),
    ([], ("no-base-near", ("robot", "table03"))),
])
def test_the_most_rejecting_predicate_picks_the_rule(predicates, fact):
    from skelcsp.tamp.loop import Blame, learn
    from skelcsp.tamp.planner import PlanOutcome

    class Known:
        def has_fact(self, predicate, args):
            return False

    outcome = PlanOutcome("plan", plan_to("table03"))
    facts, note = learn(Known(), MAPPING, outcome, Blame(3, predicates, ""))
    assert facts == [fact] and note == ""


def test_nothing_new_to_learn_says_so():
    from skelcsp.tamp.loop import Blame, learn
    from skelcsp.tamp.planner import PlanOutcome

    class KnowsAll:
        def has_fact(self, predicate, args):
            return True

    facts, note = learn(KnowsAll(), MAPPING, PlanOutcome("plan", plan_to("table03")),
                        Blame(4, ["placeableObjectPose"], ""))
    assert facts == [] and "known already: (blocked-placement object03 table03)" in note


def test_a_step_whose_pose_cannot_be_sampled_is_blamed_without_prefix_checks(tmp_path):
    # object03 is wider than the gripper opens: the pick-up has no grasp to sample.
    scene = load_scene(too_wide_to_grasp(tmp_path, "examples/table3-blocked.yaml"))
    robots = load_robots(scene)
    skeleton = SkeletonBuilder(MAPPING, scene, robots).build(plan_to("table02"), "<plan>")
    compiled = compile_skeleton(skeleton, scene=scene, domain=MAPPING.domain)
    backend = FakeBackend(scene, robots)
    options = options_from("paper", seed=0)
    result = check(compiled, backend, options)
    found = blame(skeleton, result, scene, MAPPING.domain, backend, options)
    assert result.status == "infeasible" and result.failure["stage"] == "sampling"
    assert found.step == 2 and found.predicates == ["graspableHandPose"] and found.prefix_checks == 0
    assert "no candidate" in found.evidence
