"""The plugin path a third party takes, as a new user takes it.

A small distribution is written to a temporary folder: its own ``pyproject.toml``
declaring entry points in ``skelcsp.robots``, a package whose factory reads a robot
description YAML shipped inside it (pybullet_data's KUKA iiwa on a box base). It is
pip-installed into this environment, then the ``skelcsp`` command is asked, in fresh
processes, to list it, check it and use it on a small scene; it is uninstalled at the end.
Two more entry points of the same distribution are broken on purpose: one names a joint
the URDF lacks, one points at an attribute that does not exist.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys

import pytest

DIST = "skelcsp-test-kuka"
PACKAGE = "skelcsp_test_kuka"

PYPROJECT = f"""\
[build-system]
requires = ["setuptools>=61"]
build-backend = "setuptools.build_meta"

[project]
name = "{DIST}"
version = "0.1.0"
description = "A KUKA iiwa on a box base, as a skelcsp robot plugin"

[project.entry-points."skelcsp.robots"]
mobile-kuka = "{PACKAGE}:mobile_kuka"
kuka-typo = "{PACKAGE}:kuka_typo"
kuka-broken = "{PACKAGE}:nowhere"

[tool.setuptools]
packages = ["{PACKAGE}"]

[tool.setuptools.package-data]
{PACKAGE} = ["*.yaml"]
"""

INIT = '''\
"""Robot plugins for skelcsp: descriptions are YAML files shipped with this package."""

from importlib.resources import files

from skelcsp.schemas import RobotDescription


def mobile_kuka() -> RobotDescription:
    return RobotDescription.from_yaml(files(__package__) / "mobile-kuka.yaml")


def kuka_typo() -> RobotDescription:
    return RobotDescription.from_yaml(files(__package__) / "kuka-typo.yaml")
'''

ROBOT = """\
# A KUKA LBR iiwa (pybullet_data's kuka_iiwa/model.urdf) on a holonomic box base.
name: {name}
urdf:
  package: pybullet_data
  path: kuka_iiwa/model.urdf
base:
  type: holonomic
  size: [0.5, 0.5, 0.3]
  mount: [0.1, 0.0, 0.3]
hands:
  flange:
    arm_joints: [lbr_iiwa_joint_1, lbr_iiwa_joint_2, lbr_iiwa_joint_3, lbr_iiwa_joint_4,
                 lbr_iiwa_joint_5, lbr_iiwa_joint_6, {last_joint}]
    # The flange's z axis points out of the arm: the approach. The grasp point is 10 cm
    # beyond it (a tool this model does not draw).
    end_effector: lbr_iiwa_link_7
    tool_frame: {{xyz: [0.0, 0.0, 0.1]}}
    opening: 0.06
    gripper_links: [lbr_iiwa_link_7]
    tuck: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]     # straight up, inside the footprint
    ik_seeds:
      - [0.0, 0.7, 0.0, -1.4, 0.0, 0.9, 0.0]
reach_radius: 1.1
allowed_collisions:
  - [base, lbr_iiwa_link_0]
"""

SCENE = """\
robots:
  robot:
    plugin: mobile-kuka
    base: [0.0, 0.0, 0.0]
    hands:
      flange: {pose_ref: Hinit}
planes:
  table01: {center: [1.0, 0.0], size: [0.6, 0.8], height: 0.6}
  table02: {center: [-1.0, 0.0], size: [0.6, 0.8], height: 0.6}
objects:
  object03: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.8, 0.0], pose_ref: Oinit}
