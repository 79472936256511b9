"""The benchmark problems of Lagriffoul et al. (2018) through the TAMP loop: the
non-monotonic problem learns what stands in the way and puts it back; sorting in clutter
moves the cartons before the cans behind them (docs/planning.md)."""

import pytest

for needed in ("unified_planning", "up_fast_downward", "pybullet"):
    pytest.importorskip(needed)

from skelcsp.schemas.load import builtin  # noqa: E402
from skelcsp.schemas.scene import Scene  # noqa: E402
from skelcsp.tamp import plan_and_check  # noqa: E402
from skelcsp.tamp.loop import Blame, culprit  # noqa: E402
from skelcsp.tamp.mapping import load_mapping  # noqa: E402

PDDL = builtin("pddl")
DOMAIN = PDDL / "rearrange.pddl"
EXAMPLES = builtin("examples")


def test_the_non_monotonic_problem_moves_the_board_away_and_back():
    result = plan_and_check(DOMAIN, PDDL / "nonmonotonic.pddl", scene=EXAMPLES / "nonmonotonic.yaml")
    assert result.status == "feasible", result.reason
    assert result.planner_calls == 2
    first, second = result.attempts
    # The straight plan fails putting the target on the shelf, where the board is named.
    assert first.blame.step == 4 and first.learned == ["(obstructs board shelf)", "(blocked shelf)"]
    plan = second.plan
    assert plan[1] == "(pickupgeneral robot gripper board shelf)"
    assert plan.index("(putdowngeneral robot gripper target shelf)") < plan.index("(putback robot gripper board shelf)")
    # putback puts the board where it stood: its initial pose reference.
    assert second.skeleton[-1].startswith("(PutDownGeneral gripper board shelf Oinit_board ")


def test_sorting_in_clutter_moves_each_carton_before_the_can_behind_it():
    result = plan_and_check(DOMAIN, PDDL / "sorting.pddl", scene=EXAMPLES / "sorting.yaml")
    assert result.status == "feasible", result.reason
    plan = result.feasible.plan
    picks = [step.split()[3] for step in plan if step.startswith("(pickupgeneral")]
    assert sorted(picks) == ["blue1", "blue2", "carton1", "carton2", "red1", "red2"]
    assert picks.index("carton1") < picks.index("red1") and picks.index("carton2") < picks.index("red2")
    placed = {step.split()[3]: step.split()[4].rstrip(")") for step in plan if step.startswith("(putdowngeneral")}
    assert placed["red1"] == placed["red2"] == "table02" and placed["blue1"] == placed["blue2"] == "table03"


def test_the_culprit_is_the_object_named_most_that_has_not_moved():
    scene = Scene.model_validate({
        "robots": {"robot": {"plugin": "mobile-panda"}},
        "planes": {"t": {"center": [1.0, 0.0], "size": [0.6, 0.8], "height": 0.6}},
        "objects": {n: {"shape": "box", "size": [0.05, 0.05, 0.1], "on": "t", "xy": [0.8 + 0.1 * i, 0.0]}
                    for i, n in enumerate(["target", "board", "Crate"])}})
    mapping = load_mapping(PDDL / "rearrange.mapping.yaml")
    found = Blame(2, ["graspableHandPose"], "", ["5x graspableHandPose: robot/panda_hand collides with board",
                                                  "7x graspableHandPose: held target collides with crate (+1 more)",
                                                  "2x graspableHandPose: no IK solution"])
    actions = [("movebaseforpickup", ("robot", "start", "target", "t")), ("pickupgeneral", ("robot", "gripper", "target", "t"))]
    assert culprit(found, scene, mapping, actions) == "crate"   # a PDDL name
    # The crate moved earlier: it no longer stands where it started.
    moved = [("pickupgeneral", ("robot", "gripper", "crate", "t")), ("putdowngeneral", ("robot", "gripper", "crate", "t"))]
    assert culprit(Blame(4, [], "", found.reasons), scene, mapping, moved + actions) == "board"
    assert culprit(Blame(2, [], "", ["3x graspableHandPose: no IK solution"]), scene, mapping, actions) is None


def test_putback_takes_the_initial_pose_and_learn_rules_give_alternatives():
    mapping = load_mapping(PDDL / "rearrange.mapping.yaml")
    putback = mapping.actions["putback"]
    assert putback.sources["objLoc"].kind == "initial" and putback.sources["objLoc"].name == "o"
    first, fallback = mapping.actions["pickupgeneral"].learn["*"]
    assert [t.text for t in first] == ["(obstructs ?culprit ?o)", "(blocked ?o)"] and first[0].needs_culprit
    args = ("robot", "gripper", "red1", "table01")
    assert first[0].ground(args) is None and first[0].ground(args, "carton1") == ("obstructs", ("carton1", "red1"))
    assert [t.ground(args) for t in fallback] == [("ungraspable", ("gripper", "red1"))]
