"""The DART backend: the shared contract, and DartSimulator's primitives on their own."""

from __future__ import annotations

import math
import random
import subprocess
import sys
import textwrap

import numpy as np
import pytest

pytest.importorskip("dartpy", reason="dartpy is not installed (pip install 'skelcsp[dart]')")

from skelcsp.backends.dart import DartSimulator  # noqa: E402
from skelcsp.backends.robot_files import resolve_urdf  # noqa: E402
from skelcsp.plugins.robots import mobile_panda  # noqa: E402
from skelcsp.plugins.testing import BackendContract, SimulatorContract  # noqa: E402
from skelcsp.schemas.geometry import Pose  # noqa: E402
from skelcsp.schemas.scene import Scene  # noqa: E402


class TestDartContract(BackendContract):
    backend_name = "dart"


class TestDartSimulatorContract(SimulatorContract):
    simulator_class = DartSimulator


ROBOT = "r1"
HAND = "gripper"


def _scene(**extra) -> Scene:
    data = {
        "robots": {ROBOT: {"plugin": "mobile-panda", "base": [0.0, 0.0, 0.0]}},
        "planes": {"table01": {"center": [1.0, 0.0], "size": [0.6, 0.8], "height": 0.6}},
        "objects": {"object01": {"shape": "box", "size": [0.05, 0.05, 0.12], "on": "table01",
                                 "xy": [0.9, 0.0]},
                    "can": {"shape": "cylinder", "size": [0.06, 0.12], "on": "table01",
                            "xy": [1.1, 0.2]}},
        "obstacles": {"post": {"shape": "box", "size": [0.1, 0.1, 1.0], "xyz": [-1.0, 1.0, 0.5]}},
    }
    data.update(extra)
    return Scene.model_validate(data)


@pytest.fixture(scope="module")
def desc():
    return mobile_panda()


@pytest.fixture()
def sim(desc):
    s = DartSimulator()
    s.load(_scene(), {ROBOT: desc})
    yield s
    s.close()


def _fk_matrix(sim, robot=ROBOT, hand=HAND) -> np.ndarray:
    # The DART frame itself, not a Pose (which rounds to a micrometre and 1e-6).
    return sim._robots[robot].hands[hand].end_effector.getWorldTransform().matrix()


# -- building -------------------------------------------------------------------------
def test_scene_names(sim):
    names = set(sim.names())
    assert {"table01", "object01", "can", "post", f"{ROBOT}/base", f"{ROBOT}/panda_link0",
            f"{ROBOT}/panda_hand", f"{ROBOT}/panda_leftfinger"} <= names
    # Links without collision geometry are no collision bodies.
    assert f"{ROBOT}/panda_link8" not in names and f"{ROBOT}/panda_grasptarget" not in names
    assert set(sim.robot_names(ROBOT)) == {n for n in names if n.startswith(f"{ROBOT}/")}


def test_urdf_found_without_pybullet(desc):
    urdf, dirs = resolve_urdf(desc.urdf)
    assert urdf.name == "panda.urdf" and urdf.is_file()
    assert dirs["meshes"] == urdf.parent / "meshes"


def test_mesh_warnings_stay_off_stderr():
    code = textwrap.dedent("""
        from skelcsp.backends.dart._sim import DartSimulator
        from skelcsp.plugins.robots import mobile_panda
        from skelcsp.schemas.scene import Scene
        scene = Scene.model_validate({"robots": {"r": {"plugin": "mobile-panda"}}})
        sim = DartSimulator()
        sim.load(scene, {"r": mobile_panda()})
        sim.close()
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stderr == "" and done.stdout == ""


def test_choosing_dart_never_imports_pybullet():
    code = textwrap.dedent("""
        import sys
        from skelcsp.plugins import load_backend, load_robot
        from skelcsp.schemas.scene import Scene
        cls = load_backend("dart")
        scene = Scene.model_validate({"robots": {"r": {"plugin": "mobile-panda"}}})
        backend = cls(scene, {"r": load_robot("mobile-panda")}, seed=0)
        backend.close()
        leaked = sorted(m for m in sys.modules if m.split(".")[0] in ("pybullet", "pybullet_data"))
        print(leaked)
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


# -- kinematics -----------------------------------------------------------------------
def test_base_pose_moves_the_whole_robot(sim):
    local = _fk_matrix(sim)
    rng = random.Random(7)
    for _ in range(50):
        # Random yaws give Poses whose rounded quaternions DART would reject unless
        # renormalised (see _pose_matrix): every one must move the robot.
        base = Pose.from_xy_yaw(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-math.pi, math.pi))
        sim.set_base(ROBOT, base)
        expected = base.matrix() @ local
        got = _fk_matrix(sim)
        assert np.abs(got - expected).max() < 1e-5


