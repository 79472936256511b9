"""The TAMP loop on the shipped problems, end to end: Fast Downward, the mapping, and
motion checks on PyBullet."""

import json

import pytest

pytest.importorskip("unified_planning")
pytest.importorskip("up_fast_downward")
pytest.importorskip("pybullet")

from skelcsp.cli import main  # noqa: E402
from skelcsp.schemas.load import builtin  # noqa: E402
from skelcsp.tamp import plan_and_check  # noqa: E402

PDDL = builtin("pddl")
DOMAIN = PDDL / "pick-place.pddl"
EXAMPLES = builtin("examples")


@pytest.fixture(scope="module")
def blocked():
    return plan_and_check(DOMAIN, PDDL / "table3-blocked.pddl", scene=EXAMPLES / "table3-blocked.yaml")


@pytest.fixture(scope="module")
def infeasible():
    return plan_and_check(DOMAIN, PDDL / "table3-infeasible.pddl", scene=EXAMPLES / "table3-infeasible.yaml")


def test_the_first_plan_is_feasible_json_only_on_stdout(capfd, tmp_path):
    code = main(["plan", str(DOMAIN), str(PDDL / "table2.pddl"), "--json"])
    out = capfd.readouterr().out
    loop = json.loads(out)   # nothing but JSON on fd 1, pybullet's banner included
    assert code == 0 and loop["status"] == "feasible" and loop["planner_calls"] == 1
    assert loop["learned"] == []
    # The paper's Table 2 skeleton, pose reference for pose reference.
    assert [s.lower() for s in loop["skeleton"]] == [
        line for line in builtin("examples/table2.txt").read_text().lower().splitlines() if line.startswith("(")]
    assert set(loop["bindings"]) == {"Breach", "Hpre", "Hgrasp", "Hpost", "Bplace", "Oplace", "Hlow", "Hplace", "Hret"}
    # The skeleton, as Fast Downward plan text, is what `skelcsp check` reads.
    plan_file = tmp_path / "sas_plan"
    plan_file.write_text("\n".join(loop["skeleton"]) + "\n")
    assert main(["check", str(plan_file), "--json"]) == 0
    assert json.loads(capfd.readouterr().out)["status"] == "feasible"


def test_a_blocked_goal_table_is_learned_and_the_other_one_used(blocked):
    assert blocked.status == "feasible" and blocked.planner_calls == 2
    first, second = blocked.attempts
    assert first.plan[-1] == "(putdowngeneral robot gripper object03 table02)"
    assert first.status == "infeasible" and first.failure["stage"] == "preprocessing"
    assert first.blame.step == 4 and first.blame.predicates == ["placeableObjectPose"]
    assert any("collides with crate" in r for r in first.blame.reasons)
    assert first.learned == ["(blocked-placement object03 table02)"]
    assert second.status == "feasible" and second.plan[-1] == "(putdowngeneral robot gripper object03 table03)"
    assert blocked.learned == ["(blocked-placement object03 table02)"]
    assert blocked.feasible is second and second.result.bindings["Oplace"]["candidate"].startswith("table03")


def test_no_feasible_plan_lists_every_plan_and_why(infeasible):
    assert infeasible.status == "infeasible" and infeasible.planner_calls == 3
    assert "finds no plan" in infeasible.reason
    first, second = infeasible.attempts
    assert first.learned == ["(blocked-placement object03 table02)"]
    # The solver's first dead end is in the pick-up (a grasp that fails for one base
    # pose); checking prefixes puts the blame where it belongs, at the move to table03.
    assert second.blame.step == 3 and second.blame.prefix_checks >= 1
    assert second.blame.predicates[0] == "placeableBasePose"
    assert any("barrier" in r for r in second.blame.reasons)
    assert second.learned == ["(no-base-near robot table03)"]
    d = infeasible.to_dict()
    assert [a["learned"] for a in d["attempts"]] == [["(blocked-placement object03 table02)"],
                                                     ["(no-base-near robot table03)"]]
    assert d["bindings"] is None and d["plan"] is None


def test_the_bound_on_plans(capfd):
    code = main(["plan", str(DOMAIN), str(PDDL / "table3-blocked.pddl"),
                 "--scene", str(EXAMPLES / "table3-blocked.yaml"), "--max-plans", "1", "--json"])
    loop = json.loads(capfd.readouterr().out)
    assert code == 1 and loop["planner_calls"] == 1 and "--max-plans" in loop["reason"]


def test_human_output_says_what_was_learned(capfd):
    code = main(["plan", str(DOMAIN), str(PDDL / "table3-infeasible.pddl"),
                 "--scene", str(EXAMPLES / "table3-infeasible.yaml")])
    out = capfd.readouterr().out
    assert code == 1
    assert "learned: (blocked-placement object03 table02)" in out
    assert "breaks at step 3" in out and "plans tried:" in out
