"""`skelcsp check sas_plan` on a plan file Fast Downward wrote itself."""

import subprocess
import sys
from pathlib import Path

import pytest

up_fast_downward = pytest.importorskip("up_fast_downward")

from skelcsp.cli import main  # noqa: E402

DATA = Path(__file__).parent / "data"


def test_fast_downward_plan_file_checks(tmp_path, capsys):
    driver = Path(up_fast_downward.__file__).parent / "downward" / "fast-downward.py"
    proc = subprocess.run([sys.executable, str(driver), "--plan-file", "sas_plan", "--alias", "lama-first",
                           str(DATA / "table2-poses-domain.pddl"), str(DATA / "table2-poses-problem.pddl")],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    text = (tmp_path / "sas_plan").read_text()
    # Fast Downward's own format: lowercased names, a cost comment at the end.
    assert text.splitlines()[0] == "(movebaseforpickup robot object03 binit breach)"
    assert text.rstrip().splitlines()[-1].startswith("; cost = 4")
    assert main(["compile", str(tmp_path / "sas_plan")]) == 0
    assert main(["check", str(tmp_path / "sas_plan")]) == 0
    assert "verdict: FEASIBLE" in capsys.readouterr().out
