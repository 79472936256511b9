"""How a command ends when it cannot finish: a bug of ours, Ctrl-C, SIGTERM, a time limit,
a bad switch; always one line and an exit code, never a traceback (docs/limits.md)."""

import os
import signal
import subprocess
import sys
import time

import pytest

from skelcsp.cli import main
from skelcsp.cli import check as check_command
from skelcsp.schemas import deadline
from skelcsp.schemas.load import builtin

EXAMPLES = builtin("examples")


def boom(exc):
    def run(args):
        raise exc
    return run


def test_an_internal_error_is_one_line_naming_the_issue_tracker(monkeypatch, capsys):
    monkeypatch.setattr(check_command, "_compile", boom(RuntimeError("a bug\nin two lines")))
    monkeypatch.delenv("SKELCSP_DEBUG", raising=False)
    assert main(["compile"]) == 70
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("skelcsp: internal error: RuntimeError: a bug\\nin two lines (please report it")
    assert "the skelcsp issue tracker" in err


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full, a device that is always full")
@pytest.mark.parametrize("args", [["backends"], ["check", "--json"]])
def test_output_the_system_refuses_exits_74_in_one_line(args):
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "skelcsp", *args], stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=600)
    ours = [line for line in proc.stderr.splitlines() if line.startswith("skelcsp:")]
    assert (proc.returncode, ours) == (74, ["skelcsp: input/output error: No space left on device"])
    assert "Traceback" not in proc.stderr


def test_skelcsp_debug_shows_the_traceback(monkeypatch, capsys):
    monkeypatch.setattr(check_command, "_compile", boom(MemoryError()))
    monkeypatch.setenv("SKELCSP_DEBUG", "1")
    assert main(["compile"]) == 70
    err = capsys.readouterr().err
    assert "Traceback" in err and "internal error: MemoryError" in err


def test_ctrl_c_exits_130_with_one_line(monkeypatch, capsys):
    monkeypatch.setattr(check_command, "_compile", boom(KeyboardInterrupt()))
    assert main(["compile"]) == 130
    assert capsys.readouterr().err == "skelcsp: interrupted\n"


def test_a_limit_that_ran_out_exits_3_naming_the_stage(capsys):
    assert main(["check", "--timeout", "0.0001"]) == 3
    err = capsys.readouterr().err
    assert err.startswith("skelcsp: timeout: the 0.0001 s time limit ran out while reading ")


def test_the_search_gets_what_the_limit_leaves(monkeypatch):
    from skelcsp.compiler import check, compile_skeleton

    from tests.compiler.fake_backend import FakeBackend

    compiled = compile_skeleton()
    with deadline.limit(1.0, start=time.monotonic() - 1.0):   # nothing left
        result = check(compiled, FakeBackend(compiled.scene, None))
    assert result.status == "timeout" and "within the 1 s time limit" in result.reason


@pytest.mark.parametrize("argv, message", [
    (["check", "--timeout", "nan"], "argument --timeout: expected a number of seconds"),
    (["check", "--timeout", "-1"], "argument --timeout"),
    (["render", "--timeout", "inf"], "argument --timeout"),
    (["check", "--scene", ""], "argument --scene: expected a file name, got an empty one"),
    (["render", "--result", ""], "argument --result: expected a file name"),
    (["bench", "--jobs", "0"], "argument --jobs: expected a whole number from 1 to 64"),
])
def test_bad_switches_are_usage_errors(argv, message, capsys):
    assert main(argv) == 2 and message in capsys.readouterr().err


def test_validate_tells_a_misspelt_kind_by_its_keys(tmp_path, capsys):
    scene = tmp_path / "scene.yaml"
    scene.write_text((EXAMPLES / "table2-scene.yaml").read_text().replace("robots:", "robts:"))
    assert main(["validate", str(scene)]) == 2
    err = capsys.readouterr().err
    assert "unknown key 'robts' (did you mean 'robots'?)" in err and "cannot tell" not in err


def _workers(pid: int) -> set[int]:
    """The worker processes of ``pid`` (multiprocessing's resource tracker, which ends on
    its own once its parent has, is not one)."""
    found = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    parent = int(fh.read().rsplit(")", 1)[1].split()[1])
                with open(f"/proc/{entry}/cmdline", "rb") as fh:
                    tracker = b"resource_tracker" in fh.read()
            except (OSError, IndexError, ValueError):
                continue
            if parent == pid and not tracker:
                found.add(int(entry))
    return found


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads child processes from /proc")
@pytest.mark.parametrize("signum, code, line", [(signal.SIGTERM, 143, "skelcsp: terminated"),
                                                (signal.SIGINT, 130, "skelcsp: interrupted")])
def test_a_signal_to_bench_stops_every_worker(signum, code, line):
    proc = subprocess.Popen([sys.executable, "-m", "skelcsp", "bench", "--quick", "--jobs", "2"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert proc.stderr.readline().startswith("skelcsp bench:")
        workers: set[int] = set()
        for _ in range(200):   # until both workers run
            workers = _workers(proc.pid)
            if len(workers) >= 2:
                break
            time.sleep(0.05)
        assert workers
        time.sleep(1.0)   # past their start-up: a run is under way, as when a user presses Ctrl-C
        proc.send_signal(signum)
        err = proc.stderr.read()
        assert proc.wait(timeout=60) == code
    finally:
        proc.kill()
        proc.wait()
    assert err.strip().splitlines()[-1] == line and "Traceback" not in err
    assert not {w for w in workers if os.path.exists(f"/proc/{w}")}   # stopped before bench exited
