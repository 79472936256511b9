"""The public API: ``import skelcsp`` is light, every exported name resolves, and the
one-call forms give what the command line gives."""

import json
import subprocess
import sys

import pytest

import skelcsp
from skelcsp.schemas.load import builtin


def test_import_loads_no_simulator_and_every_export_resolves():
    code = ("import sys, skelcsp; assert not {'pybullet', 'dartpy', 'ompl'} & set(sys.modules), sys.modules.keys();"
            "[getattr(skelcsp, n) for n in skelcsp.__all__]; print('ok')")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("ok")


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'chek'"):
        skelcsp.chek


def test_check_gives_the_command_lines_verdict():
    result = skelcsp.check(seed=0)
    cli = subprocess.run([sys.executable, "-m", "skelcsp", "check", "--json", "--seed", "0"],
                         capture_output=True, text=True, timeout=300)
    expected = json.loads(cli.stdout)
    assert result.status == expected["status"] == "feasible"
    assert result.to_dict()["bindings"] == expected["bindings"]
    assert {k: v for k, v in result.stats.items() if not k.startswith("seconds")} == \
        {k: v for k, v in expected["stats"].items() if not k.startswith("seconds")}


def test_check_takes_a_compiled_problem_and_solver_options():
    compiled = skelcsp.compile_skeleton(scene=builtin("examples/table2-blocked.yaml"))
    result = skelcsp.check(compiled, ordering="mrv")
    assert result.status == "infeasible" and "Oplace" in result.reason


def test_bad_input_raises_input_error():
    with pytest.raises(skelcsp.InputError):
        skelcsp.check(scene=builtin("examples/table2.yaml"))     # a skeleton is no scene


def test_verify_on_one_backend_agrees_with_itself():
    result, checked, disagreements = skelcsp.verify(against="pybullet")
    assert result.status == "feasible" and checked == len(skelcsp.compile_skeleton().model.constraints)
    assert disagreements == []
