"""Trajectories on the fake backend: kept from the verdicts, in skeleton order, densified,
timed, written and read back; configurations on hand-pose bindings; candidates the
search rejected are not "kept"."""

import json
import math

import pytest

from skelcsp.backends.protocol import Verdict
from skelcsp.compiler import (TRAJECTORY_SCHEMA, check, read_trajectories, timestamps,
                              trajectory_document)
from skelcsp.compiler._trajectory import WAYPOINT_STEP
from skelcsp.schemas.errors import InputError

from .fake_backend import FakeBackend, compile_fake


def planner(calls):
    """Path hooks that return a path through one detour, and count their questions."""

    def base(world, robot, start, goal):
        calls.append("base")
        mid = ((start.xyz[0] + goal.xyz[0]) / 2, (start.xyz[1] + goal.xyz[1]) / 2 + 0.5, goal.yaw)
        return Verdict.ok(path=[(start.xyz[0], start.xyz[1], start.yaw), mid,
                                (goal.xyz[0], goal.xyz[1], goal.yaw)], resolution=(0.01, 0.01, 0.02))

    def hand(world, robot, hand, base, start, goal):
        calls.append("hand")
        return Verdict.ok(path=[(0.0,), (1.0,)], resolution=(0.02,))

    def grasp(world, **k):
        return Verdict.ok(configuration=(0.25,))

    return {"valid_base_path": base, "valid_hand_path": hand, "graspable_hand_pose": grasp}


@pytest.fixture(scope="module")
def solved():
    compiled = compile_fake()
    calls = []
    result = check(compiled, FakeBackend(compiled.scene, None, rules=planner(calls)))
    assert result.status == "feasible"
    return compiled, result, calls


def test_one_trajectory_per_path_constraint_in_skeleton_order(solved):
    compiled, result, _ = solved
    paths = [c.label for c in compiled.model.constraints if c.kind == "path"]
    assert [t.constraint for t in result.trajectories] == paths
    assert [t.step for t in result.trajectories] == sorted(t.step for t in result.trajectories)
    base = [t for t in result.trajectories if t.kind == "base"]
    arm = [t for t in result.trajectories if t.kind == "arm"]
    assert base and arm
    assert all(t.joints == ("x", "y", "yaw") and t.hand is None and t.base is None for t in base)
    assert all(t.joints == ("j1",) and t.hand == "gripper" and t.base is not None for t in arm)
    assert all(t.resolution == (0.02,) for t in arm)


def test_paths_are_kept_not_planned_again(solved):
    _, result, calls = solved
    # Every path question reached the backend once, during the search.
    assert len(calls) == result.stats["path_checks"]


def test_waypoints_keep_the_plan_dense_and_end_where_it_ends(solved):
    compiled, result, _ = solved
    for t in result.trajectories:
        assert len(t.waypoints) == len(t.times) == len(t.held)
        for a, b in zip(t.waypoints, t.waypoints[1:]):
            assert max(abs(y - x) for x, y in zip(a, b)) <= WAYPOINT_STEP + 1e-9
    first = result.trajectories[0]
    # The detour waypoint the planner returned is one of the waypoints.
    start, goal = first.waypoints[0], first.waypoints[-1]
    mid = ((start[0] + goal[0]) / 2, (start[1] + goal[1]) / 2 + 0.5)
    assert any(math.dist(q[:2], mid) < 1e-9 for q in first.waypoints)


def test_base_yaw_is_unwrapped_so_that_it_turns_the_short_way():
    compiled = compile_fake()
    turn = {"valid_base_path": lambda world, **k: Verdict.ok(path=[(0.0, 0.0, 3.0), (0.0, 0.0, -3.0)])}
    result = check(compiled, FakeBackend(compiled.scene, None, rules=turn))
    yaws = [q[2] for q in result.trajectories[0].waypoints]
    assert yaws[0] == 3.0 and yaws[-1] == pytest.approx(2 * math.pi - 3.0)
    assert all(b > a for a, b in zip(yaws, yaws[1:]))


def test_timestamps_wait_for_the_slowest_coordinate():
    assert timestamps([(0.0, 0.0), (1.0, 0.5), (1.0, 2.5)], (2.0, 1.0)) == (0.0, 0.5, 2.5)
    # A base: the distance on the floor at max_speed, or the turn at max_turn_rate.
    assert timestamps([(0, 0, 0), (3, 4, 0), (3, 4, 1)], (), (0.5, 0.25)) == (0.0, 10.0, 14.0)