"""

PLAN = """\
; Move object03 from table01 to table02 with the KUKA's flange.
(movebaseforpickup robot object03 binit breach)
(pickupgeneral flange object03 hinit hpre hgrasp hpost)
(movebaseforputdown robot flange object03 table02 breach bplace)
(putdowngeneral flange object03 table02 oplace hinit hlow hplace hret)
"""


def skelcsp(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "skelcsp", *args], capture_output=True, text=True,
                          timeout=timeout)


def _can_build_wheels() -> bool:
    try:
        from importlib.metadata import version

        import setuptools  # noqa: F401
    except ImportError:
        return False
    major, minor = (int(p) for p in version("setuptools").split(".")[:2])
    return (major, minor) >= (70, 1) or importlib.util.find_spec("wheel") is not None


def pip(*args):
    return subprocess.run([sys.executable, "-m", "pip", *args, "--quiet", "--disable-pip-version-check"],
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The distribution, pip-installed for this module's tests; its work folder."""
    root = tmp_path_factory.mktemp("third-party")
    dist = root / DIST
    (dist / PACKAGE).mkdir(parents=True)
    (dist / "pyproject.toml").write_text(PYPROJECT)
    (dist / PACKAGE / "__init__.py").write_text(INIT)
    (dist / PACKAGE / "mobile-kuka.yaml").write_text(ROBOT.format(name="mobile-kuka", last_joint="lbr_iiwa_joint_7"))
    # A typo a robot developer makes: the seventh joint misspelt.
    (dist / PACKAGE / "kuka-typo.yaml").write_text(ROBOT.format(name="kuka-typo", last_joint="lbr_iiwa_jiont_7"))
    (root / "scene.yaml").write_text(SCENE)
    (root / "plan.txt").write_text(PLAN)
    # --no-build-isolation builds with this environment's setuptools, offline. setuptools
    # before 70.1 needs the separate `wheel` package to build a wheel (without it:
    # "invalid command 'bdist_wheel'"); where neither is here, pip builds the way it does
    # for any user, in an isolated environment with the backend from the package index.
    isolation = ["--no-build-isolation"] if _can_build_wheels() else []
    done = pip("install", "--no-deps", *isolation, str(dist))
    assert done.returncode == 0, done.stderr
    try:
        yield root
    finally:
        gone = pip("uninstall", "--yes", DIST)
        assert gone.returncode == 0, gone.stderr


def test_robots_lists_the_installed_plugins_with_their_distribution(installed):
    done = skelcsp("robots")
    assert done.returncode == 0, done.stderr
    lines = {line.split()[0]: line for line in done.stdout.splitlines() if line.strip()}
    for name, target in (("mobile-kuka", "mobile_kuka"), ("kuka-typo", "kuka_typo"), ("kuka-broken", "nowhere")):
        assert name in lines, done.stdout
        assert f"{PACKAGE}:{target}" in lines[name] and f"from {DIST}" in lines[name]
    # The built-in ones are still there.
    assert {"mobile-panda", "pr2", "tiago"} <= set(lines)


def test_check_uses_the_third_party_robot(installed):
    done = skelcsp("check", str(installed / "plan.txt"), "--scene", str(installed / "scene.yaml"),
                   "--backend", "pybullet", "--json")
    assert done.returncode == 0, done.stderr + done.stdout
    result = json.loads(done.stdout)
    assert result["status"] == "feasible"
    assert set(result["bindings"]) == {"breach", "hgrasp", "hpre", "hpost", "bplace", "oplace",
                                       "hplace", "hlow", "hret"}


@pytest.mark.skipif(importlib.util.find_spec("dartpy") is None, reason="needs the dart extra")
def test_check_uses_the_third_party_robot_on_dart(installed):
    done = skelcsp("check", str(installed / "plan.txt"), "--scene", str(installed / "scene.yaml"),
                   "--backend", "dart", "--json")
    assert done.returncode == 0, done.stderr + done.stdout
    assert json.loads(done.stdout)["status"] == "feasible"


def test_robot_check_passes_the_good_plugin(installed):
    done = skelcsp("robot-check", "mobile-kuka", "--backend", "pybullet")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "no problems" in done.stdout
    assert "IK reached" in done.stdout and "tuck: touches nothing" in done.stdout


def test_robot_check_names_the_misspelt_joint(installed):
    done = skelcsp("robot-check", "kuka-typo", "--backend", "pybullet")
    assert done.returncode == 2, done.stdout + done.stderr
    assert ("hand 'flange': joint 'lbr_iiwa_jiont_7' not in URDF; did you mean 'lbr_iiwa_joint_7'?"
            in done.stdout), done.stdout


def test_a_plugin_that_fails_to_load_is_reported_with_its_name_and_error(installed):
    done = skelcsp("robot-check", "kuka-broken")
    assert done.returncode == 2
    assert "robot 'kuka-broken'" in done.stdout and "AttributeError" in done.stdout, done.stdout
    scene = installed / "broken-scene.yaml"
    scene.write_text((installed / "scene.yaml").read_text().replace("plugin: mobile-kuka", "plugin: kuka-broken"))
    done = skelcsp("check", str(installed / "plan.txt"), "--scene", str(scene))
    assert done.returncode == 2
    assert "kuka-broken" in done.stderr and "AttributeError" in done.stderr, done.stderr

