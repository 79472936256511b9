"""Whatever the input, a command ends with exit code 0-3, no traceback, within its bound.

Property-based over every file kind and the command line: hypothesis draws the choices of
``tests/fuzz/generate.py`` (``st.randoms``), derandomized, a bounded number of examples
each, so the folder runs in well under two minutes. Most cases call ``skelcsp.cli.main``
in this process; a few run the real command line from process start.
``benchmarks/fuzz.py`` runs the same generator ten thousand times.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from tests.fuzz.generate import FAULTS, SPECIAL_TEXTS, Case, case
from tests.fuzz.run import run_in_process, run_subprocess, verdict

#: Reading and compiling only: milliseconds a case.
QUICK = settings(max_examples=30, derandomize=True, deadline=None, database=None,
                 suppress_health_check=list(HealthCheck))
#: Cases that may start a backend and solve (--timeout 1 or 2 s each).
SOLVING = settings(QUICK, max_examples=8)


def judge(c: Case, process: bool = False) -> None:
    with tempfile.TemporaryDirectory() as folder:
        outcome = (run_subprocess if process else run_in_process)(c, Path(folder))
    problem = verdict(c, outcome, slack=30.0 if process else 0.0)
    assert problem is None, f"{c.label} {c.argv}: {problem}\n{outcome.err[-2000:]}"


@pytest.mark.parametrize("kind", ["skeleton", "plan-text", "scene", "domain", "catalogue", "robot"])
@QUICK
@given(rng=st.randoms(use_true_random=False))
def test_reading_a_mutated_file(kind, rng):
    judge(case(rng, kind, solve=False))


@pytest.mark.parametrize("kind", ["skeleton", "scene", "domain", "catalogue"])
@SOLVING
@given(rng=st.randoms(use_true_random=False))
def test_checking_with_a_mutated_file(kind, rng):
    judge(case(rng, kind, command="check"))


@QUICK
@given(rng=st.randoms(use_true_random=False))
def test_bad_switches(rng):
    judge(case(rng, "flags", solve=False))


@SOLVING
@given(rng=st.randoms(use_true_random=False))
def test_a_mutated_result_to_draw(rng):
    judge(case(rng, "result"))


@SOLVING
@given(rng=st.randoms(use_true_random=False))
def test_a_mutated_trajectory_file_to_replay(rng):
    judge(case(rng, "trajectories"))


@settings(SOLVING, max_examples=3)
@given(rng=st.randoms(use_true_random=False))
def test_a_mutated_jobs_file(rng):
    judge(case(rng, "jobs"))


@pytest.mark.parametrize("fault", FAULTS)
@pytest.mark.parametrize("command", ["validate {f.yaml}", "compile --scene {f.yaml}", "compile --domain {f.yaml}",
                                     "compile {f.yaml}", "render --result {f.yaml}"])
def test_a_path_that_is_not_a_plain_file(fault, command):
    c = Case(command.split(), {"f.yaml": fault}, f"{fault}: {command}")
    with tempfile.TemporaryDirectory() as folder:
        outcome = run_in_process(c, Path(folder))
    assert verdict(c, outcome) is None and outcome.code == 2, outcome.err


@pytest.mark.parametrize("name", sorted(SPECIAL_TEXTS))
def test_a_special_file_is_bad_input_or_fine(name):
    text = SPECIAL_TEXTS[name]
    content = text if isinstance(text, bytes) else text.encode()
    for argv in (["validate", "{f.yaml}"], ["compile", "--scene", "{f.yaml}"]):
        judge(Case(argv, {"f.yaml": content}, name))


@pytest.mark.parametrize("argv, files", [
    (["check", "--scene", "{scene.yaml}", "--timeout", "1"],
     {"scene.yaml": b"robots: &r [*r]\n"}),
    (["check", "--timeout", "nan"], {}),
    (["validate", "{f.yaml}"], {"f.yaml": "fifo"}),
    (["check", "{skeleton.yaml}", "--timeout", "2"],
     {"skeleton.yaml": b"- MoveBaseForPickUp(robot, object03, Binit, Binit)\n"}),
])
def test_end_to_end_from_process_start(argv, files):
    judge(Case(argv, files, "end to end", 2.0 if "--timeout" in argv else None), process=True)


def test_the_cases_are_a_function_of_the_seed_alone():
    # A campaign replays case by case only if no per-process order (hash randomisation
    # of a set of strings) reaches the generator.
    script = ("import hashlib, random; from tests.fuzz.generate import case; r = random.Random(7); "
              "h = hashlib.sha256(); [h.update(repr((c.argv, sorted(c.files.items()))).encode()) "
              "for c in (case(r) for _ in range(200))]; print(h.hexdigest())")
    root = Path(__file__).parents[2]
    digests = {subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=root, check=True,
                              env={**os.environ, "PYTHONHASHSEED": seed}).stdout
               for seed in ("1", "2")}
    assert len(digests) == 1
