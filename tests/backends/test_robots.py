"""The example-robot-data robots (PR2, TIAGo) on both simulators, and the description
features they need: a URDF that is its own base, a tool frame, SRDF pairs, ignored links,
and ``skelcsp robot-check``.

Tests that need example-robot-data (``pip install 'skelcsp[robots]'``) skip cleanly
without it; the ones about the missing install itself, and about broken descriptions,
run everywhere.
"""

from __future__ import annotations

import importlib.util
import json
import random
import subprocess
import sys

import numpy as np
import pytest

from skelcsp.schemas.errors import PluginError
from skelcsp.schemas.geometry import Pose
from skelcsp.plugins import load_robot
from skelcsp.backends.robot_files import allowed_pairs, package_installed
from skelcsp.schemas.load import builtin
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Scene

HAVE_ERD = package_installed("example-robot-data")
HAVE_DART = importlib.util.find_spec("dartpy") is not None
needs_erd = pytest.mark.skipif(not HAVE_ERD, reason="needs example-robot-data: pip install 'skelcsp[robots]'")
EXAMPLES = builtin("examples")
SIMULATORS = ["pybullet"] + (["dart"] if HAVE_DART else [])


def _simulator(kind: str):
    if kind == "pybullet":
        from skelcsp.backends.pybullet import PyBulletSimulator

        return PyBulletSimulator()
    from skelcsp.backends.dart import DartSimulator

    return DartSimulator()


def _side_grasp(x, y, z) -> Pose:
    """Approach +x, x axis up: the samplers' side grasp."""
    return Pose.from_matrix([[0, 0, 1, x], [0, -1, 0, y], [1, 0, 0, z], [0, 0, 0, 1]])


# -- without example-robot-data ----------------------------------------------------------
def test_missing_robot_data_names_the_extra(monkeypatch):
    import skelcsp.plugins.robots as robots

    monkeypatch.setattr(robots, "package_installed", lambda name: False)
    for name in ("pr2", "tiago"):
        with pytest.raises(PluginError, match=r"robot '%s' needs the example-robot-data package.*"
                           r"pip install 'skelcsp\[robots\]'" % name):
            load_robot(name)


MISSING_MESH_URDF = """\
<robot name="stub">
  <link name="root"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="tip"><collision><geometry><mesh filename="meshes/nowhere.stl"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="root"/><child link="tip"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""

MISSING_MESH_ROBOT = """\
name: stub
urdf: {path: stub.urdf}
base: {size: [0.3, 0.3, 0.2], mount: [0.0, 0.0, 0.2]}
hands:
  hand: {arm_joints: [j], end_effector: tip, opening: 0.05, tuck: [0.0]}
