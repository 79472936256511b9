"""Bad PDDL and PDDL/YAML mismatches: exit 2, file and line, the names involved, no
traceback."""

import subprocess
import sys

import pytest

pytest.importorskip("unified_planning")
pytest.importorskip("up_fast_downward")

from skelcsp.cli import main  # noqa: E402
from skelcsp.schemas.load import builtin  # noqa: E402

PDDL = builtin("pddl")
DOMAIN = (PDDL / "pick-place.pddl").read_text()
MAPPING = (PDDL / "pick-place.mapping.yaml").read_text().replace(
    "domain: ../pick-place.yaml", f"domain: {builtin('pick-place.yaml')}")
PROBLEM = (PDDL / "table2.pddl").read_text()


def setup(tmp_path, domain=DOMAIN, mapping=MAPPING, problem=PROBLEM):
    (tmp_path / "d.pddl").write_text(domain)
    (tmp_path / "d.mapping.yaml").write_text(mapping)
    (tmp_path / "p.pddl").write_text(problem)
    return [str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")]


def plan(capsys, files, *extra):
    code = main(["plan", *files, *extra])
    captured = capsys.readouterr()
    assert code == 2, captured
    assert captured.out == ""
    return captured.err


def line_of(text, needle):
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def test_a_pddl_action_without_a_schema(tmp_path, capsys):
    domain = DOMAIN.replace("  (:action putdowngeneral",
                            "  (:action wave\n    :parameters (?r - robot)\n    :precondition (and)\n"
                            "    :effect (and))\n\n  (:action putdowngeneral")
    err = plan(capsys, setup(tmp_path, domain=domain))
    assert f"d.pddl:{line_of(domain, '(:action wave')}: action wave: PDDL action 'wave' has no entry" in err
    assert "MoveBaseForPickUp, PickUpGeneral" in err


def test_a_parameter_count_that_differs(tmp_path, capsys):
    mapping = MAPPING.replace("parameters: [r, h, o, p]", "parameters: [r, h, o]", 1)
    err = plan(capsys, setup(tmp_path, mapping=mapping))
    assert f"d.mapping.yaml:{line_of(mapping, 'parameters: [r, h, o]')}" in err
    assert "PDDL action 'pickupgeneral' takes 4 parameters (?r ?h ?o ?p" in err
    assert f"d.pddl:{line_of(DOMAIN, '(:action pickupgeneral')}" in err
    assert "the mapping names 3 (r, h, o)" in err


def test_a_mapping_entry_without_a_pddl_action_and_a_wrong_type(tmp_path, capsys):
    mapping = MAPPING.replace("  putdowngeneral:", "  putdowngeneal:").replace(
        "args: {hand: h, obj: o, handPose0", "args: {hand: h, obj: p, handPose0")
    err = plan(capsys, setup(tmp_path, mapping=mapping))
    assert "has no action 'putdowngeneal'" in err and "did you mean 'putdowngeneral'" in err
    assert "PDDL action 'putdowngeneral' has no entry" in err
    assert "PickUpGeneral's obj is an object but PDDL parameter ?p of 'pickupgeneral' is a plane (mapped to plane" in err


def test_a_learned_fact_the_domain_never_requires_false(tmp_path, capsys):
    domain = DOMAIN.replace("(not (blocked-placement ?o ?p))", "")
    err = plan(capsys, setup(tmp_path, domain=domain))
    assert "no PDDL action requires (not (blocked-placement ...))" in err
    assert "actions.putdowngeneral.learn.*" in err


def test_pddl_syntax_errors_name_file_and_line(tmp_path, capsys):
    domain = DOMAIN.replace("(:action pickupgeneral\n    :parameters", "(:action pickupgeneral\n    (:parameters")
    err = plan(capsys, setup(tmp_path, domain=domain))
    assert f"d.pddl:{line_of(domain, '(:parameters (?r - robot ?h')}" in err and "cannot read the PDDL domain" in err
    problem = PROBLEM.replace("(on object03 table02))", "(on object03 tabel02))")
    err = plan(capsys, setup(tmp_path, problem=problem))
    assert f"p.pddl:{line_of(problem, 'tabel02')}" in err and "tabel02" in err


def test_problem_objects_must_be_in_the_scene(tmp_path, capsys):
    problem = PROBLEM.replace("object01 object02 object03 - item", "object01 object02 objetc03 - item") \
        .replace("object03", "objetc03")
    err = plan(capsys, setup(tmp_path, problem=problem))
    assert f"p.pddl:{line_of(problem, 'objetc03 - item')}: object objetc03: the scene has no object" in err
    assert "did you mean 'object03'" in err


def test_missing_files_and_no_traceback(tmp_path):
    files = setup(tmp_path)
    proc = subprocess.run([sys.executable, "-m", "skelcsp", "plan", files[0], str(tmp_path / "nope.pddl")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "nope.pddl: file not found" in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    (tmp_path / "d.mapping.yaml").unlink()
    proc = subprocess.run([sys.executable, "-m", "skelcsp", "plan", *files], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 2 and "no mapping file next to the PDDL domain" in proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("where, old, new", [
    ("domain", "(increase (total-cost) 1)))", "(increase (total-cost) -5)))"),
    ("problem", "(= (travel-cost table02) 2))", "(= (travel-cost table02) 2.5))"),
    ("problem", "(= (travel-cost table02) 2))", "(= (travel-cost table02) 2147483647))"),
])
def test_a_cost_fast_downward_cannot_take_has_its_line(tmp_path, capsys, where, old, new):
    texts = {"domain": DOMAIN, "problem": PROBLEM}
    texts[where] = texts[where].replace(old, new, 1)
    err = plan(capsys, setup(tmp_path, domain=texts["domain"], problem=texts["problem"]))
    name = "d.pddl" if where == "domain" else "p.pddl"
    assert f"{name}:{line_of(texts[where], new[:-3])}:" in err and "whole-number costs from 0 to 1,000,000" in err


def test_a_cycle_of_types_is_named(tmp_path, capsys):
    domain = DOMAIN.replace("(:types site - object", "(:types site - item")
    err = plan(capsys, setup(tmp_path, domain=domain))
    assert f"d.pddl:{line_of(domain, '(:types')}: domain: " in err and "types form a cycle (site - item - site)" in err
