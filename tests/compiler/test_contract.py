"""A catalogue's hooks and arguments checked against the Backend protocol, at load time."""

import pytest

from skelcsp.cli import main
from skelcsp.compiler import compile_skeleton, load_catalogue, load_domain
from skelcsp.compiler._contract import backend_hooks
from skelcsp.schemas.errors import InputError
from skelcsp.schemas.load import builtin

CATALOGUE = builtin("predicates.yaml").read_text()
GRASP_HOOK = "    hook: graspable_hand_pose\n"
BASE_ARGS = "    args: {robot: robot, obj: object, obj_pose: object_pose, base: base_pose}\n"


def write_catalogue(tmp_path, old: str, new: str):
    assert CATALOGUE.count(old) == 1
    path = tmp_path / "predicates.yaml"
    path.write_text(CATALOGUE.replace(old, new))
    return path


def line_of(path, text: str) -> int:
    return path.read_text().splitlines().index(text.rstrip("\n")) + 1


def problems(path):
    with pytest.raises(InputError) as e:
        load_catalogue(path)
    return e.value.problems


def test_the_shipped_catalogue_keeps_the_contract():
    catalogue, _ = load_catalogue(builtin("predicates.yaml"))
    hooks = backend_hooks()
    assert {p.hook for p in catalogue.predicates.values() if p.hook} == set(hooks)
    assert hooks["valid_base_path"] == ("robot", "start", "goal")


def test_misspelt_hook_is_named_with_its_line_and_the_closest_hook(tmp_path):
    path = write_catalogue(tmp_path, GRASP_HOOK, "    hook: grapsable_hand_pose\n")
    (p,) = problems(path)
    assert (p.file, p.line) == (str(path), line_of(path, "    hook: grapsable_hand_pose"))
    assert p.field == "predicates.graspableHandPose.hook"
    assert "'grapsable_hand_pose' is not a hook" in p.message
    assert p.hint == "did you mean 'graspable_hand_pose'?"


@pytest.mark.parametrize("name", ["close", "seed", "__init__", "name"])
def test_a_backend_member_that_is_no_hook_is_rejected(tmp_path, name):
    path = write_catalogue(tmp_path, GRASP_HOOK, f"    hook: {name}\n")
    (p,) = problems(path)
    assert p.line == line_of(path, f"    hook: {name}") and f"{name!r} is not a hook" in p.message
    assert "'graspable_hand_pose'" in p.hint   # the hint lists real hooks


def test_wrong_argument_name_points_at_the_argument(tmp_path):
    path = write_catalogue(tmp_path, BASE_ARGS, BASE_ARGS.replace("robot: robot", "robt: robot"))
    (p,) = problems(path)   # the misspelling, not also "robot is missing"
    assert p.field == "predicates.reachableBasePose.args.robt"
    assert p.line == line_of(path, BASE_ARGS.replace("robot: robot", "robt: robot"))
    assert p.message == "hook reachable_base_pose takes no argument 'robt'"
    assert p.hint == "did you mean 'robot'?"


def test_missing_argument_is_named(tmp_path):
    path = write_catalogue(tmp_path, BASE_ARGS, BASE_ARGS.replace("robot: robot, ", ""))
    (p,) = problems(path)
    assert p.field == "predicates.reachableBasePose.args"
    assert p.message == "hook reachable_base_pose needs the argument robot"


def test_every_mistake_of_a_catalogue_is_reported_together(tmp_path):
    path = write_catalogue(tmp_path, GRASP_HOOK, "    hook: close\n")
    path.write_text(path.read_text().replace(BASE_ARGS, BASE_ARGS.replace("obj: object", "object: object")))
    fields = {p.field for p in problems(path)}
    assert fields == {"predicates.graspableHandPose.hook", "predicates.reachableBasePose.args.object"}


def domain_using(tmp_path, catalogue_path):
    path = tmp_path / "domain.yaml"
    path.write_text(builtin("pick-place.yaml").read_text()
                    .replace("catalogue: predicates.yaml", f"catalogue: {catalogue_path}"))
    return path


def test_domain_and_compile_check_the_catalogue(tmp_path):
    catalogue = write_catalogue(tmp_path, GRASP_HOOK, "    hook: grapsable_hand_pose\n")
    domain = domain_using(tmp_path, catalogue)
    for load in (load_domain, lambda d: compile_skeleton(domain=d)):
        with pytest.raises(InputError) as e:
            load(domain)
        assert [p.file for p in e.value.problems] == [str(catalogue)]


@pytest.mark.parametrize("command", ["validate", "check"])
def test_the_cli_reports_it_with_exit_2(tmp_path, capsys, command):
    catalogue = write_catalogue(tmp_path, GRASP_HOOK, "    hook: grapsable_hand_pose\n")
    args = [str(catalogue)] if command == "validate" else ["--domain", str(domain_using(tmp_path, catalogue))]
    assert main([command, *args]) == 2
    err = capsys.readouterr().err
    assert f"{catalogue}:{line_of(catalogue, '    hook: grapsable_hand_pose')}:" in err
    assert "did you mean 'graspable_hand_pose'" in err and "Traceback" not in err