reach_radius: 0.5
"""


@pytest.mark.parametrize("kind", SIMULATORS)
def test_a_mesh_that_did_not_load_is_an_error_not_an_empty_link(kind, tmp_path):
    (tmp_path / "stub.urdf").write_text(MISSING_MESH_URDF)
    (tmp_path / "stub.yaml").write_text(MISSING_MESH_ROBOT)
    desc = RobotDescription.from_yaml(tmp_path / "stub.yaml")
    sim = _simulator(kind)
    with pytest.raises(FileNotFoundError, match="tip"):
        sim.load(Scene.model_validate({"robots": {"r": {"plugin": "stub"}}}), {"r": desc})
    sim.close()


def test_robot_check_reports_a_missing_mesh(tmp_path):
    from skelcsp.robot_check import check_robot

    (tmp_path / "stub.urdf").write_text(MISSING_MESH_URDF)
    (tmp_path / "stub.yaml").write_text(MISSING_MESH_ROBOT)
    report = check_robot(str(tmp_path / "stub.yaml"))
    assert any("link 'tip': collision mesh meshes/nowhere.stl not found" in p for p in report.problems), \
        report.problems


# -- the PR2 ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def pr2():
    if not HAVE_ERD:
        pytest.skip("needs example-robot-data: pip install 'skelcsp[robots]'")
    return load_robot("pr2")


@pytest.fixture(scope="module", params=SIMULATORS)
def pr2_sim(request, pr2):
    """Two PR2s on one spot: ``a`` as described, ``b`` without its tool frames."""
    bare = pr2.model_copy(update={"hands": {h: d.model_copy(update={"tool_frame": None})
                                            for h, d in pr2.hands.items()}})
    scene = Scene.model_validate({"robots": {"a": {"plugin": "pr2"}, "b": {"plugin": "pr2"}}})
    sim = _simulator(request.param)
    sim.load(scene, {"a": pr2, "b": bare})
    yield sim
    sim.close()


@needs_erd
def test_pr2_srdf_pairs_are_read(pr2):
    explicit, srdf = allowed_pairs(pr2)
    assert explicit == [] and len(srdf) == 1163
    assert ("r_shoulder_pan_link", "r_upper_arm_link") in srdf


def _urdf_pose(desc, link: str, values: dict[str, float]) -> Pose:
    """``link``'s pose relative to the URDF root, from the URDF's joint origins."""
    from skelcsp.robot_check.check import _joint_motion, _origin, _parse_urdf
    from skelcsp.backends.robot_files import resolve_urdf

    urdf = _parse_urdf(resolve_urdf(desc.urdf)[0])
    m = np.eye(4)
    for joint in urdf.chain(link):
        j = urdf.joints[joint]
        m = m @ _origin(j) @ _joint_motion(j, values.get(joint, 0.0))
    return Pose.from_matrix(m)


@needs_erd
def test_pr2_base_is_the_urdf_root_on_the_floor(pr2, pr2_sim):
    names = pr2_sim.robot_names("a")
    assert "a/base_link" in names and "a/base" not in names   # no collision box
    # The root (base_footprint) lies at the base pose: the link the URDF puts at a
    # height is there, for the torso the description holds and the tucked arm.
    hand = pr2.hands["rgripper"]
    values = dict(pr2.fixed_joints) | dict(zip(hand.arm_joints, hand.tuck))
    base = Pose.from_xy_yaw(0.5, 0.25, -1.0)
    pr2_sim.set_base("b", base)
    d, a = pr2_sim.end_effector("b", "rgripper").distance(base * _urdf_pose(pr2, hand.end_effector, values))
    assert d < 1e-5 and a < 1e-4
    base = Pose.from_xy_yaw(1.0, -2.0, 0.7)
    for r in ("a", "b"):
        pr2_sim.set_base(r, Pose())
    at_origin = pr2_sim.end_effector("a", "rgripper")
    pr2_sim.set_base("a", base)
    moved = pr2_sim.end_effector("a", "rgripper")
    want = base * at_origin
    d, a = moved.distance(want)
    assert d < 1e-5 and a < 1e-5


@needs_erd
def test_pr2_tool_frame_turns_x_approach_into_z(pr2, pr2_sim):
    tool = pr2.hands["rgripper"].tool_frame.pose()
    for r in ("a", "b"):
        pr2_sim.set_base(r, Pose())
    with_tool = pr2_sim.end_effector("a", "rgripper")
    link = pr2_sim.end_effector("b", "rgripper")          # r_gripper_tool_frame itself
    d, a = with_tool.distance(link * tool)
    assert d < 1e-6 and a < 1e-5
    # The convention's approach (z) is the tool frame's x; the closing (y) is its y.
    assert np.allclose(with_tool.rotation()[:, 2], link.rotation()[:, 0], atol=1e-6)
    assert np.allclose(with_tool.rotation()[:, 1], link.rotation()[:, 1], atol=1e-6)
    assert with_tool.xyz == pytest.approx(link.xyz, abs=1e-6)   # the offset is a pure rotation


@needs_erd
def test_pr2_ik_reaches_the_tool_frame_and_moves_only_its_arm(pr2_sim):
    sim = pr2_sim
    sim.set_base("a", Pose())
    other = sim.end_effector("a", "lgripper")              # torso and the left arm
    target = _side_grasp(0.7, -0.2, 0.8)
    q = sim.solve_ik("a", "rgripper", target, random.Random(0))
    assert q is not None
    d, a = sim.end_effector("a", "rgripper").distance(target)
    assert d <= 1e-3 and a <= 1e-2
    d, a = sim.end_effector("a", "lgripper").distance(other)
    assert d < 1e-6 and a < 1e-6


@needs_erd
def test_pr2_tuck_touches_nothing(pr2):
    for kind in SIMULATORS:
        sim = _simulator(kind)
        sim.load(Scene.model_validate({"robots": {"a": {"plugin": "pr2"}}}), {"a": pr2})
        assert sim.collisions(["a"]) == [], kind
        sim.close()


@needs_erd
@pytest.mark.skipif(not HAVE_DART, reason="needs the dart extra")
def test_pr2_forward_kinematics_agree_across_simulators(pr2):
    scene = Scene.model_validate({"robots": {"a": {"plugin": "pr2"}}})
    sims = [_simulator(k) for k in ("pybullet", "dart")]
    for s in sims:
        s.load(scene, {"a": pr2})
    rng = random.Random(3)
    limits = sims[0].arm_limits("a", "rgripper")
    # approx takes flat sequences only (pytest >= 9.2 refuses nested ones)
    flat = lambda pairs: [v for pair in pairs for v in pair]
    assert flat(limits) == pytest.approx(flat(sims[1].arm_limits("a", "rgripper")))
    for _ in range(10):
        q = [rng.uniform(lo, hi) for lo, hi in limits]
        base = Pose.from_xy_yaw(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-3, 3))
        poses = []
        for s in sims:
            s.set_base("a", base)
            s.set_arm("a", "rgripper", q)
            poses.append(s.end_effector("a", "rgripper"))
        d, a = poses[0].distance(poses[1])
        assert d < 1e-5 and a < 1e-4
    for s in sims:
        s.close()


# -- TIAGo: the ignored safety box, the palm-approach tool frame ---------------------------
@needs_erd
@pytest.mark.parametrize("kind", SIMULATORS)
def test_tiago_ignores_its_safety_box(kind):
    desc = load_robot("tiago")
    scene = Scene.model_validate({"robots": {"t": {"plugin": "tiago"}},
                                  "objects": {"can": {"shape": "cylinder", "size": [0.06, 0.12],
                                                      "xyz": [5.0, 5.0, 0.5]}}})
    sim = _simulator(kind)
    sim.load(scene, {"t": desc})
    assert "t/hand_safety_box" not in sim.robot_names("t")
    assert sim.collisions(["t"]) == []
    # A can as wide as the opening, held upright at the grasp point, clears the open hand.
    sim.set_object_pose("can", sim.end_effector("t", "gripper") * _side_grasp(0, 0, 0).inverse())
    assert sim.collisions(["can"]) == []
    sim.close()


# -- the examples, through the command line ------------------------------------------------
def _check(skeleton: str, scene: str, backend: str):
    done = subprocess.run([sys.executable, "-m", "skelcsp", "check", str(EXAMPLES / skeleton),
                           "--scene", str(EXAMPLES / scene), "--backend", backend, "--json"],
                          capture_output=True, text=True, timeout=600)
    assert done.stdout, done.stderr
    return done.returncode, json.loads(done.stdout)


@needs_erd
@pytest.mark.parametrize("backend", SIMULATORS)
def test_the_papers_example_with_the_pr2_is_feasible(backend):
    code, result = _check("table2-pr2.txt", "table2-pr2.yaml", backend)
    assert code == 0 and result["status"] == "feasible", result.get("reason")
    assert len(result["bindings"]) == 9


@needs_erd
@pytest.mark.parametrize("backend", SIMULATORS)
def test_the_example_with_tiago_is_feasible(backend):
    code, result = _check("table2-tiago.txt", "table2-tiago.yaml", backend)
    assert code == 0 and result["status"] == "feasible", result.get("reason")


# -- skelcsp robot-check -------------------------------------------------------------------
def _edited_pr2(tmp_path, old: str, new: str):
    from importlib.resources import files

    text = (files("skelcsp.plugins.robots") / "pr2.yaml").read_text()
    assert old in text
    path = tmp_path / "pr2-edited.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


@needs_erd
def test_robot_check_passes_the_pr2():
    from skelcsp.robot_check import check_robot

    lines = []
    report = check_robot("pr2", "all", out=lines.append)
    assert report.problems == [], report.problems
    text = "\n".join(lines)
    assert "srdf: 1163 allowed pairs" in text
    for kind in SIMULATORS:
        assert f"{kind}: loaded" in text
    assert text.count("IK reached") == 2 * len(SIMULATORS)


@needs_erd
def test_robot_check_names_a_misspelt_joint_and_the_closest_one(tmp_path):
    path = _edited_pr2(tmp_path, "r_wrist_roll_joint]", "r_wrist_rol_joint]")
    done = subprocess.run([sys.executable, "-m", "skelcsp", "robot-check", str(path)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 2
    assert ("hand 'rgripper': joint 'r_wrist_rol_joint' not in URDF; did you mean 'r_wrist_roll_joint'?"
            in done.stdout), done.stdout


@needs_erd
def test_robot_check_says_when_the_approach_is_not_z(tmp_path):
    from skelcsp.robot_check import check_robot

    path = _edited_pr2(tmp_path, "    tool_frame: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 1.5707963267948966, 0.0]}\n", "")
    report = check_robot(str(path))
    assert any(p.startswith("hand 'rgripper': the wrist lies at") and "tool_frame" in p
               for p in report.problems), report.problems


@needs_erd
def test_robot_check_flags_a_tuck_outside_the_limits_and_an_arm_joint_off_the_chain(tmp_path):
    from skelcsp.robot_check import check_robot

    path = _edited_pr2(tmp_path, "tuck: [-0.16, 1.375,", "tuck: [-3.0, 1.375,")
    text = path.read_text().replace("r_shoulder_pan_joint, r_shoulder_lift_joint",
                                    "l_shoulder_pan_joint, r_shoulder_lift_joint", 1)
    path.write_text(text)
    report = check_robot(str(path))
    assert any("tuck value -3 for 'l_shoulder_pan_joint' is outside its limits" in p for p in report.problems)
    assert any("arm joint 'l_shoulder_pan_joint' does not move end effector 'r_gripper_tool_frame'" in p
               for p in report.problems)
    assert any("arm joint 'l_shoulder_pan_joint' also belongs to hand" in p for p in report.problems)


def test_robot_check_of_an_unknown_robot_suggests_the_closest(capsys):
    from skelcsp.cli import main

    assert main(["robot-check", "mobile_panda"]) == 2
    assert "did you mean 'mobile-panda'" in capsys.readouterr().out


def test_robot_check_passes_the_mobile_panda():
    done = subprocess.run([sys.executable, "-m", "skelcsp", "robot-check", "mobile-panda", "--backend",
                           "pybullet"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "robot 'mobile-panda': no problems" in done.stdout


def test_robot_check_skips_an_uninstalled_backend_unless_asked_for_it():
    run = ("import sys; sys.modules['dartpy'] = None\n"
           "from skelcsp.cli import main\n"
           "sys.exit(main(['robot-check', 'mobile-panda', '--backend', sys.argv[1]]))")
    done = subprocess.run([sys.executable, "-c", run, "all"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "dart: skipped" in done.stdout and "pip install 'skelcsp[dart]'" in done.stdout
    done = subprocess.run([sys.executable, "-c", run, "dart"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 2
    assert "- dart: backend 'dart' needs the Python module 'dartpy'" in done.stdout
