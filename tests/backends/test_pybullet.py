"""The PyBullet backend: the shared contract, the simulator's primitives, the OMPL helpers."""

from __future__ import annotations

import math
import random
import subprocess
import sys
import textwrap

import pytest

from skelcsp.backends import _motion as planning
from skelcsp.backends.pybullet import PyBulletBackend, PyBulletSimulator
from skelcsp.schemas.geometry import Pose, wrap_angle
from skelcsp.plugins import load_robot

from skelcsp.plugins.testing import BackendContract, SimulatorContract, contract_scene

ROBOT, HAND = "r1", "gripper"


class TestPyBulletContract(BackendContract):
    backend_name = "pybullet"


class TestPyBulletSimulatorContract(SimulatorContract):
    """The shared simulator tests, and what only PyBullet's own handles show."""

    simulator_class = PyBulletSimulator

    def test_base_frame_and_mount(self, sim, desc):
        # The URDF root (link0) sits at the mount; the COM offset of link0 (5 cm) is compensated.
        pb, cid = sim.pybullet, sim.client
        base = Pose.from_xy_yaw(0.3, -0.2, 0.7)
        sim.set_base(ROBOT, base)
        uid = sim.robot_uids(ROBOT)[0]
        state = pb.getLinkState(uid, 0, computeForwardKinematics=True, physicsClientId=cid)
        root, _ = pb.getBasePositionAndOrientation(uid, physicsClientId=cid)
        mount = base * Pose(desc.base.mount)
        # getBasePositionAndOrientation reports the COM: 5 cm above link0's frame.
        assert root[2] == pytest.approx(mount.xyz[2] + 0.05, abs=1e-6)
        # Joint 1 (link1's frame) is 0.333 m above link0's frame.
        assert state[4][2] == pytest.approx(mount.xyz[2] + 0.333, abs=1e-6)

    def test_allowed_pairs_are_out_of_the_narrowphase(self, sim, desc):
        # link7 and the hand touch by design (joined through the shapeless link8): Bullet
        # must not compute them, while a pair that may collide still reports its contact.
        pb, cid = sim.pybullet, sim.client
        keys = {name: key for key, name in sim._names.items()}   # "robot/link" -> (uid, link)
        sim.set_arm(ROBOT, HAND, desc.hands[HAND].tuck)
        pb.performCollisionDetection(physicsClientId=cid)
        touching = {frozenset(((cp[1], cp[3]), (cp[2], cp[4]))) for cp in pb.getContactPoints(physicsClientId=cid)}
        link7, hand = keys[f"{ROBOT}/panda_link7"], keys[f"{ROBOT}/panda_hand"]
        assert pb.getClosestPoints(link7[0], hand[0], 0.0, linkIndexA=link7[1], linkIndexB=hand[1], physicsClientId=cid)
        assert frozenset((link7, hand)) not in touching
        # The wrist bent back, the hand meets link5: a pair that may collide, reported.
        sim.set_arm(ROBOT, HAND, [-2.2, -1.4, -2.6, -0.1, 2.1, 0.2, 0.0])
        assert (f"{ROBOT}/panda_hand", f"{ROBOT}/panda_link5") in sim.collisions([ROBOT])

    def test_ik_keeps_the_fingers_open(self, sim, desc):
        # calculateInverseKinematics moves every movable joint of the body, fingers too.
        pb, cid, uid = sim.pybullet, sim.client, sim.robot_uids(ROBOT)[0]
        fingers = sim._robots[ROBOT].arms[HAND].fingers
        opened = [pb.getJointState(uid, j, physicsClientId=cid)[0] for j in fingers]
        sim.set_arm(ROBOT, HAND, [0.3, -0.2, 0.1, -2.0, 0.2, 1.9, 0.5])
        target = sim.end_effector(ROBOT, HAND)
        sim.set_arm(ROBOT, HAND, desc.hands[HAND].tuck)
        assert sim.solve_ik(ROBOT, HAND, target, random.Random(0)) is not None
        assert [pb.getJointState(uid, j, physicsClientId=cid)[0] for j in fingers] == opened


