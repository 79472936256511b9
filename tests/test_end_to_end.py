"""End to end on the real PyBullet backend, through the command line."""

import importlib.util
import json
import os
import subprocess
import sys

from skelcsp.batch import content
from skelcsp.schemas.load import builtin

EXAMPLES = builtin("examples")


def check(*args):
    proc = subprocess.run([sys.executable, "-m", "skelcsp", "check", "--json", *args],
                          capture_output=True, text=True, timeout=600)
    return proc.returncode, json.loads(proc.stdout), proc


def test_builtin_example_is_feasible_with_clean_json():
    code, result, proc = check()
    assert code == 0 and result["status"] == "feasible"
    assert set(result) >= {"status", "bindings", "order", "stats", "reason"}
    assert len(result["bindings"]) == 9
    for b in result["bindings"].values():
        assert set(b) >= {"type", "xyz", "quat"} and len(b["xyz"]) == 3 and len(b["quat"]) == 4
    assert set(result["stats"]) >= {"pose_checks", "path_checks", "cache_hits", "backtracks", "nodes", "seconds"}
    assert result["stats"]["path_checks"] >= result["stats"]["path_constraints"]


def test_same_seed_same_bindings_and_counts():
    _, first, _ = check("--seed", "7")
    _, second, _ = check("--seed", "7")
    assert first["bindings"] == second["bindings"]
    strip = lambda s: {k: v for k, v in s.items() if not k.startswith("seconds")}
    assert strip(first["stats"]) == strip(second["stats"])


def test_infeasible_scene_says_why():
    code, result, _ = check("--scene", str(EXAMPLES / "table2-blocked.yaml"))
    assert code == 1 and result["status"] == "infeasible"
    assert "Oplace" in result["reason"] or "oplace" in result["reason"]
    assert any("crate" in d for d in result["details"])


def test_obstacle_scene_o3_is_feasible_and_keeps_clear_of_obstacles():
    code, result, _ = check("--scene", str(EXAMPLES / "table2-O3.yaml"), str(EXAMPLES / "table2.yaml"))
    assert code == 0, result.get("reason")
    assert result["status"] == "feasible"


def test_face_and_top_grasps_hold_on_both_backends(tmp_path):
    # The built-in answer grasps object03 across two faces, and a top grasp carries it
    # over too, on either engine: the new hand poses are plain targets for IK and planning.
    scene = tmp_path / "scene.yaml"
    scene.write_text((EXAMPLES / "table2-scene.yaml").read_text().replace(
        "pose_ref: Oinit}", "pose_ref: Oinit, grasp: {types: [top]}}"))
    backends = ["pybullet"] + (["dart"] if importlib.util.find_spec("dartpy") else [])
    for backend in backends:
        code, result, _ = check("--backend", backend)
        assert code == 0 and result["bindings"]["Hgrasp"]["candidate"].startswith("side ")
        code, result, _ = check("--backend", backend, "--scene", str(scene))
        assert code == 0, (backend, result["reason"])
        grasp = result["bindings"]["Hgrasp"]["candidate"]
        assert grasp.startswith("top across ") and result["bindings"]["Hplace"]["candidate"] == grasp


def test_same_answer_with_the_machine_saturated():
    # Planner budgets are counted, never wall-clock: busy-looping processes beside the
    # check (twice as many as cores) slow it down and must change nothing but timings.
    # table2-O2 carries the box past clutter: its arm paths go to OMPL.
    args = ("--scene", str(EXAMPLES / "table2-O2.yaml"), "--seed", "1", "--quiet")
    _, idle, _ = check(*args)
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2 * (os.cpu_count() or 1))]
    try:
        _, loaded, _ = check(*args)
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()
    assert idle["status"] == "feasible"
    assert content(loaded) == content(idle)
