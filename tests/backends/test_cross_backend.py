"""PyBullet and DART agree where the shipped examples need them to (issue 3).

Through the command line, as a user runs it: ``skelcsp verify`` solves the built-in
example on one backend and re-checks every constraint of the solution on the other, and
the infeasible example fails on both for the same variable. Wider agreement figures (and
where the backends differ by design) come from ``benchmarks/agreement.py`` and are
written up in ``docs/backends.md``; this test only guards the shipped behaviour.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

pytest.importorskip("dartpy", reason="dartpy is not installed (pip install 'skelcsp[dart]')")

from skelcsp.schemas.load import builtin  # noqa: E402

BLOCKED = str(builtin("examples/table2-blocked.yaml"))


def _start(*args) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "skelcsp", *args, "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finish(proc: subprocess.Popen) -> tuple[int, dict]:
    out, err = proc.communicate(timeout=300)
    assert proc.returncode in (0, 1), f"exit {proc.returncode}:\n{err}"
    return proc.returncode, json.loads(out)


@pytest.mark.parametrize("solve, against", [("pybullet", "dart"), ("dart", "pybullet")])
def test_verify_on_the_builtin_example_finds_no_disagreement(solve, against):
    code, out = _finish(_start("verify", "--backend", solve, "--against", against))
    assert out["status"] == "feasible"
    assert (out["solved_on"], out["checked_on"]) == (solve, against)
    assert out["constraints"] == 20            # every constraint of Table 2's skeleton
    assert out["disagreements"] == []
    assert code == 0


def test_blocked_example_is_infeasible_on_both_for_the_same_variable():
    procs = {b: _start("check", "--scene", BLOCKED, "--backend", b) for b in ("pybullet", "dart")}
    results = {b: _finish(p) for b, p in procs.items()}
    for backend, (code, out) in results.items():
        assert code == 1, backend
        assert out["status"] == "infeasible", backend
    failures = {b: out["failure"] for b, (_, out) in results.items()}
    assert failures["pybullet"]["variable"] == failures["dart"]["variable"]
    # The crate covers table02: the placement is what has no value left, on both.
    assert failures["pybullet"]["type"] == failures["dart"]["type"] == "object_pose"
    assert {c["predicate"] for c in failures["pybullet"]["constraints"]} == \
        {c["predicate"] for c in failures["dart"]["constraints"]} == {"placeableObjectPose"}
    assert results["pybullet"][1]["reason"] == results["dart"][1]["reason"]