def test_mount_and_end_effector_frame(sim, desc):
    sim.set_base(ROBOT, Pose.from_xy_yaw(0.0, 0.0, 0.0))
    link0 = sim._robots[ROBOT].links["panda_link0"].getWorldTransform().matrix()
    assert link0[:3, 3] == pytest.approx(desc.base.mount)
    # All joints at zero: the Panda's grasp target is 0.088 m forward of link0 and
    # 0.333 + 0.316 + 0.384 - 0.107 - 0.105 = 0.821 m above it, pointing down.
    sim.set_arm(ROBOT, HAND, [0.0] * 7)
    fk = _fk_matrix(sim)
    mx, my, mz = desc.base.mount
    assert fk[:3, 3] == pytest.approx([mx + 0.088, my, mz + 0.821], abs=1e-6)
    assert fk[:3, 2] == pytest.approx([0.0, 0.0, -1.0], abs=1e-9)


def test_ik_moves_only_the_arm(sim, desc):
    sim.set_base(ROBOT, Pose.from_xy_yaw(0.2, 0.0, 0.0))
    sim.set_arm(ROBOT, HAND, [0.3, -0.2, 0.1, -2.0, 0.2, 1.9, 0.5])
    target = sim.end_effector(ROBOT, HAND)
    skel = sim._robots[ROBOT].skeleton
    fingers = [skel.getJoint(j).getPosition(0) for j in desc.hands[HAND].finger_joints]
    assert fingers == pytest.approx(desc.hands[HAND].finger_open)
    base_before = sim._robots[ROBOT].links["base"].getWorldTransform().matrix()
    sim.set_arm(ROBOT, HAND, desc.hands[HAND].tuck)
    assert sim.solve_ik(ROBOT, HAND, target, random.Random(42)) is not None
    assert [skel.getJoint(j).getPosition(0) for j in desc.hands[HAND].finger_joints] == fingers
    assert np.array_equal(sim._robots[ROBOT].links["base"].getWorldTransform().matrix(), base_before)


def test_collisions_need_a_loaded_scene(desc):
    s = DartSimulator()
    s.load(_scene(), {ROBOT: desc})
    s.close()
    with pytest.raises(RuntimeError):
        s.collisions()


def test_unknown_names_suggest(sim):
    with pytest.raises(KeyError, match="gripper"):
        sim.set_arm(ROBOT, "griper", [0.0] * 7)
    with pytest.raises(KeyError, match="object01"):
        sim.set_object_pose("object1", Pose())
    with pytest.raises(KeyError, match="table01"):
        sim.collisions(["tabel01"])


# -- collisions -----------------------------------------------------------------------
def test_named_pairs_robot_and_scene(sim):
    # Base box (0.5 x 0.5, on the floor) driven into the post.
    sim.set_base(ROBOT, Pose.from_xy_yaw(-1.0, 0.8, 0.0))
    assert sim.collisions([ROBOT]) == [("post", f"{ROBOT}/base")]
    assert sim.collisions(["post"]) == [("post", f"{ROBOT}/base")]
    assert sim.collisions(["table01"]) == []
    assert sim.collisions([ROBOT], ignore=frozenset({frozenset(("post", f"{ROBOT}/base"))})) == []


def test_object_pairs_and_parking(sim):
    # object01 sunk into the table top, and the can moved onto it.
    sim.set_object_pose("object01", Pose((0.9, 0.0, 0.6)))
    sim.set_object_pose("can", Pose((0.92, 0.0, 0.6)))
    assert sim.collisions(["object01"]) == [("can", "object01"), ("object01", "table01")]
    assert ("can", "table01") in sim.collisions()
    sim.set_object_pose("can", None)
    assert sim.collisions(["can"]) == []
    assert sim.object_pose("can").xyz[2] < -10


def test_meshes_are_hollow(desc):
    # FCL checks the Panda's triangle meshes as surfaces (PyBullet would use their convex
    # hulls): a small cube entirely inside panda_link0 touches no triangle.
    s = DartSimulator()
    s.load(_scene(objects={"cube": {"shape": "box", "size": [0.02, 0.02, 0.02], "xyz": [5.0, 5.0, 0.1]}}),
           {ROBOT: desc})
    try:
        s.set_base(ROBOT, Pose.from_xy_yaw(0.0, 0.0, 0.0))
        mx, my, mz = desc.base.mount
        s.set_object_pose("cube", Pose((mx, my, mz + 0.06)))
        assert s.collisions(["cube"]) == []
        s.set_object_pose("cube", Pose((mx, my + 0.08, mz + 0.06)))  # straddling link0's shell
        assert s.collisions(["cube"]) == [("cube", f"{ROBOT}/panda_link0")]
    finally:
        s.close()