def test_base_trajectories_are_timed_at_the_description_speeds(solved):
    compiled, result, _ = solved
    desc = next(iter(compiled.model.robots.values()))
    t = next(t for t in result.trajectories if t.kind == "base")
    floor = sum(math.dist(a[:2], b[:2]) for a, b in zip(t.waypoints, t.waypoints[1:]))
    assert t.duration >= floor / desc.base.max_speed - 1e-9
    assert t.speeds == (desc.base.max_speed, desc.base.max_speed, desc.base.max_turn_rate)


def test_hand_pose_bindings_carry_the_configuration(solved):
    _, result, _ = solved
    assert result.bindings["Hgrasp"]["configuration"] == {"base": "Breach", "joints": {"j1": 0.25}}
    assert "configuration" not in result.bindings["Breach"]


def test_a_backend_without_paths_checks_skeletons_and_says_what_it_did_not_keep():
    compiled = compile_fake()
    result = check(compiled, FakeBackend(compiled.scene, None))
    assert result.status == "feasible" and result.trajectories == []
    assert len(result.notes) == sum(c.kind == "path" for c in compiled.model.constraints)
    assert all("kept no path" in n for n in result.notes)
    # The same notes from a check that builds no trajectories.
    assert check(compiled, FakeBackend(compiled.scene, None), trajectories=False).notes == result.notes


def test_verdict_equality_is_the_judgement_whatever_proved_it():
    assert Verdict.ok(path=[(0.0, 1.0)], resolution=(0.1, 0.1)) == Verdict.ok() == Verdict(True, "")
    assert Verdict.fail("x", configuration=(1.0,)) == Verdict(False, "x")
    assert Verdict.ok(path=[(0, 1)]).path == ((0.0, 1.0),)
    assert repr(Verdict.ok(configuration=(1.0,))) == "Verdict(holds=True, reason='')"


def test_the_file_follows_its_schema_and_reads_back(solved):
    jsonschema = pytest.importorskip("jsonschema")
    compiled, result, _ = solved
    document = json.loads(json.dumps(trajectory_document(compiled.scene, result.trajectories,
                                                         backend="fake", seed=3)))
    jsonschema.validate(document, TRAJECTORY_SCHEMA)
    assert document["duration"] == pytest.approx(sum(t.duration for t in result.trajectories), abs=1e-5)
    _, scene, back = read_trajectories({"status": "feasible", "trajectories": document})
    assert scene.model_dump() == compiled.scene.model_dump()
    assert [t.constraint for t in back] == [t.constraint for t in result.trajectories]
    for a, b in zip(back, result.trajectories):
        assert a.waypoints == b.waypoints and a.times == pytest.approx(b.times, abs=1e-6)
        assert a.world == b.world and a.base == b.base and a.kind == b.kind


@pytest.mark.parametrize("data, field", [
    ({"format": "something else"}, "format"),
    ({"format": "skelcsp-trajectories", "version": 99}, "version"),
    ({"format": "skelcsp-trajectories", "version": 1, "scene": {"robots": 3}}, "scene.robots"),
    ({"format": "skelcsp-trajectories", "version": 1, "seed": "x", "scene": {}}, "seed"),
])
def test_a_file_that_is_not_one_is_an_input_error_naming_the_field(data, field):
    with pytest.raises(InputError) as err:
        read_trajectories(data, "plan.json")
    (problem,) = err.value.problems
    assert problem.file == "plan.json" and problem.field == field


def test_candidates_that_failed_in_search_are_rejected_not_kept():
    compiled = compile_fake()
    rules = {"graspable_hand_pose": lambda world, **k: Verdict.fail("no IK solution")}
    result = check(compiled, FakeBackend(compiled.scene, None, rules=rules))
    assert result.status == "infeasible" and result.failure["variable"] == "Hgrasp"
    statuses = {row["status"] for row in result.domains["Hgrasp"]}
    assert statuses == {"rejected"}
    assert all(row["reason"] == "graspableHandPose: no IK solution" for row in result.domains["Hgrasp"])
    # The base poses the search bound first stay kept: it is their grasps that failed.
    assert "rejected" not in {row["status"] for row in result.domains["Breach"]}


def test_the_documented_schema_is_the_one_skelcsp_writes():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "trajectories.md").read_text(encoding="utf-8")
    block = text.split("## JSON Schema", 1)[1].split("```json", 1)[1].split("```", 1)[0]
    assert json.loads(block) == TRAJECTORY_SCHEMA