# -- the package ------------------------------------------------------------------------
def test_import_keeps_stdout_and_stderr_clean():
    code = "import skelcsp.backends.pybullet as m; m.PyBulletSimulator()"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "" and done.stderr == ""


def test_planning_leaves_no_nanobind_leak_and_no_ompl_chatter():
    code = textwrap.dedent("""
        from skelcsp.backends import _motion as p
        r = p.plan_joints(lambda q: not (abs(q[0]) < 0.2 and q[1] < 0.5), (-1.0, 0.0), (1.0, 0.0),
                          [(-2.0, 2.0), (-2.0, 2.0)], budget=5000)
        print(r.found)
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"
    assert "leak" not in done.stderr and done.stderr == ""


def test_unknown_options_are_refused():
    with pytest.raises(TypeError, match="path_budget"):
        PyBulletBackend(contract_scene(), {ROBOT: load_robot("mobile-panda")}, path_budgte=100)


# -- the OMPL helpers ---------------------------------------------------------------------
def _slot(q):
    # A wall at |x| < 0.2 with a gap at y > 0.5.
    return not (abs(q[0]) < 0.2 and q[1] < 0.5)


LIMITS = [(-2.0, 2.0), (-2.0, 2.0)]


def test_straight_motion_needs_no_planner():
    r = planning.plan_joints(lambda q: True, (-1.0, 0.0), (1.0, 0.0), LIMITS)
    assert r.found and r.direct and r.attempts == 0 and r.path == ((-1.0, 0.0), (1.0, 0.0))


def test_shortcut_waypoints_are_tried_before_ompl():
    r = planning.plan_joints(_slot, (-1.0, 0.0), (1.0, 0.0), LIMITS, shortcuts=[[(0.0, -1.9)], [(0.0, 1.0)]])
    assert r.found and r.direct and r.path == ((-1.0, 0.0), (0.0, 1.0), (1.0, 0.0))


def test_ompl_finds_the_gap_and_every_state_of_the_result_is_valid():
    r = planning.plan_joints(_slot, (-1.0, 0.0), (1.0, 0.0), LIMITS, budget=20000)
    assert r.found and not r.direct and r.attempts >= 1 and 0 < r.checked <= 20000
    for a, b in zip(r.path, r.path[1:]):
        assert all(_slot(s) for s in planning.interpolate_joints(a, b, 0.005))


def test_a_plan_depends_on_its_seed_and_query_not_on_the_plans_before_it():
    def slot():
        r = planning.plan_joints(_slot, (-1.0, 0.0), (1.0, 0.0), LIMITS, budget=20000, seed=3)
        assert r.found and not r.direct
        return r.checked, r.path

    first = slot()
    # Other queries and seeds draw from OMPL's process-wide stream in between.
    others = {planning.plan_joints(_slot, (-1.5, y), (1.5, -y), LIMITS, budget=20000, seed=s).checked
              for s in (0, 1, 2) for y in (0.1, 0.3)}
    assert slot() == first and slot() == first
    # The seed is used: across seeds the same query draws other states.
    counts = {planning.plan_joints(_slot, (-1.0, 0.0), (1.0, 0.0), LIMITS, budget=20000, seed=s).checked
              for s in range(6)}
    assert len(counts) > 1 and len(others) > 1


def test_the_range_bounds_every_edge_rrt_connect_grows(monkeypatch):
    raw = []
    keep = planning.shorten
    monkeypatch.setattr(planning, "shorten", lambda states, *a: raw.append(list(states)) or keep(states, *a))

    def longest(reach):
        raw.clear()
        r = planning.plan_joints(_slot, (-1.0, 0.0), (1.0, 0.0), LIMITS, budget=20000, reach=reach)
        assert r.found and not r.direct
        return max(math.dist(a, b) for a, b in zip(raw[-1], raw[-1][1:]))

    assert longest(0.25) <= 0.25 + 1e-9
    # OMPL's own range, a fifth of the extent (1.13 here), lets longer edges through.
    assert longest(None) > 0.25


def test_detours_are_cut_where_a_straight_motion_is_valid():
    dense = lambda a, b: planning.interpolate_joints(a, b, 0.01)
    wander = [(-1.0, 0.0), (-1.5, 1.5), (-0.5, 1.8), (0.0, 0.8), (1.5, 1.5), (1.0, 0.0)]
    # Through the gap: the first corner that sees past the wall is kept, the loops go.
    assert planning.shorten(wander, dense, _slot) == ((-1.0, 0.0), (0.0, 0.8), (1.0, 0.0))
    assert planning.shorten(wander, dense, lambda q: True) == ((-1.0, 0.0), (1.0, 0.0))
    r = planning.plan_joints(_slot, (-1.0, 0.0), (1.0, 0.0), LIMITS, budget=20000)
    assert len(r.path) <= 4


def test_no_path_through_a_closed_wall_within_the_counted_budget():
    calls = []

    def wall(q):
        calls.append(q)
        return abs(q[0]) >= 0.2

    r = planning.plan_joints(wall, (-1.0, 0.0), (1.0, 0.0), LIMITS, budget=300)
    assert not r.found and r.reason == "no path within a budget of 300 states checked"
    # The budget is the count of states OMPL checked; it stops within one extension.
    assert 300 <= r.checked < 400 and len(calls) >= r.checked


def test_dense_recheck_rejects_grazes():
    # The planner's check accepts everything; the dense check (every 0.01) forbids a band
    # 3 cm wide that every path must cross: each solution is rejected.
    r = planning.plan_joints(lambda q: True, (-1.0, 0.0), (1.0, 0.0), LIMITS, budget=5000,
                             dense_valid=lambda q: abs(q[0]) > 0.015, attempts=2)
    assert not r.found and "grazed" in r.reason


def test_se2_yaw_is_wrapped_and_pi_is_accepted():
    # Yaw pi is outside OMPL's [-pi, pi): the helper wraps it.
    r = planning.plan_se2(lambda s: True, (0.0, 0.0, math.pi), (1.0, 1.0, -math.pi), (-2, 2, -2, 2))
    assert r.found
    assert wrap_angle(math.pi) == -math.pi
    states = planning.interpolate_se2((0.0, 0.0, 3.0), (0.0, 0.0, -3.0), 0.01, 1.0)
    # The short way round through pi, not through zero.
    assert all(abs(s[2]) > 2.9 for s in states)


def test_stable_seed_is_a_digest_not_hash():
    code = "from skelcsp.backends._motion import stable_seed; print(stable_seed('a', 1, (2.0,)))"
    outs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout for _ in range(2)}
    assert len(outs) == 1 and outs.pop().strip() == str(planning.stable_seed("a", 1, (2.0,)))


def test_a_moved_object_leaves_no_stale_contact():
    # Bullet kept the old manifold of object03 and box5 after a reset moved object03
    # 0.4 m away and reported it as a -0.455 m penetration (found by benchmarks/agreement.py).
    from skelcsp.backends.pybullet._sim import PyBulletSimulator
    from skelcsp.compiler import compile_skeleton
    from skelcsp.schemas.geometry import Pose
    from skelcsp.schemas.load import builtin

    compiled = compile_skeleton(scene=builtin("examples/table2-O2.yaml"))
    sim = PyBulletSimulator()
    sim.load(compiled.scene, compiled.model.robots)
    try:
        sim.set_object_pose("object03", Pose((-1.2, 0.3, 0.661)))
        assert ("box5", "object03") in sim.collisions(["object03"])
        sim.set_object_pose("object03", Pose((-0.8, 0.3, 0.661)))
        assert sim.collisions(["object03"]) == []
    finally:
        sim.close()
