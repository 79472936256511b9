"""Trajectories end to end on the real backends: what a PyBullet solve keeps is the motion
that was checked, and replaying it with its joint values on PyBullet and on DART finds
it clean; a motion moved into a table is caught, naming the table."""

import json
import subprocess
import sys
from dataclasses import replace

import pytest

from skelcsp.compiler import check, compile_skeleton, options_from, replay, trajectory_document
from skelcsp.plugins import open_backend


def run(*args):
    return subprocess.run([sys.executable, "-m", "skelcsp", *args], capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def solved():
    """The built-in example solved on PyBullet, and the backend it was solved on."""
    compiled = compile_skeleton()
    with open_backend("pybullet", compiled.scene, compiled.model.robots, seed=0) as backend:
        result = check(compiled, backend, options_from("paper"))
        assert result.status == "feasible" and not result.notes
        yield compiled, result, backend


def test_arm_motions_end_at_the_configurations_the_hand_poses_were_checked_with(solved):
    compiled, result, backend = solved
    goals = 0
    for t in result.trajectories:
        if t.kind != "arm":
            continue
        goal = t.constraint.split("(")[1].split(")")[0].split(", ")[-1]
        binding = result.bindings.get(goal)
        if binding is None:     # the travel configuration: the tuck, or the carry of what it holds
            assert t.waypoints[-1] == pytest.approx(backend.travel_arm(t.world, t.robot, t.hand))
            continue
        goals += 1
        configuration = binding["configuration"]
        assert result.bindings[configuration["base"]]["xyz"] == list(t.base.xyz)
        assert t.waypoints[-1] == pytest.approx(tuple(configuration["joints"].values()))
        reached = backend.hand_pose_at(t.robot, t.hand, t.base, t.waypoints[-1])
        assert reached.distance(type(reached)(tuple(binding["xyz"]), tuple(binding["quat"])))[0] < 1e-3
    assert goals >= 4


def test_a_check_that_skips_the_trajectories_gives_the_same_answer(solved):
    compiled, result, _ = solved
    with open_backend("pybullet", compiled.scene, compiled.model.robots, seed=0) as backend:
        bare = check(compiled, backend, options_from("paper"), trajectories=False)
    assert result.trajectories and bare.trajectories == []
    assert (bare.status, bare.bindings, bare.notes) == (result.status, result.bindings, result.notes)
    assert {k: v for k, v in bare.stats.items() if "seconds" not in k} == \
        {k: v for k, v in result.stats.items() if "seconds" not in k}


def test_the_carried_object_is_posed_at_every_waypoint(solved):
    _, result, _ = solved
    lowering = next(t for t in result.trajectories if "Hlow, Hplace" in t.constraint)
    assert all(set(held) == {"object03"} for held in lowering.held)
    put = lowering.held[-1]["object03"]
    assert put.distance(type(put)(tuple(result.bindings["Oplace"]["xyz"]), tuple(result.bindings["Oplace"]["quat"])))[0] < 2e-3
    # The base move between the tables carries it too, riding with the tucked hand.
    carrying = next(t for t in result.trajectories if t.kind == "base" and t.world.held)
    riding = carrying.base_at(carrying.waypoints[0]).inverse() * carrying.held[0]["object03"]
    for q, held in zip(carrying.waypoints, carrying.held):
        assert (carrying.base_at(q) * riding).distance(held["object03"])[0] < 1e-4


@pytest.mark.parametrize("name", ["pybullet", "dart"])
def test_replay_with_the_recorded_joint_values_is_clean_on_both_backends(solved, name):
    compiled, result, _ = solved
    with open_backend(name, compiled.scene, compiled.model.robots, seed=0) as backend:
        reports = replay(result.trajectories, backend)
    assert [r.constraint for r in reports] == [t.constraint for t in result.trajectories]
    assert all(r.clean for r in reports), [r.to_dict() for r in reports if not r.clean]
    # 1 cm / 1 degree is finer than the waypoints: more states than waypoints.
    assert sum(r.states for r in reports) > sum(len(t.waypoints) for t in result.trajectories)
    assert all(0.0 < r.clearance <= r.horizon for r in reports)


def test_replay_names_what_a_motion_moved_into_a_table_hits(solved):
    compiled, result, backend = solved
    move = next(t for t in result.trajectories if t.kind == "base")
    shifted = replace(move, waypoints=tuple((q[0] + 0.35, q[1] - 0.4, q[2]) for q in move.waypoints))
    (report,) = replay([shifted], backend)
    assert not report.clean and report.clearance == 0.0
    worst = report.penetrations[0]
    assert "table01" in (worst["a"], worst["b"]) and worst["depth"] > 0 and worst["states"] >= 1


def test_check_writes_the_file_and_verify_replays_it(tmp_path):
    plan = tmp_path / "plan.json"
    proc = run("check", "--json", "--quiet", "--trajectories", str(plan))
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["trajectories"] == json.loads(plan.read_text())
    proc = run("verify", str(plan), "--replay", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["replayed_on"] == ["pybullet", "dart"] and out["disagreements"] == []
    assert out["penetrating"] == {"pybullet": 0, "dart": 0}
    assert len(out["trajectories"]) == 10


def test_verify_replay_fails_a_motion_into_a_table_and_refuses_bad_input(solved, tmp_path):
    compiled, result, _ = solved
    document = trajectory_document(compiled.scene, result.trajectories, backend="pybullet", seed=0)
    base = next(t for t in document["trajectories"] if t["kind"] == "base")
    for point in base["waypoints"]:
        point["q"] = [point["q"][0] + 0.35, point["q"][1] - 0.4, point["q"][2]]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(document))
    proc = run("verify", str(bad), "--replay", "--against", "pybullet")
    assert proc.returncode == 1 and "table01" in proc.stdout, proc.stdout + proc.stderr
    for args, message in (([str(tmp_path / "none.json")], "file not found"),
                          ([str(bad), "--resolution", "0,1"], "--resolution"),
                          ([str(tmp_path / "plan.txt")], "not JSON")):
        (tmp_path / "plan.txt").write_text("{")
        proc = run("verify", *args, "--replay")
        assert proc.returncode == 2 and message in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    named = json.loads(bad.read_text())
    carrying = next(t for t in named["trajectories"] if t["world"]["held"])
    carrying["world"]["held"][0]["object"] = [1]    # not a name (found by the fuzz campaign)
    (tmp_path / "named.json").write_text(json.dumps(named))
    proc = run("verify", str(tmp_path / "named.json"), "--replay")
    assert proc.returncode == 2 and "no object [1]" in proc.stderr, proc.stderr
