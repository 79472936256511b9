"""PyBullet implementation of the simulator primitives (:mod:`skelcsp.backends.simulator`).

One :class:`PyBulletSimulator` owns one DIRECT-mode physics client; every call passes its
``physicsClientId``, so several simulators coexist in one process and nothing relies on
PyBullet's implicit global client. The simulation is never stepped: bodies are placed
with ``reset*`` calls and only collision queries are asked.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import re
import shutil
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from skelcsp.backends.robot_files import missing_meshes, resolve_urdf
from skelcsp.backends.protocol import Proximity
from skelcsp.backends.robot_model import BASE_LINK, LinkTree, allowed_self_collisions
from skelcsp.backends.scene_model import parking_spot, plane_boxes
from skelcsp.backends.simulator import Box, Simulator
from skelcsp.schemas.errors import did_you_mean
from skelcsp.schemas.geometry import Pose, quat_matrix, rotation_vector, yaw_quat
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Body, Plane, Scene

__all__ = ["PyBulletSimulator", "import_pybullet"]

_pb = None


@contextlib.contextmanager
def _quiet_fds():
    """File descriptors 1 and 2 pointed at /dev/null, C stdio buffers flushed before they
    are restored (or a buffered line would come out later, at exit). Does nothing when
    the process has no fd 1 or 2 (daemonised): there is nothing to protect."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, ValueError):  # closed or replaced by a non-file
            pass
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        try:
            ctypes.CDLL(None).fflush(None)
        except (OSError, AttributeError):  # no libc symbol table: nothing buffered to lose
            pass
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in saved + [devnull]:
            os.close(fd)


def import_pybullet():
    """Import pybullet with file descriptors 1 and 2 pointed at /dev/null.

    pybullet's C extension prints "pybullet build time: ..." with C stdio when it is
    imported (to stdout or stderr, depending on the build; see docs/backends.md).
    ``--json`` needs a clean stdout and a CLI user needs no noise, so the import runs
    with both fds redirected. A failing import still raises its ImportError.
    """
    global _pb
    if _pb is not None:
        return _pb
    with _quiet_fds():
        import pybullet
    _pb = pybullet
    return _pb


@dataclass
class _Arm:
    joints: list[int]            # PyBullet joint indices of the arm, description order
    limits: list[tuple[float, float]]
    ee: int                      # link index of the end effector
    axes: np.ndarray             # (n, 3) joint axes in their child link frames
    prismatic: np.ndarray        # (n,) bool
    fingers: list[int]
    finger_open: list[float]
    dofs: list[int]              # positions of the arm joints in calculateInverseKinematics' result
    lo: np.ndarray = field(default=None)
    hi: np.ndarray = field(default=None)
    z_sign: np.ndarray | None = None   # (n, 1) +-1 when every axis is its link's +-z, else None
    # The description's tool_frame (grasp frame in the end-effector link's frame) as
    # (xyz, quat), its inverse, and its rotation matrix; None when the link's frame is
    # the grasp frame.
    tool: tuple | None = None
    tool_inv: tuple | None = None
    tool_r: np.ndarray | None = None
    propose: bool = True         # start each descent from calculateInverseKinematics' answer


@dataclass
class _Robot:
    name: str
    desc: RobotDescription
    arm_uid: int
    box_uid: int | None
    com_offset: tuple            # (pos, orn) of the URDF root's inertial frame
    link_names: dict[int, str]   # link index (-1 = root) -> full name "robot/link"
    arms: dict[str, _Arm] = field(default_factory=dict)
    allowed: set[frozenset[str]] = field(default_factory=set)
    ignored: set[str] = field(default_factory=set)   # names of links out of every check


