"""The command line: exit codes, clean --json, errors without tracebacks."""

import io
import json
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from skelcsp.cli import main
from skelcsp.schemas.load import builtin
from tests.scenes import too_wide_to_grasp

EXAMPLES = builtin("examples")


def run(*args):
    return subprocess.run([sys.executable, "-m", "skelcsp", *args], capture_output=True, text=True, timeout=600)


def test_bad_input_exits_2_with_file_line_and_no_traceback(tmp_path):
    bad = tmp_path / "plan.txt"
    bad.write_text("(movebaseforpickup robot object03 binit breach)\n(pickupgenerl gripper object03 hinit a b c)\n")
    proc = run("check", str(bad))
    assert proc.returncode == 2
    assert f"{bad}:2:1" in proc.stderr and "did you mean 'PickUpGeneral'" in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_an_object_no_grasp_fits_is_a_verdict_not_bad_input(tmp_path, capsys):
    # Exit 1 with the reason, like any infeasible skeleton: a TAMP loop tries another plan.
    scene = too_wide_to_grasp(tmp_path)
    assert main(["check", "--scene", str(scene), "--quiet", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "infeasible" and out["failure"]["stage"] == "sampling"
    assert out["reason"].startswith("sampling gives Hgrasp no candidate: no pair of faces of object03")
    assert out["stats"]["pose_checks"] == 0


def test_unknown_backend_suggests_the_closest(capsys):
    assert main(["check", "--backend", "pybulet"]) == 2
    assert "did you mean 'pybullet'" in capsys.readouterr().err


def test_missing_file_is_bad_input(capsys):
    assert main(["check", "--scene", "no/such/scene.yaml"]) == 2
    assert "no/such/scene.yaml: file not found" in capsys.readouterr().err


def test_compile_json(capsys):
    assert main(["compile", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {v["name"].lower() for v in out["variables"]} == {
        "breach", "hgrasp", "hpre", "hpost", "oplace", "bplace", "hplace", "hlow", "hret"}
    assert out["order"][0].lower() == "breach"


def test_validate_reports_every_file(tmp_path, capsys):
    bad = tmp_path / "scene.yaml"
    bad.write_text((EXAMPLES / "table2-scene.yaml").read_text().replace("height: 0.6}", "heigth: 0.6}"))
    code = main(["validate", str(EXAMPLES / "table2-scene.yaml"), str(builtin("pick-place.yaml")),
                 str(EXAMPLES / "table2.txt"), str(bad)])
    captured = capsys.readouterr()
    assert code == 2
    assert "ok (scene)" in captured.out and "ok (domain)" in captured.out and "ok (skeleton)" in captured.out
    assert "did you mean 'height'" in captured.err and captured.err.count("unknown key 'heigth'") == 2


def test_schema_writes_one_file_per_kind(tmp_path, capsys):
    assert main(["schema", "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    kinds = ("catalogue", "domain", "robot", "scene", "skeleton", "trajectories")
    assert names == [f"{k}.schema.json" for k in kinds]
    scene = json.loads((tmp_path / "scene.schema.json").read_text())
    assert "robots" in scene["properties"]


def test_plugins_are_listed_with_their_origin(capsys):
    assert main(["backends"]) == 0
    out = capsys.readouterr().out
    assert "pybullet" in out and "dart" in out and "from skelcsp" in out
    assert main(["robots"]) == 0
    assert "mobile-panda" in capsys.readouterr().out


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_progress_line_shows_only_on_a_terminal_and_not_when_quiet():
    from skelcsp.cli._progress import progress_line
    from skelcsp.compiler import Progress

    with progress_line(stream=io.StringIO()) as show:
        assert show is None
    with progress_line(quiet=True, stream=_Terminal()) as show:
        assert show is None
    term = _Terminal()
    with progress_line(stream=term, delay=0.0, interval=0.0) as show:
        show(Progress(3.0, 12, 1, 40, 2, "Hgrasp", "graspable_hand_pose"))
    out = term.getvalue()
    assert "12 nodes, 1 backtracks, 40 pose + 2 path checks, binding Hgrasp (graspable_hand_pose)" in out
    assert out.endswith("\r")  # erased when the check ends


def test_path_budget_reaches_the_backend_and_must_be_positive(capsys):
    assert main(["check", "--path-budget", "50", "--quiet"]) == 0
    assert "verdict: FEASIBLE" in capsys.readouterr().out
    assert main(["check", "--path-budget", "0"]) == 2
    assert "--path-budget: expected at least 1, got 0" in capsys.readouterr().err


def test_each_command_is_registered_by_the_module_the_table_names():
    import importlib

    import skelcsp.cli as cli

    registered = {}
    for module in cli._COMMAND_MODULES:
        parser = cli.argparse.ArgumentParser()
        sub = parser.add_subparsers()
        importlib.import_module(module).register(sub)
        registered.update({name: module for name in sub.choices})
    assert registered == cli._COMMANDS


def test_check_imports_neither_rendering_nor_the_bench():
    script = ("import sys; from skelcsp.cli import _parser; _parser(['check']).parse_args(['check']); "
              "print(sorted(m for m in sys.modules if m.startswith(('skelcsp.pictures', 'skelcsp.evaluation'))))")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    full = run("--help")
    assert full.returncode == 0 and "bench" in full.stdout and "render" in full.stdout


def test_the_program_imports_numpy_only_after_choosing_its_blas_threads():
    # run() sets the BLAS thread variables before any command module imports numpy; a
    # numpy import at the top of skelcsp.cli would start OpenBLAS's threads first.
    script = "import sys, skelcsp.cli; print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_main_leaves_the_collector_as_it_found_it(capsys):
    import gc

    assert gc.get_freeze_count() == 0 and gc.isenabled()
    assert main(["backends"]) == 0
    # Frozen for the command only: a process running many commands collects as before.
    assert gc.get_freeze_count() == 0 and gc.isenabled()
    gc.freeze()   # a caller's own freeze is left alone (unfreezing would empty it)
    try:
        assert main(["backends"]) == 0
        assert gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()


def test_the_program_and_the_module_run_the_same_command_line():
    script = Path(sysconfig.get_path("scripts")) / "skelcsp"   # this environment's console script
    for argv in ([sys.executable, "-m", "skelcsp", "backends"], [str(script), "backends"]):
        done = subprocess.run(argv, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0 and "pybullet" in done.stdout and done.stderr == ""
    bad = subprocess.run([sys.executable, "-m", "skelcsp", "chek"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "check" in bad.stderr


def test_solver_switches_reach_the_options():
    from skelcsp.cli import _parser
    from skelcsp.cli._common import solver_options

    args = _parser(["check"]).parse_args(["check", "--path-checks", "group", "--no-backjumping", "--no-nogoods"])
    options = solver_options(args)
    assert (options.path_checks, options.backjumping, options.nogoods) == ("group", False, False)
    assert solver_options(_parser(["check"]).parse_args(["check"])).path_checks == "pose-complete"  # skelcsp's
    paper = solver_options(_parser(["check"]).parse_args(["check", "--preset", "paper", "--no-preprocessing"]))
    assert (paper.path_checks, paper.preprocessing) == ("on-bind", False)