class PyBulletSimulator(Simulator):
    """Scene, robots and collision queries in one PyBullet DIRECT client."""

    single_descent_ik = True
    skips_self_collisions = True

    def __init__(self, visual: bool = False) -> None:
        """``visual=True`` also loads the URDFs' visual meshes (for pictures)."""
        self._visual = visual
        self._pb = import_pybullet()
        self._client: int | None = None
        self._names: dict[tuple[int, int], str] = {}   # (uid, link) -> name
        self._uids: dict[str, int] = {}                # scene body name -> uid
        self._robots: dict[str, _Robot] = {}
        self._owner: dict[int, str] = {}               # uid -> robot name, for robot bodies
        self._park: dict[str, tuple[float, float, float]] = {}
        self._env_uids: list[int] = []                 # every uid, for distance queries
        self._fewer_links: dict[tuple[int, int], tuple[int, ...] | None] = {}   # see _others
        self._links: dict[int, list[int]] = {}         # uid -> its links that have shapes
        self._ignored: set[str] = set()                # robot links no check looks at

    # -- building -------------------------------------------------------------------------
    def load(self, scene: Scene, robots: dict[str, RobotDescription]) -> None:
        """Build the scene: planes (top and legs as boxes), objects, obstacles, robots at
        their initial poses with arms tucked and grippers open."""
        pb = self._pb
        if self._client is not None:
            self.close()
        self._client = pb.connect(pb.DIRECT)
        cid = self._client
        # No gravity, no stepping: the engine is used as a collision and kinematics library.
        pb.setGravity(0, 0, 0, physicsClientId=cid)
        for name, plane in scene.planes.items():
            self._add(name, self._plane(plane))
        for i, (name, body) in enumerate(scene.objects.items()):
            # Movable objects get a mass: Bullet never reports contacts between two static
            # (mass 0) bodies, and an object must be checked against tables and obstacles.
            uid = self._body(body, mass=1.0)
            self._add(name, uid)
            self._park[name] = parking_spot(i)
            self.set_object_pose(name, Pose(scene.body_center(name), yaw_quat(body.yaw)))
        for name, body in scene.obstacles.items():
            uid = self._body(body, mass=0.0)
            self._add(name, uid)
            pb.resetBasePositionAndOrientation(uid, scene.body_center(name), yaw_quat(body.yaw),
                                               physicsClientId=cid)
        for rname, rscene in scene.robots.items():
            self._load_robot(rname, robots[rname])
            self.set_base(rname, Pose.from_xy_yaw(*rscene.base))
            for hand, h in robots[rname].hands.items():
                self.set_arm(rname, hand, h.tuck)

    def _filter_allowed(self, uid: int, box_uid: int | None, by_link: dict[str, int],
                        has_shape: dict[int, bool], allowed) -> None:
        """Take the robot's allowed pairs out of Bullet's narrowphase.

        No check counts them (``_keep`` drops them by name), but Bullet would still
        compute them in every ``performCollisionDetection``, and the costliest are the
        pairs that touch by design (the Panda's link7 and hand, its fingers): GJK plus a
        penetration-depth solve each time. Taking them out cuts an arm check by about a
        third with the same answers (docs/backends.md). Distance queries
        (``getClosestPoints``) do not read this filter and stay filtered by name.
        """
        pb, cid = self._pb, self._client

        def key(link: str):
            if link == BASE_LINK and box_uid is not None:
                return box_uid, -1
            index = by_link.get(link)
            return None if index is None or not has_shape.get(index) else (uid, index)

        for pair in allowed:
            a, b = (key(link) for link in sorted(pair))
            if a is not None and b is not None:
                pb.setCollisionFilterPair(a[0], b[0], a[1], b[1], 0, physicsClientId=cid)

    def _add(self, name: str, uid: int) -> None:
        self._uids[name] = uid
        self._names[(uid, -1)] = name
        self._links[uid] = [-1]
        self._env_uids.append(uid)

    def _plane(self, plane: Plane) -> int:
        pb, cid = self._pb, self._client
        boxes = plane_boxes(plane)
        halves = [[s / 2 for s in size] for size, _ in boxes]
        frames = [list(centre) for _, centre in boxes]
        col = pb.createCollisionShapeArray([pb.GEOM_BOX] * len(halves), halfExtents=halves,
                                           collisionFramePositions=frames, physicsClientId=cid)
        return pb.createMultiBody(0.0, col, -1, [plane.center[0], plane.center[1], 0.0],
                                  yaw_quat(plane.yaw), physicsClientId=cid)

    def _body(self, body: Body, mass: float) -> int:
        pb, cid = self._pb, self._client
        if body.shape == "box":
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[s / 2 for s in body.size],
                                          physicsClientId=cid)
        elif body.shape == "sphere":
            col = pb.createCollisionShape(pb.GEOM_SPHERE, radius=body.size[0] / 2, physicsClientId=cid)
        else:
            col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=body.size[0] / 2,
                                          height=body.size[1], physicsClientId=cid)
        return pb.createMultiBody(mass, col, -1, [0.0, 0.0, 0.0], physicsClientId=cid)

    def _load_urdf(self, desc: RobotDescription) -> tuple[int, Path]:
        """Load the description's URDF; returns its body id and file.

        PyBullet resolves ``package://NAME/rest`` as ``NAME/rest`` relative to the URDF's
        folder, then to the client's search paths (the Panda's ``package://meshes/...``
        sits next to its URDF). Any other layout (example-robot-data's
        ``package://example-robot-data/robots/...`` lies folders above the URDF) is loaded
        from a copy whose package URIs and relative mesh paths are rewritten to absolute
        paths, with the folders :func:`resolve_urdf` found, the same ones DART is given.
        A search path would work too, but it is one per client and shared by every body.
        """
        pb, cid = self._pb, self._client
        path, dirs = resolve_urdf(desc.urdf, desc.source)
        load = path
        tmp = None
        # Checks never look at visual meshes, and parsing them is most of the load
        # (docs/backends.md). Only pictures (skelcsp render) ask for them.
        if not self._visual or any(folder != path.parent / name for name, folder in dirs.items()):
            text = path.read_text(errors="replace")
            if not self._visual:
                text = re.sub(r"<visual\b.*?</visual>", "", text, flags=re.S)

            def absolute(m: re.Match) -> str:
                fn = m.group(2)
                if fn.startswith("package://"):
                    name, _, rest = fn[len("package://"):].partition("/")
                    # PyBullet's own rule for an unknown package: NAME/rest next to the URDF.
                    fn = str(dirs[name] / rest) if name in dirs else str(path.parent / name / rest)
                elif not os.path.isabs(fn) and "://" not in fn:
                    fn = str(path.parent / fn)
                return f"{m.group(1)}{fn}{m.group(3)}"

            tmp = Path(tempfile.mkdtemp(prefix="skelcsp-urdf-"))
            load = tmp / path.name
            load.write_text(re.sub(r'(filename\s*=\s*")([^"]*)(")', absolute, text))
        # useFixedBase=False on purpose: the root link of a fixed-base multibody is static,
        # and Bullet skips static-static pairs, so the arm's root would never be reported
        # touching a table or an obstacle. The simulation is never stepped, so a free base
        # stays where it is put. URDF_USE_SELF_COLLISION checks every non-parent link pair;
        # the pairs that touch by design are filtered by name (the EXCLUDE_ALL_PARENTS
        # flag would leave only finger-finger checked, see docs/backends.md). The loader
        # prints a warning line per link without inertia (dozens on a PR2): silenced,
        # with the fds.
        try:
            with _quiet_fds():
                uid = pb.loadURDF(str(load), useFixedBase=False, flags=pb.URDF_USE_SELF_COLLISION,
                                  physicsClientId=cid)
        except pb.error as exc:
            # PyBullet says only "Cannot load URDF file." (its reasons went to the
            # silenced fds); a missing mesh is the usual one, and can be named.
            lost = missing_meshes(path, dirs)
            if lost:
                raise FileNotFoundError(
                    f"{path}: collision mesh {lost[0][1]} of link {lost[0][0]!r} not found"
                    f"{f' (+{len(lost) - 1} more)' if len(lost) > 1 else ''}; package folders: "
                    f"{', '.join(f'{k}={v}' for k, v in dirs.items()) or 'none'}") from None
            raise ValueError(f"PyBullet could not load {path}: {exc}") from None
        finally:
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)
        return uid, path

    def _load_robot(self, rname: str, desc: RobotDescription) -> None:
        pb, cid = self._pb, self._client
        uid, path = self._load_urdf(desc)
        # resetBasePositionAndOrientation places the root's centre of mass, not its URDF
        # frame (5 cm off on the Panda); remember the offset to compose with.
        com = pb.getDynamicsInfo(uid, -1, physicsClientId=cid)[3:5]
        root_name = pb.getBodyInfo(uid, physicsClientId=cid)[0].decode()
        link_names = {-1: f"{rname}/{root_name}"}
        by_link: dict[str, int] = {root_name: -1}
        by_joint: dict[str, int] = {}
        has_shape: dict[int, bool] = {}
        n = pb.getNumJoints(uid, physicsClientId=cid)
        for j in range(n):
            info = pb.getJointInfo(uid, j, physicsClientId=cid)
            lname = info[12].decode()
            link_names[j] = f"{rname}/{lname}"
            by_link[lname] = j
            by_joint[info[1].decode()] = j
        for link in range(-1, n):
            has_shape[link] = bool(pb.getCollisionShapeData(uid, link, physicsClientId=cid))
        # A mesh PyBullet cannot find or read leaves its link without collision geometry,
        # with only a warning (silenced above): say so rather than check against nothing.
        tree = LinkTree.from_urdf(path)
        lost = [name for name, count in tree.collisions.items()
                if count and name in by_link and not has_shape[by_link[name]]]
        if lost:
            raise FileNotFoundError(
                f"{path}: PyBullet loaded no collision geometry for link(s) {', '.join(lost[:5])}"
                f"{' ...' if len(lost) > 5 else ''} (a mesh file is missing or in a format it "
                f"cannot read; package folders: "
                f"{', '.join(f'{k}={v}' for k, v in resolve_urdf(desc.urdf, desc.source)[1].items()) or 'none'})")
        allowed = allowed_self_collisions(desc, tree)
        ignored: set[str] = set()
        for name in desc.ignore_links:
            # Out of the broadphase (no contacts, no cost) and, for distance queries,
            # which do not read the filter, out of every pair by name.
            pb.setCollisionFilterGroupMask(uid, by_link[name], 0, 0, physicsClientId=cid)
            has_shape[by_link[name]] = False
            ignored.add(f"{rname}/{name}")
        # calculateInverseKinematics answers one value per movable joint, in joint order.
        movable = [j for j in range(n) if pb.getJointInfo(uid, j, physicsClientId=cid)[2] != pb.JOINT_FIXED]
        box_uid = None
        if not desc.base.urdf_is_base:
            half = [s / 2 for s in desc.base.size]
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=cid)
            # A mass for the same reason as the objects: a static base box would never be
            # reported touching a static table.
            box_uid = pb.createMultiBody(1.0, col, -1, [0.0, 0.0, half[2]], physicsClientId=cid)
        robot = _Robot(rname, desc, uid, box_uid, com, link_names, ignored=ignored,
                       allowed={frozenset(f"{rname}/{link}" for link in pair) for pair in allowed})
        self._filter_allowed(uid, box_uid, by_link, has_shape, allowed)
        for link, full in link_names.items():
            self._names[(uid, link)] = full
        self._owner[uid] = rname
        self._env_uids.append(uid)
        self._links[uid] = [link for link in range(-1, n) if has_shape[link]]
        if box_uid is not None:
            self._names[(box_uid, -1)] = f"{rname}/{BASE_LINK}"
            self._owner[box_uid] = rname
            self._env_uids.append(box_uid)
            self._links[box_uid] = [-1]
        for jname, value in desc.fixed_joints.items():
            if jname not in by_joint:
                raise ValueError(f"robot {desc.name!r}: fixed joint {jname!r} is not in the URDF: "
                                 f"{did_you_mean(jname, by_joint)}")
            pb.resetJointState(uid, by_joint[jname], value, physicsClientId=cid)
        for hname, hand in desc.hands.items():
            for j in hand.arm_joints + hand.finger_joints:
                if j not in by_joint:
                    raise ValueError(f"robot {desc.name!r} hand {hname!r}: joint {j!r} is not in the "
                                     f"URDF: {did_you_mean(j, by_joint)}")
            if hand.end_effector not in by_link:
                raise ValueError(f"robot {desc.name!r} hand {hname!r}: end effector link "
                                 f"{hand.end_effector!r} is not in the URDF: "
                                 f"{did_you_mean(hand.end_effector, by_link)}")
            joints = [by_joint[j] for j in hand.arm_joints]
            limits, axes, prism = [], [], []
            for j in joints:
                info = pb.getJointInfo(uid, j, physicsClientId=cid)
                lo, hi = info[8], info[9]
                if hi < lo:  # continuous joint: PyBullet reports no limits
                    lo, hi = -math.pi, math.pi
                limits.append((lo, hi))
                axes.append(info[13])
                prism.append(info[2] == pb.JOINT_PRISMATIC)
            fingers = [by_joint[j] for j in hand.finger_joints]
            arm = _Arm(joints, limits, by_link[hand.end_effector], np.asarray(axes, float),
                       np.asarray(prism, bool), fingers, list(hand.finger_open),
                       [movable.index(j) for j in joints],
                       np.array([a for a, _ in limits]), np.array([b for _, b in limits]))
            # calculateInverseKinematics works on every movable joint of the body: on a
            # PR2 (30 of them) a call costs ~1 ms against ~10 us on the Panda (9), and its
            # answer for the arm barely helps the polish there (docs/backends.md). It is
            # kept where the arm is most of the body.
            arm.propose = len(movable) <= 2 * len(joints)
            if hand.tool_frame is not None:
                # Exact, from the rpy (a Pose would round the quaternion to 6 digits).
                m = np.asarray(hand.tool_frame.matrix(), dtype=float)
                quat = pb.getQuaternionFromEuler(hand.tool_frame.rpy)
                arm.tool = (tuple(hand.tool_frame.xyz), quat)
                arm.tool_inv = pb.invertTransform(arm.tool[0], quat)
                arm.tool_r = m[:3, :3]
            ax = np.asarray(axes, float)
            if np.allclose(ax[:, :2], 0.0) and np.allclose(np.abs(ax[:, 2]), 1.0):
                arm.z_sign = np.sign(ax[:, 2:3])
            for j, v in zip(fingers, hand.finger_open):
                pb.resetJointState(uid, j, v, physicsClientId=cid)
            robot.arms[hname] = arm
        self._robots[rname] = robot
        self._ignored |= ignored

    def close(self) -> None:
        """Free the engine. Idempotent."""
        if self._client is not None:
            try:
                self._pb.disconnect(physicsClientId=self._client)
            except Exception:  # already disconnected (server gone): nothing left to free
                pass
            self._client = None

    def __del__(self):
        self.close()

    # -- robot state ----------------------------------------------------------------------
    def set_base(self, robot: str, base: Pose) -> None:
        """Put the robot's base frame (on the floor) at ``base``."""
        pb, cid = self._pb, self._client
        r = self._robots[robot]
        b = r.desc.base
        if r.box_uid is not None:
            p, q = pb.multiplyTransforms(base.xyz, base.quat, (0.0, 0.0, b.size[2] / 2), (0, 0, 0, 1))
            pb.resetBasePositionAndOrientation(r.box_uid, p, q, physicsClientId=cid)
        p, q = pb.multiplyTransforms(base.xyz, base.quat, b.mount, yaw_quat(b.mount_yaw))
        p, q = pb.multiplyTransforms(p, q, r.com_offset[0], r.com_offset[1])
        pb.resetBasePositionAndOrientation(r.arm_uid, p, q, physicsClientId=cid)

    def set_arm(self, robot: str, hand: str, q: Sequence[float]) -> None:
        """Set the hand's arm joints (in the description's order)."""
        r = self._robots[robot]
        arm = r.arms[hand]
        self._pb.resetJointStatesMultiDof(r.arm_uid, arm.joints, [[float(v)] for v in q],
                                          physicsClientId=self._client)

    def arm_limits(self, robot: str, hand: str) -> list[tuple[float, float]]:
        """Joint limits of the hand's arm joints."""
        return list(self._robots[robot].arms[hand].limits)

    def end_effector(self, robot: str, hand: str) -> Pose:
        """World pose of the hand's end-effector frame (forward kinematics)."""
        p, q = self._ee(robot, hand)
        return Pose(tuple(p), tuple(q))

    def end_effector_rotation(self, robot: str, hand: str) -> np.ndarray:
        """World rotation of the hand's end-effector frame, straight from PyBullet's
        quaternion (no Pose: its rounding and normalising cost more than the query)."""
        return np.asarray(self._pb.getMatrixFromQuaternion(self._ee(robot, hand)[1])).reshape(3, 3)

    def _ee(self, robot: str, hand: str):
        r = self._robots[robot]
        # Index 4/5 is the URDF link frame; 0/1 would be the link's centre of mass.
        arm = r.arms[hand]
        s = self._pb.getLinkState(r.arm_uid, arm.ee, computeForwardKinematics=True,
                                  physicsClientId=self._client)
        if arm.tool is None:
            return s[4], s[5]
        return self._pb.multiplyTransforms(s[4], s[5], arm.tool[0], arm.tool[1])

    def solve_ik(self, robot: str, hand: str, target: Pose, rng, restarts: int = 10,
                 tolerance: tuple[float, float] = (1e-3, 1e-2)):
        """An arm configuration putting the end effector at ``target`` (world), moving only
        the hand's arm joints, within joint limits, verified by forward kinematics to
        ``tolerance`` (1 mm, 0.01 rad); None if none is found.

        The first attempt starts from the arm's current configuration, each of the
        ``restarts`` others from a configuration drawn from ``rng`` (a ``random.Random``).
        Leaves the arm at the solution, or as it was when none is found.

        Each attempt takes PyBullet's ``calculateInverseKinematics`` (C++, about 10 us a
        call) as a proposal, wraps it into the joint limits, and finishes with damped least
        squares on the geometric Jacobian of the arm joints alone. The proposal alone is
        not enough (none within 1 mm / 0.01 rad, see docs/backends.md): it ignores joint limits and moves
        every movable joint of the body (on a PR2 the torso and the other arm), so only
        its arm joints are kept and the polish decides.
        """
        r = self._robots[robot]
        arm = r.arms[hand]
        lo, hi = arm.lo, arm.hi
        tp = np.asarray(target.xyz, float)
        tr = target.rotation()
        before = np.asarray(self.arm_config(robot, hand), float)
        starts = [before]
        for _ in range(restarts):
            starts.append(np.array([rng.uniform(a, b) for a, b in arm.limits]))
        for q0 in starts:
            q = np.clip(q0, lo, hi)
            if arm.propose:
                q = self._propose(r, arm, q, target)
            q = self._dls(r, arm, q, tp, tr, lo, hi, tolerance)
            if q is not None:
                return tuple(float(v) for v in q)
        self.set_arm(robot, hand, before)
        return None

    def _propose(self, r: _Robot, arm: _Arm, q, target: Pose, rounds: int = 2):
        pb, cid = self._pb, self._client
        # PyBullet's IK places the link's frame: ask for the link pose that puts the
        # tool frame at the target.
        xyz, quat = target.xyz, target.quat
        if arm.tool_inv is not None:
            xyz, quat = pb.multiplyTransforms(xyz, quat, arm.tool_inv[0], arm.tool_inv[1])
        for _ in range(rounds):
            pb.resetJointStatesMultiDof(r.arm_uid, arm.joints, [[v] for v in q], physicsClientId=cid)
            sol = pb.calculateInverseKinematics(r.arm_uid, arm.ee, xyz, quat,
                                                maxNumIterations=10, residualThreshold=1e-5,
                                                physicsClientId=cid)
            q = np.clip(_wrap_into(np.array([sol[k] for k in arm.dofs]), arm.lo, arm.hi), arm.lo, arm.hi)
        return q

    def _dls(self, r: _Robot, arm: _Arm, q, tp, tr, lo, hi, tol, iters: int = 30):
        pb, cid = self._pb, self._client
        uid = r.arm_uid
        links = arm.joints  # in PyBullet the child link of joint j has index j
        query = links + [arm.ee]
        revolute = ~arm.prismatic
        all_revolute = bool(revolute.all())
        eye6 = np.eye(6)
        stall_ref = None
        for it in range(iters):
            pb.resetJointStatesMultiDof(uid, links, [[v] for v in q], physicsClientId=cid)
            states = pb.getLinkStates(uid, query, computeForwardKinematics=True, physicsClientId=cid)
            ee = states[-1]
            p = np.asarray(ee[4])
            rot = quat_matrix(ee[5])
            if arm.tool is not None:
                # The tool frame: the Jacobian below is taken at its origin, and its
                # angular part is the same for every frame of the link.
                p = p + rot @ np.asarray(arm.tool[0])
                rot = rot @ arm.tool_r
            ep = tp - p
            er = rotation_vector(tr @ rot.T)    # world frame, rotating rot onto tr
            npos, nrot = float(np.linalg.norm(ep)), float(np.linalg.norm(er))
            if npos < tol[0] and nrot < tol[1]:
                return q
            norm = npos + 0.3 * nrot
            # Give up on an attempt that stopped converging (a joint-limit corner or a
            # singularity): a fresh restart is cheaper than more iterations here.
            if it % 5 == 0:
                if stall_ref is not None and norm > 0.7 * stall_ref:
                    return None
                stall_ref = norm
            # Geometric Jacobian from the joint frames (a child link's frame is its
            # joint's frame in URDF): axis a_k in world, column [a_k x (p - o_k); a_k].
            joints = states[:-1]
            origins = np.array([s[4] for s in joints])
            quats = np.array([s[5] for s in joints])
            if arm.z_sign is not None:
                # Every axis is the link's +-z: the third column of each rotation.
                x, y, z, w = quats.T
                axes = np.empty((len(joints), 3))
                axes[:, 0] = 2 * (x * z + y * w)
                axes[:, 1] = 2 * (y * z - x * w)
                axes[:, 2] = 1 - 2 * (x * x + y * y)
                axes *= arm.z_sign
            else:
                axes = _rotate(quats, arm.axes)
            lever = p - origins
            if all_revolute:
                lin, ang = _cross(axes, lever), axes
            else:
                lin = np.where(revolute[:, None], _cross(axes, lever), axes)
                ang = np.where(revolute[:, None], axes, 0.0)
            jac = np.empty((6, len(joints)))
            jac[:3] = lin.T
            jac[3:] = ang.T
            err = np.concatenate([ep, er])
            lam = 0.01 + 0.1 * min(norm, 1.0)
            dq = jac.T @ np.linalg.solve(jac @ jac.T + (lam * lam) * eye6, err)
            big = float(np.abs(dq).max())
            if big > 0.4:
                dq *= 0.4 / big
            q = np.clip(q + dq, lo, hi)
        return None

    # -- world state ----------------------------------------------------------------------
    def set_object_pose(self, name: str, pose: Pose | None) -> None:
        """Move a movable object (its centre) to ``pose``; None parks it out of the way."""
        if pose is None:
            xyz, quat = self._park[name], (0.0, 0.0, 0.0, 1.0)
        else:
            xyz, quat = pose.xyz, pose.quat
        self._pb.resetBasePositionAndOrientation(self._uids[name], xyz, quat, physicsClientId=self._client)

    def set_object_relative(self, name: str, robot: str, hand: str, rel: Pose) -> None:
        """Move ``name`` to the end effector's pose times ``rel`` (an extension of the
        simulator protocol: a held object riding with the hand, without building Poses
        in a planner's inner loop)."""
        p, q = self._ee(robot, hand)
        xyz, quat = self._pb.multiplyTransforms(p, q, rel.xyz, rel.quat)
        self._pb.resetBasePositionAndOrientation(self._uids[name], xyz, quat, physicsClientId=self._client)

    def collisions(self, bodies: Sequence[str] | None = None, margin: float = 0.0,
                   ignore: frozenset[frozenset[str]] = frozenset(),
                   self_collisions: bool = True) -> list[tuple[str, str]]:
        """Named pairs closer than ``margin`` (touching or penetrating when 0), among pairs
        that involve at least one of ``bodies`` (robot names count for all their links;
        None: every pair). Self-collisions of a robot count, except the pairs its
        description allows and adjacent links. Pairs in ``ignore`` are skipped.

        Penetration comes from one ``performCollisionDetection`` (it reports contacts at
        distance <= 0 only). With ``margin > 0`` the pairs of the given bodies with every
        other body are also asked ``getClosestPoints(distance=margin)``; self pairs keep
        the contact test, because links of one arm sit millimetres apart by design.

        ``self_collisions=False`` (an extension of the simulator protocol) leaves out the
        pairs within one robot, for motions that cannot change them (a base move with
        the arm tucked): every pair is then a distance query and the whole-world
        ``performCollisionDetection`` (most of a check's cost) is skipped.
        """
        pb, cid = self._pb, self._client
        names = self._names
        sel = None if bodies is None else self._select(bodies)
        found: set[tuple[str, str]] = set()
        if self_collisions:
            pb.performCollisionDetection(physicsClientId=cid)
            confirmed: dict[tuple, bool] = {}
            for cp in pb.getContactPoints(physicsClientId=cid):
                if cp[8] > 0.0:
                    continue
                a, b = (cp[1], cp[3]), (cp[2], cp[4])
                if sel is not None and not (self._in(a, sel) or self._in(b, sel)):
                    continue
                # Bullet keeps a pair's persistent manifold after a reset moved one body
                # far away (the broadphase has not dropped the pair yet) and re-projects
                # its old points as a deep "penetration": object03 moved 0.4 m off box5
                # still reported -0.455 m. A fresh narrow-phase query on the reported
                # link pair tells a stale manifold from a real contact; only pairs that
                # would be reported pay for it.
                trial: set = set()
                self._keep(names[a], names[b], ignore, trial)
                if not trial or trial <= found:
                    continue
                key = (a, b)
                if key not in confirmed:
                    confirmed[key] = any(pt[8] <= 0.0 for pt in pb.getClosestPoints(
                        a[0], b[0], 0.0, linkIndexA=a[1], linkIndexB=b[1], physicsClientId=cid))
                if confirmed[key]:
                    found |= trial
        if margin > 0.0 or not self_collisions:
            uids = self._env_uids if sel is None else sorted({u for u, _ in sel[1]} | set(sel[0]))
            for pt, a, b in self._closest_points(uids, margin, sel):
                if pt[8] > 0.0 if margin == 0.0 else pt[8] >= margin:
                    continue
                self._keep(names[a], names[b], ignore, found)
        return sorted(found)

    def _closest_points(self, uids: Sequence[int], distance: float, sel):
        """``getClosestPoints`` within ``distance`` between each of ``uids`` and every body
        of another owner, each body pair asked once, as ``(point, (uid, link) a, (uid,
        link) b)``; with a selection ``sel``, only points on a selected body or link."""
        pb, cid = self._pb, self._client
        done: set[tuple[int, int]] = set()
        for ua in uids:
            owner = self._owner.get(ua)
            # getClosestPoints costs ~15 us per body pair even far apart: ask only the
            # bodies whose broadphase boxes come within the distance of this one's. A
            # body's box is read link by link (the TIAGo's 48 cost 0.15 ms), so when this
            # body has more links than the others together, each other body's box asks
            # the broadphase whether a link of this one comes near instead. Either way
            # every pair with a point within the distance is asked: such a point lies in
            # a link box of each.
            others = self._others(ua)
            if others is not None:
                near = [ub for ub in others if self._comes_near(ub, ua, distance)]
            else:
                lo, hi = self._aabb(ua)
                near = {u for u, _ in pb.getOverlappingObjects([v - distance for v in lo], [v + distance for v in hi],
                                                               physicsClientId=cid) or ()}
            for ub in sorted(near):
                if ub == ua or (owner is not None and self._owner.get(ub) == owner) or (ub, ua) in done:
                    continue
                done.add((ua, ub))
                for pt in pb.getClosestPoints(ua, ub, distance, physicsClientId=cid):
                    a, b = (pt[1], pt[3]), (pt[2], pt[4])
                    if sel is None or self._in(a, sel) or self._in(b, sel):
                        yield pt, a, b

    def _others(self, ua: int) -> tuple[int, ...] | None:
        """The bodies of other owners than ``ua``'s when ``ua`` has more links than
        they have together (then each of their boxes is read, not ``ua``'s), else None."""
        key = (ua, len(self._env_uids))
        if key not in self._fewer_links:
            owner = self._owner.get(ua)
            others = tuple(ub for ub in self._env_uids
                           if ub != ua and not (owner is not None and self._owner.get(ub) == owner))
            fewer = len(self._links[ua]) > sum(len(self._links[ub]) for ub in others)
            self._fewer_links[key] = others if fewer else None
        return self._fewer_links[key]

    def _comes_near(self, ub: int, ua: int, distance: float) -> bool:
        """Whether a link box of body ``ua`` comes within ``distance`` of body ``ub``'s box."""
        lo, hi = self._aabb(ub)
        return any(u == ua for u, _ in self._pb.getOverlappingObjects(
            [v - distance for v in lo], [v + distance for v in hi], physicsClientId=self._client) or ())

    def proximity(self, bodies: Sequence[str], horizon: float,
                  ignore: frozenset[frozenset[str]] = frozenset()) -> Proximity:
        """How near ``bodies`` come to every other body, up to ``horizon``, and the depth
        of every contact, self-contacts included (see the protocol).

        Distances to other bodies are ``getClosestPoints`` (signed: a penetration is a
        negative distance) between each selected body and the bodies whose broadphase
        boxes come within the horizon; a robot's own pairs are the contacts of
        :meth:`collisions`, measured by ``getClosestPoints`` on the link pair.
        """
        names = self._names
        sel = self._select(bodies)
        nearest: dict[tuple[str, str], float] = {}
        uids = sorted({u for u, _ in sel[1]} | set(sel[0]))
        for pt, a, b in self._closest_points(uids, horizon, sel):
            kept: set = set()
            self._keep(names[a], names[b], ignore, kept)
            for pair in kept:
                nearest[pair] = min(nearest.get(pair, math.inf), float(pt[8]))
        depths = {pair: -d for pair, d in nearest.items() if d <= 0.0}
        mine = {self._owner[u] for u in uids if u in self._owner}
        for a, b in self.collisions(bodies, 0.0, ignore):
            ra, rb = a.split("/", 1)[0], b.split("/", 1)[0]
            if ra == rb and ra in mine and (a, b) not in depths:
                depths[(a, b)] = self._self_depth(a, b)
        clear = {pair: d for pair, d in nearest.items() if d > 0.0}
        if depths:
            pair = max(depths, key=lambda p: (depths[p], p))
            return Proximity(0.0, pair, tuple((a, b, depths[(a, b)])
                                              for a, b in sorted(depths, key=lambda p: (-depths[p], p))))
        if not clear:
            return Proximity(float(horizon))
        pair = min(clear, key=lambda p: (clear[p], p))
        return Proximity(min(clear[pair], float(horizon)), pair)

    def _self_depth(self, a: str, b: str) -> float:
        """How far two links of one robot overlap (0 when they only touch)."""
        pb, cid = self._pb, self._client
        keys = {name: key for key, name in self._names.items() if name in (a, b)}
        (ua, la), (ub, lb) = keys[a], keys[b]
        points = pb.getClosestPoints(ua, ub, 0.0, linkIndexA=la, linkIndexB=lb, physicsClientId=cid)
        return max([0.0] + [-float(pt[8]) for pt in points])

    def bounding_boxes(self, bodies: Sequence[str]) -> list[Box]:
        """World axis-aligned boxes of the named bodies' links (``getAABB``, which
        includes Bullet's contact margin: loose, as the protocol allows)."""
        pb, cid = self._pb, self._client
        whole, links = self._select(bodies)
        out = []
        for uid in sorted(whole):
            out += [tuple(map(tuple, pb.getAABB(uid, link, physicsClientId=cid))) for link in self._links[uid]]
        out += [tuple(map(tuple, pb.getAABB(uid, link, physicsClientId=cid))) for uid, link in sorted(links)]
        return out

    def _aabb(self, uid: int):
        """Axis-aligned box around every link of a body."""
        get, cid = self._pb.getAABB, self._client
        links = self._links[uid]
        (x0, y0, z0), (x1, y1, z1) = get(uid, links[0], physicsClientId=cid)
        # A plain loop: min/max over generators cost more than the 13 getAABB calls.
        for link in links[1:]:
            (a0, b0, c0), (a1, b1, c1) = get(uid, link, physicsClientId=cid)
            if a0 < x0:
                x0 = a0
            if b0 < y0:
                y0 = b0
            if c0 < z0:
                z0 = c0
            if a1 > x1:
                x1 = a1
            if b1 > y1:
                y1 = b1
            if c1 > z1:
                z1 = c1
        return (x0, y0, z0), (x1, y1, z1)

    def _select(self, bodies: Sequence[str]):
        """(whole uids, (uid, link) pairs) named by ``bodies``."""
        whole: set[int] = set()
        links: set[tuple[int, int]] = set()
        for name in bodies:
            if name in self._robots:
                r = self._robots[name]
                whole.add(r.arm_uid)
                if r.box_uid is not None:
                    whole.add(r.box_uid)
            elif name in self._uids:
                whole.add(self._uids[name])
            else:
                hit = [k for k, v in self._names.items() if v == name]
                if not hit:
                    raise KeyError(f"no collision body named {name!r}")
                links.update(hit)
        return whole, links

    @staticmethod
    def _in(key: tuple[int, int], sel) -> bool:
        return key[0] in sel[0] or key in sel[1]

    def _keep(self, na: str, nb: str, ignore, found: set) -> None:
        if na == nb:
            return
        pair = frozenset((na, nb))
        if pair in ignore:
            return
        ra, rb = na.split("/", 1)[0], nb.split("/", 1)[0]
        if ra == rb and ra in self._robots and pair in self._robots[ra].allowed:
            return
        if self._ignored and (na in self._ignored or nb in self._ignored):
            return
        found.add((na, nb) if na < nb else (nb, na))

    # -- beyond the protocol: tests, pictures, benchmarks ----------------------------------
    def robot_names(self, robot: str) -> list[str]:
        """Names of the robot's collision bodies."""
        r = self._robots[robot]
        # Links with collision geometry only (an ignored link has none here).
        out = [r.link_names[link] for link in self._links[r.arm_uid]]
        if r.box_uid is not None:
            out.append(f"{robot}/{BASE_LINK}")
        return out

    def arm_config(self, robot: str, hand: str) -> tuple[float, ...]:
        """The hand's arm joints as they are now."""
        r = self._robots[robot]
        states = self._pb.getJointStates(r.arm_uid, r.arms[hand].joints, physicsClientId=self._client)
        return tuple(s[0] for s in states)

    def object_pose(self, name: str) -> Pose:
        """Where a movable object's centre is now."""
        p, q = self._pb.getBasePositionAndOrientation(self._uids[name], physicsClientId=self._client)
        return Pose(tuple(p), tuple(q))

    @property
    def pybullet(self):
        """The pybullet module (imported quietly), for tools that draw in this client."""
        return self._pb

    @property
    def client(self) -> int | None:
        """The PyBullet client id every call passes (None until :meth:`load`)."""
        return self._client

    def body_uids(self) -> dict[str, int]:
        """PyBullet body id of each scene body (plane, object, obstacle), by name."""
        return dict(self._uids)

    def robot_uids(self, robot: str) -> list[int]:
        """PyBullet body ids of a robot: its URDF's, then its base box's if it has one."""
        r = self._robots[robot]
        return [r.arm_uid] + ([r.box_uid] if r.box_uid is not None else [])

    def base_box_uid(self, robot: str) -> int | None:
        """PyBullet body id of a robot's base box; None when its URDF is its own base."""
        return self._robots[robot].box_uid

    def link_aabbs(self, robot: str) -> dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]]:
        """World axis-aligned box (low corner, high corner) of each URDF link of the robot
        that has collision geometry, by its collision name."""
        r = self._robots[robot]
        pb, cid = self._pb, self._client
        return {r.link_names[link]: tuple(map(tuple, pb.getAABB(r.arm_uid, link, physicsClientId=cid)))
                for link in self._links[r.arm_uid]}


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product (np.cross costs tens of microseconds per call)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _rotate(quats: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Each row of ``v`` rotated by the matching (x, y, z, w) quaternion row."""
    u, w = quats[:, :3], quats[:, 3:4]
    t = 2.0 * _cross(u, v)
    return v + w * t + _cross(u, t)


def _wrap_into(q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Each angle moved by whole turns to the value nearest zero inside its limits."""
    out = np.array(q, float)
    for i in range(len(out)):
        best = out[i]
        for k in (-2, -1, 1, 2):
            v = out[i] + 2 * math.pi * k
            if lo[i] <= v <= hi[i] and abs(v) < abs(best):
                best = v
        out[i] = best
    return out
