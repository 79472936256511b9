"""The simulator primitives (:mod:`skelcsp.backends.simulator`) on DART (dartpy).

Every body of the scene is a DART skeleton that exists only for kinematics and collision
checking: no :class:`dartpy.simulation.World` is stepped, so there is none at all.

* Planes are one skeleton each: a box top and four box legs, all collision shapes.
* Objects and obstacles are one box, cylinder or sphere each; a movable object is moved through
  its root joint's transform.
* A robot is one skeleton: a body ``"base"`` whose frame lies on the floor and carries the
  description's collision box (none when ``base.urdf_is_base``: the URDF's own base links
  collide), with the URDF's tree moved under it at ``base.mount`` (its root joint is
  fixed by the loader). The base pose is the base's root joint transform, so the whole
  robot follows it.
* A hand's ``tool_frame`` is composed onto its end-effector link in forward kinematics,
  and IK controls the tool point (see :meth:`DartSimulator._make_hand`).

Collision checking uses DART's FCL detector (the Bullet detector inside DART is about 60x
slower, see docs/backends.md). FCL treats meshes as triangle soups: they are *hollow*, unlike
PyBullet's convex hulls, so a body entirely inside a link mesh does not collide with it.
Boxes, cylinders and spheres are FCL primitives and solid.

Clearance margins are exact distance queries; inflated shapes only find the candidates:
each shape has a box proxy (its bounding box grown by half the margin), the proxies that
overlap name the pairs that may be closer than the margin, and FCL measures the distance
of each such pair. The margin applies between different bodies; a robot's own links are
checked for contact only (as in the PyBullet backend).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Sequence

import dartpy as dart
import numpy as np

from skelcsp.backends.robot_files import missing_meshes, resolve_urdf
from skelcsp.backends.protocol import Proximity
from skelcsp.backends.robot_model import BASE_LINK, LinkTree, allowed_self_collisions
from skelcsp.backends.scene_model import parking_spot, plane_boxes
from skelcsp.backends.simulator import Box, Simulator
from skelcsp.schemas.errors import did_you_mean
from skelcsp.schemas.geometry import Pose, quat_matrix, rotation_angle, wrap_angle
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Body, Plane, Scene

__all__ = ["DartSimulator"]

Config = tuple[float, ...]


# Forward-kinematics acceptance of an IK solution (the Simulator contract).
_POS_TOL = 1e-3
_ROT_TOL = 0.01
# DART's IK stops once the error is inside these per-axis bounds. The defaults (1e-6)
# make the gradient descent run its full iteration budget on slow tails; 0.1 mm and
# 1 mrad per axis stay well inside the 1 mm / 0.01 rad acceptance and halve the time.
_IK_LINEAR_BOUND = 1e-4
_IK_ANGULAR_BOUND = 1e-3
# DART's defaults weight the angular error 0.4 (against 1.0 for the linear one), clamp
# the task-space error to length 1 and each joint step to 0.2 rad. Equal weights, an
# error clamp of 0.5 and 0.4 rad steps solve more grasp-like targets and keep
# neighbouring back-offs on one IK branch (measured in docs/backends.md). Branch
# consistency matters: a pre-grasp and its grasp on different branches have no
# straight joint-space motion between them, and their path check then plans (or times out).
_IK_ANGULAR_WEIGHT = 1.0
_IK_ERROR_CLAMP = 0.5
_IK_STEP_CLAMP = 0.4
# Enough contact slots for every colliding pair of a cluttered scene (one per pair).
_MAX_CONTACTS = 4096
# Distinct margins whose proxies are kept (a planner uses one or two).
_MAX_PROXY_SETS = 4


# -- small helpers --------------------------------------------------------------------
def _iso(matrix: np.ndarray) -> "dart.math.Isometry3":
    t = dart.math.Isometry3()
    t.set_matrix(np.asarray(matrix, dtype=float))
    return t


def _pose_matrix(pose: Pose) -> np.ndarray:
    """``pose`` as a 4x4 matrix with an exactly orthonormal rotation (``quat_matrix``
    normalises the rounded quaternion). DART 6.20's
    ``Joint::setTransformFromParentBodyNode`` rejects a transform that is not quite a
    rotation (logging "Non-finite transform rejected ... Keeping existing transform")
    and the body silently stays where it was (docs/backends.md)."""
    m = np.eye(4)
    m[:3, :3] = quat_matrix(pose.quat)
    m[:3, 3] = pose.xyz
    return m


def _xyz_yaw(x: float, y: float, z: float, yaw: float = 0.0) -> np.ndarray:
    m = np.eye(4)
    c, s = math.cos(yaw), math.sin(yaw)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:3, 3] = (x, y, z)
    return m


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Send file descriptor 2 to /dev/null: DART's mesh loader prints hundreds of
    harmless warnings (assimp probing for .mtl files) from C++, past ``sys.stderr``."""
    try:
        sys.stderr.flush()
    except (AttributeError, ValueError):
        pass
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def _without_visuals(urdf: Path) -> str:
    """The URDF text without ``<visual>`` elements: nothing here renders, and the visual
    meshes are most of the parse time (docs/backends.md)."""
    tree = ET.parse(urdf)
    for link in tree.getroot().iter("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
    return ET.tostring(tree.getroot(), encoding="unicode")


# -- the model --------------------------------------------------------------------------
@dataclass
class _Unit:
    """One collision shape, with the name its pairs are reported under."""

    name: str
    owner: str            # robot or scene body (skeleton) it belongs to
    shape_node: object
    center: np.ndarray    # local bounding box, in the shape node's frame
    half: np.ndarray


@dataclass
class _Hand:
    dofs: list[int]
    limits: list[tuple[float, float]]
    bounded: list[bool]
    end_effector: object
    ik: object
    target: object
    tuck: tuple[float, ...]
    # The description's tool_frame (grasp frame in the end-effector link's frame) as a
    # 4x4 matrix, and the rotation that turns a grasp-frame target into the link's; None
    # when the link's frame is the grasp frame.
    tool: np.ndarray | None = None
    tool_rot_inv: np.ndarray | None = None


@dataclass
class _Robot:
    name: str
    skeleton: object
    base_joint: object
    hands: dict[str, _Hand] = field(default_factory=dict)
    links: dict[str, object] = field(default_factory=dict)


@dataclass
class _Proxies:
    """Margin proxies: per unit, a box around its local bounding box grown by half a
    margin on every side, on the same body so it moves along. Two proxies overlap
    whenever their shapes are closer than the margin (the midpoint of the closest points
    lies in both), so one FCL contact query over the proxies finds every candidate pair
    in C++; the candidates are then measured exactly."""

    group: object
    nodes: list                  # the proxy shape nodes, by unit index
    unit_of_frame: dict[int, int]  # id() of a proxy node -> unit index


class DartSimulator(Simulator):
    """The :class:`~skelcsp.backends.simulator.Simulator` primitives on dartpy.

    ``ik_iterations`` bounds the gradient steps of each IK solve (the number of
    restarts is a :meth:`solve_ik` argument).
    """

    name = "dart"
    single_descent_ik = True
    skips_self_collisions = True

    def __init__(self, *, ik_iterations: int = 150):
        if ik_iterations < 1:
            raise ValueError("ik_iterations must be positive")
        self._ik_iterations = ik_iterations
        self._reset()

    def _reset(self) -> None:
        self._detector = None
        self._everything = None
        self._filter = None
        self._option = None
        self._robots: dict[str, _Robot] = {}
        self._objects: dict[str, object] = {}       # movable object -> root joint
        self._parking: dict[str, np.ndarray] = {}   # movable object -> its parking pose
        self._bodies: dict[str, object] = {}        # every scene body -> skeleton
        self._units: list[_Unit] = []
        self._unit_of_frame: dict[int, int] = {}   # id() of a shape node -> unit index
        self._units_of: dict[str, list[int]] = {}   # a queryable name -> its units
        self._selections: dict[frozenset[str], list[bool]] = {}
        self._pair_groups: dict[tuple[int, int], object] = {}
        self._owner_units: dict[str, list[int]] = {}
        self._proxies: dict[float, _Proxies] = {}   # margin -> proxies, oldest first
        self._proxy_filter = None
        self._proxy_option = None
        self._proxy_count = 0

    # -- building ---------------------------------------------------------------------
    def load(self, scene: Scene, robots: dict[str, RobotDescription]) -> None:
        """Build the scene: planes (top and legs as boxes), objects, obstacles, robots
        at their initial poses with arms tucked and grippers open."""
        self.close()
        self._detector = dart.collision.FCLCollisionDetector()
        self._filter = dart.collision.BodyNodeCollisionFilter()
        # enableContact must stay True: with it False, DART 6.20's FCL post-processing
        # adds contacts with null objects and box-box pairs go missing or wrong
        # (dartsim/dart#3114); measured here: two overlapping boxes reported free.
        self._option = dart.collision.CollisionOption(True, _MAX_CONTACTS, self._filter)
        self._option.maxNumContactsPerPair = 1

        for name, plane in scene.planes.items():
            self._add_plane(name, plane)
        for name, body in scene.obstacles.items():
            self._add_body(name, body, scene)
        for i, (name, body) in enumerate(scene.objects.items()):
            self._objects[name] = self._add_body(name, body, scene).getRootJoint()
            self._parking[name] = _xyz_yaw(*parking_spot(i))
        for name, placed in scene.robots.items():
            if name not in robots:
                raise KeyError(f"no robot description for {name!r}")
            self._add_robot(name, robots[name])
            self.set_base(name, Pose.from_xy_yaw(*placed.base))

        self._everything = self._detector.createCollisionGroup()
        for unit in self._units:
            self._everything.addShapeFrame(unit.shape_node)
        for i, unit in enumerate(self._units):
            self._owner_units.setdefault(unit.owner, []).append(i)
        # Margin proxies of one robot never pair up: the margin is a clearance between
        # bodies, and links of one arm sit millimetres apart by design. The same filter
        # serves contact queries without self-collisions.
        self._proxy_filter = dart.collision.BodyNodeCollisionFilter()
        for robot in self._robots.values():
            links = list(robot.links.values())
            for i, a in enumerate(links):
                for b in links[i + 1:]:
                    self._proxy_filter.addBodyNodePairToBlackList(a, b)
        self._proxy_option = dart.collision.CollisionOption(True, _MAX_CONTACTS, self._proxy_filter)
        self._proxy_option.maxNumContactsPerPair = 1

    def _add_unit(self, name: str, owner: str, shape_node) -> None:
        index = len(self._units)
        # Contacts are mapped back to units by the identity of the shape node object:
        # pybind11 hands out the registered wrapper of a C++ object while it is alive
        # (these are kept alive in self._units), and ShapeNode.getName() costs ~10 us a
        # call against ~0.4 us for getShapeFrame(). Names stay unique for readability.
        shape_node.setName(f"skelcsp#{index}")
        box = shape_node.getShape().getBoundingBox()
        lo, hi = np.asarray(box.getMin(), float), np.asarray(box.getMax(), float)
        self._units.append(_Unit(name, owner, shape_node, (lo + hi) / 2, (hi - lo) / 2))
        self._unit_of_frame[id(shape_node)] = index
        self._units_of.setdefault(name, []).append(index)
        if name != owner:
            self._units_of.setdefault(owner, []).append(index)

    def _fixed_skeleton(self, name: str, pose: np.ndarray):
        if name in self._bodies or name in self._robots:
            raise ValueError(f"two scene bodies are named {name!r}")
        skeleton = dart.dynamics.Skeleton(name)
        joint, body = skeleton.createWeldJointAndBodyNodePair()
        body.setName(name)
        joint.setTransformFromParentBodyNode(_iso(pose))
        self._bodies[name] = skeleton
        return skeleton, body

    def _add_shape(self, owner: str, body, shape, offset: np.ndarray) -> None:
        node = body.createShapeNode(shape)
        node.createCollisionAspect()
        node.setRelativeTransform(_iso(offset))
        self._add_unit(owner, owner, node)

    def _add_plane(self, name: str, plane: Plane) -> None:
        _, body = self._fixed_skeleton(name, _xyz_yaw(*plane.center, 0.0, plane.yaw))
        for size, centre in plane_boxes(plane):
            self._add_shape(name, body, dart.dynamics.BoxShape(np.array(size, float)), _xyz_yaw(*centre))

    def _add_body(self, name: str, body: Body, scene: Scene):
        x, y, z = scene.body_center(name)
        skeleton, node = self._fixed_skeleton(name, _xyz_yaw(x, y, z, body.yaw))
        if body.shape == "box":
            shape = dart.dynamics.BoxShape(np.array(body.size, float))
        elif body.shape == "sphere":
            shape = dart.dynamics.SphereShape(body.size[0] / 2)
        else:
            shape = dart.dynamics.CylinderShape(body.size[0] / 2, body.size[1])
        self._add_shape(name, node, shape, np.eye(4))
        return skeleton

    def _add_robot(self, name: str, desc: RobotDescription) -> None:
        if name in self._bodies or name in self._robots:
            raise ValueError(f"two scene bodies are named {name!r}")
        urdf, package_dirs = resolve_urdf(desc.urdf, desc.source)
        text = _without_visuals(urdf)
        tree = LinkTree.from_urdf(urdf)
        collision_counts = tree.collisions
        if BASE_LINK in collision_counts:
            raise ValueError(f"{urdf} has a link named {BASE_LINK!r}, the name of the base box")
        loader = dart.utils.DartLoader()
        for package, folder in package_dirs.items():
            loader.addPackageDirectory(package, str(folder))
        options = dart.utils.DartLoader.Options()
        options.mDefaultRootJointType = dart.utils.DartLoader.RootJointType.FIXED
        loader.setOptions(options)
        with _quiet_stderr():
            model = loader.parseSkeletonString(text, dart.common.Uri.createFromPath(str(urdf)))
        if model is None:
            # The parser's reasons went to the silenced stderr; a missing mesh is the
            # usual one, and can be named.
            lost = missing_meshes(urdf, package_dirs)
            if lost:
                raise FileNotFoundError(
                    f"{urdf}: collision mesh {lost[0][1]} of link {lost[0][0]!r} not found"
                    f"{f' (+{len(lost) - 1} more)' if len(lost) > 1 else ''}; package folders: "
                    f"{', '.join(f'{k}={v}' for k, v in package_dirs.items()) or 'none'}")
            raise ValueError(f"DART could not parse {urdf}")

        skeleton = dart.dynamics.Skeleton(name)
        base_joint, base = skeleton.createWeldJointAndBodyNodePair()
        base.setName(BASE_LINK)
        if not desc.base.urdf_is_base:
            node = base.createShapeNode(dart.dynamics.BoxShape(np.array(desc.base.size, float)))
            node.createCollisionAspect()
            node.setRelativeTranslation(np.array([0.0, 0.0, desc.base.size[2] / 2]))
        root = model.getRootBodyNode()
        root_joint = root.getParentJoint()
        if not root.moveTo(base):
            raise ValueError(f"could not mount {urdf} on the base")
        root_joint.setTransformFromParentBodyNode(_iso(_xyz_yaw(*desc.base.mount, desc.base.mount_yaw)))

        robot = _Robot(name, skeleton, base_joint)
        allowed = allowed_self_collisions(desc, tree)
        for i in range(skeleton.getNumBodyNodes()):
            body = skeleton.getBodyNode(i)
            robot.links[body.getName()] = body
            if body.getName() in desc.ignore_links:
                # Out of every collision group: its shapes are never registered as units.
                for shape in body.getShapeNodes():
                    if shape.hasCollisionAspect():
                        shape.removeCollisionAspect()
                continue
            shapes = [s for s in body.getShapeNodes() if s.hasCollisionAspect()]
            expected = collision_counts.get(body.getName(), 0)
            if len(shapes) < expected:
                # A mesh that failed to load leaves a link without collision geometry:
                # say so rather than check collisions against nothing.
                raise FileNotFoundError(
                    f"{urdf}: link {body.getName()!r} has {expected} collision elements but "
                    f"{len(shapes)} loaded (a mesh or package:// folder is missing; known "
                    f"packages: {', '.join(f'{k}={v}' for k, v in package_dirs.items()) or 'none'})")
            for shape in shapes:
                self._add_unit(f"{name}/{body.getName()}", name, shape)

        skeleton.enableSelfCollisionCheck()
        # DART's own adjacency check knows only parent links; the pairs to skip come from
        # robot_model (the same in every engine) and are blacklisted.
        skeleton.disableAdjacentBodyCheck()
        for a, b in map(tuple, allowed):
            if a in robot.links and b in robot.links:
                self._filter.addBodyNodePairToBlackList(robot.links[a], robot.links[b])

        for joint, value in desc.fixed_joints.items():
            self._joint_dof(skeleton, joint, urdf).setPosition(float(value))
        for hand_name, hand in desc.hands.items():
            fingers = [self._joint_dof(skeleton, j, urdf).getIndexInSkeleton() for j in hand.finger_joints]
            if fingers:
                if len(hand.finger_open) != len(fingers):
                    raise ValueError(f"hand {hand_name!r}: {len(fingers)} finger joints but "
                                     f"{len(hand.finger_open)} finger_open values")
                skeleton.setPositions(fingers, list(hand.finger_open))
            robot.hands[hand_name] = self._make_hand(robot, hand_name, hand, urdf)
            self._set_arm(robot, hand_name, hand.tuck)
        self._robots[name] = robot

    @staticmethod
    def _link(robot: _Robot, link: str):
        if link not in robot.links:
            raise KeyError(f"robot {robot.name!r} has no link {link!r}: {did_you_mean(link, robot.links)}")
        return robot.links[link]

    @staticmethod
    def _joint_dof(skeleton, joint_name: str, urdf: Path):
        joint = skeleton.getJoint(joint_name)
        if joint is None or joint.getNumDofs() != 1:
            names = [skeleton.getJoint(i).getName() for i in range(skeleton.getNumJoints())
                     if skeleton.getJoint(i).getNumDofs() == 1]
            raise KeyError(f"{urdf} has no one-DoF joint {joint_name!r}: {did_you_mean(joint_name, names)}")
        return skeleton.getDof(joint.getIndexInSkeleton(0))

    def _make_hand(self, robot: _Robot, hand_name: str, hand, urdf: Path) -> _Hand:
        skeleton = robot.skeleton
        dofs_ = [self._joint_dof(skeleton, j, urdf) for j in hand.arm_joints]
        if len(hand.tuck) != len(dofs_):
            raise ValueError(f"hand {hand_name!r}: {len(dofs_)} arm joints but {len(hand.tuck)} tuck values")
        limits, bounded = [], []
        for dof in dofs_:
            lo, hi = dof.getPositionLowerLimit(), dof.getPositionUpperLimit()
            finite = math.isfinite(lo) and math.isfinite(hi) and lo < hi
            # A continuous joint has no limits: it is sampled and reported on one turn.
            limits.append((lo, hi) if finite else (-math.pi, math.pi))
            bounded.append(finite)
        end_effector = self._link(robot, hand.end_effector)
        ik = end_effector.getIK(True)
        target = dart.dynamics.SimpleFrame(dart.dynamics.Frame.World(), f"{robot.name}/{hand_name}/target")
        ik.setTarget(target)
        ik.useChain()
        # useChain() alone leaves getDofs() empty in dartpy 6.20 until the module is
        # used; setDofs() states the arm explicitly and keeps torso, other arms and
        # fingers still.
        dofs = [d.getIndexInSkeleton() for d in dofs_]
        ik.setDofs(dofs)
        error = ik.getErrorMethod()
        error.setLinearBounds(np.full(3, -_IK_LINEAR_BOUND), np.full(3, _IK_LINEAR_BOUND))
        error.setAngularBounds(np.full(3, -_IK_ANGULAR_BOUND), np.full(3, _IK_ANGULAR_BOUND))
        error.setAngularErrorWeights(np.full(3, _IK_ANGULAR_WEIGHT))
        error.setErrorLengthClamp(_IK_ERROR_CLAMP)
        ik.getGradientMethod().setComponentWiseClamp(_IK_STEP_CLAMP)
        solver = ik.getSolver()
        # One attempt per solve: DART's own restarts draw from its process-global random
        # generator, which would make answers depend on what was asked before. Restarts
        # are ours, seeded from the caller's rng.
        solver.setMaxAttempts(1)
        solver.setNumMaxIterations(self._ik_iterations)
        made = _Hand(dofs, limits, bounded, end_effector, ik, target, tuple(hand.tuck))
        if hand.tool_frame is not None:
            # DART's IK controls the link's frame moved by a translation (setOffset): the
            # tool's origin is reached when the target's rotation is turned back by the
            # tool's rotation (solve_ik does that), and its error is measured at the tool
            # point, where the acceptance tolerance applies.
            made.tool = np.asarray(hand.tool_frame.matrix(), dtype=float)
            made.tool_rot_inv = made.tool[:3, :3].T
            ik.setOffset(np.asarray(made.tool[:3, 3], dtype=float))
        return made

    @staticmethod
    def _ee_matrix(h: _Hand) -> np.ndarray:
        m = h.end_effector.getWorldTransform().matrix()
        return m if h.tool is None else m @ h.tool

    def close(self) -> None:
        """Free the engine. Idempotent."""
        if self._everything is not None:
            self._everything.removeAllShapeFrames()
        for group in self._pair_groups.values():
            group.removeAllShapeFrames()
        for proxies in self._proxies.values():
            proxies.group.removeAllShapeFrames()
        self._reset()

    # -- robot state --------------------------------------------------------------------
    def _robot(self, robot: str) -> _Robot:
        if robot not in self._robots:
            raise KeyError(f"unknown robot {robot!r}: {did_you_mean(robot, self._robots)}")
        return self._robots[robot]

    def _hand(self, robot: str, hand: str) -> tuple[_Robot, _Hand]:
        r = self._robot(robot)
        if hand not in r.hands:
            raise KeyError(f"robot {robot!r} has no hand {hand!r}: {did_you_mean(hand, r.hands)}")
        return r, r.hands[hand]

    def set_base(self, robot: str, base: Pose) -> None:
        """Put the robot's base frame (on the floor) at ``base``."""
        r = self._robot(robot)
        r.base_joint.setTransformFromParentBodyNode(_iso(_pose_matrix(base)))

    def _set_arm(self, robot: _Robot, hand: str, q: Sequence[float]) -> None:
        h = robot.hands[hand]
        if len(q) != len(h.dofs):
            raise ValueError(f"hand {hand!r} has {len(h.dofs)} arm joints, got {len(q)} values")
        robot.skeleton.setPositions(h.dofs, np.asarray(q, dtype=float))

    def set_arm(self, robot: str, hand: str, q: Sequence[float]) -> None:
        """Set the hand's arm joints (in the description's order)."""
        r, _ = self._hand(robot, hand)
        self._set_arm(r, hand, q)

    def arm_config(self, robot: str, hand: str) -> Config:
        """The hand's arm joints as they are now."""
        r, h = self._hand(robot, hand)
        return tuple(float(v) for v in r.skeleton.getPositions(h.dofs))

    def arm_limits(self, robot: str, hand: str) -> list[tuple[float, float]]:
        """Joint limits of the hand's arm joints; a continuous joint reports [-pi, pi]."""
        return list(self._hand(robot, hand)[1].limits)

    def end_effector(self, robot: str, hand: str) -> Pose:
        """World pose of the hand's end-effector frame (forward kinematics)."""
        return Pose.from_matrix(self._ee_matrix(self._hand(robot, hand)[1]))

    def end_effector_rotation(self, robot: str, hand: str) -> np.ndarray:
        """World rotation of the hand's end-effector frame, from DART's transform."""
        return self._ee_matrix(self._hand(robot, hand)[1])[:3, :3]

    def solve_ik(self, robot: str, hand: str, target: Pose, rng, restarts: int = 10,
                 tolerance: tuple[float, float] = (_POS_TOL, _ROT_TOL)) -> Config | None:
        """An arm configuration putting the end effector at ``target`` (world) with the
        base where it is now, moving only the hand's arm joints, within joint limits,
        verified by forward kinematics to ``tolerance`` (1 mm, 0.01 rad); None if none
        is found.

        DART's IK module (gradient descent on the end-effector error, joint limits as
        bounds) runs from the arm's current configuration first, then from the middle of
        the joint limits, then from configurations drawn from ``rng`` (a
        ``random.Random``), ``1 + restarts`` solves in all. The answer depends only on
        the target, the base, the arm's configuration before the call and the rng's
        state. Leaves the arm at the solution, or where it was when there is none.
        """
        r, h = self._hand(robot, hand)
        goal = _pose_matrix(target)
        if h.tool is None:
            h.target.setTransform(_iso(goal))
        else:
            link_goal = goal.copy()
            link_goal[:3, :3] = goal[:3, :3] @ h.tool_rot_inv
            h.target.setTransform(_iso(link_goal))
        start = r.skeleton.getPositions(h.dofs)
        middle = [(lo + hi) / 2 for lo, hi in h.limits]
        for attempt in range(1 + max(0, restarts)):
            if attempt == 0:
                seed = np.clip(start, [lo for lo, _ in h.limits], [hi for _, hi in h.limits])
            elif attempt == 1:
                seed = middle
            else:
                seed = [rng.uniform(lo, hi) for lo, hi in h.limits]
            r.skeleton.setPositions(h.dofs, np.asarray(seed, dtype=float))
            h.ik.solveAndApply(True)
            q = r.skeleton.getPositions(h.dofs)
            if not all(math.isfinite(v) for v in q):
                continue
            wrapped = [v if bounded else wrap_angle(v)
                       for v, bounded in zip(q, h.bounded)]
            if not all(lo - 1e-9 <= v <= hi + 1e-9 for v, (lo, hi), bounded
                       in zip(wrapped, h.limits, h.bounded) if bounded):
                continue
            r.skeleton.setPositions(h.dofs, np.asarray(wrapped, dtype=float))
            reached = self._ee_matrix(h)
            if (np.linalg.norm(reached[:3, 3] - goal[:3, 3]) <= tolerance[0]
                    and rotation_angle(reached[:3, :3].T @ goal[:3, :3]) <= tolerance[1]):
                return tuple(float(v) for v in wrapped)
        r.skeleton.setPositions(h.dofs, start)
        return None

    # -- world state ----------------------------------------------------------------------
    def set_object_pose(self, name: str, pose: Pose | None) -> None:
        """Move a movable object (its centre) to ``pose``; None parks it out of the way
        (far below the floor, apart from the other parked objects)."""
        if name not in self._objects:
            raise KeyError(f"unknown movable object {name!r}: {did_you_mean(name, self._objects)}")
        matrix = self._parking[name] if pose is None else _pose_matrix(pose)
        self._objects[name].setTransformFromParentBodyNode(_iso(matrix))

    def set_object_relative(self, name: str, robot: str, hand: str, rel: Pose) -> None:
        """Move a movable object to the end effector's pose times ``rel`` (an extension
        of the simulator protocol: a held object riding with the hand, without building
        Poses in a planner's inner loop)."""
        if name not in self._objects:
            raise KeyError(f"unknown movable object {name!r}: {did_you_mean(name, self._objects)}")
        ee = self._ee_matrix(self._hand(robot, hand)[1])
        self._objects[name].setTransformFromParentBodyNode(_iso(ee @ _pose_matrix(rel)))

    def object_pose(self, name: str) -> Pose:
        """Where a movable object's centre is now."""
        if name not in self._objects:
            raise KeyError(f"unknown movable object {name!r}: {did_you_mean(name, self._objects)}")
        return Pose.from_matrix(self._objects[name].getTransformFromParentBodyNode().matrix())

    def names(self) -> list[str]:
        """Every name a collision pair may carry."""
        return sorted({u.name for u in self._units})

    def robot_names(self, robot: str) -> list[str]:
        """Names of the robot's collision bodies (``"<robot>/<link>"``)."""
        self._robot(robot)
        return sorted({self._units[i].name for i in self._owner_units.get(robot, ())})

    def bounding_boxes(self, bodies: Sequence[str]) -> list[Box]:
        """World axis-aligned boxes of the named bodies' collision shapes: each shape's
        local bounding box, turned into the world."""
        members = self._selection(bodies)
        out = []
        for unit, member in zip(self._units, members):
            if not member:
                continue
            m = unit.shape_node.getWorldTransform().matrix()
            extent = np.abs(m[:3, :3]) @ unit.half
            centre = m[:3, :3] @ unit.center + m[:3, 3]
            out.append((tuple(centre - extent), tuple(centre + extent)))
        return out

    # -- collisions ------------------------------------------------------------------------
    def _selection(self, bodies: Sequence[str]) -> list[bool]:
        """Unit index -> whether ``bodies`` names it (cached per set of names)."""
        key = frozenset(bodies)
        members = self._selections.get(key)
        if members is None:
            members = [False] * len(self._units)
            for name in key:
                if name not in self._units_of:
                    raise KeyError(f"no collision body {name!r}: {did_you_mean(name, self._units_of)}")
                for i in self._units_of[name]:
                    members[i] = True
            self._selections[key] = members
        return members

    def _margin_proxies(self, margin: float) -> _Proxies:
        proxies = self._proxies.get(margin)
        if proxies is not None:
            return proxies
        if len(self._proxies) >= _MAX_PROXY_SETS:
            # ShapeNodes cannot be deleted one by one in dartpy (only all of a body's at
            # once): the oldest set is taken out of collision checking and left inert.
            old = self._proxies.pop(next(iter(self._proxies)))
            old.group.removeAllShapeFrames()
            for node in old.nodes:
                node.removeCollisionAspect()
        self._proxy_count += 1
        group = self._detector.createCollisionGroup()
        nodes, unit_of_frame = [], {}
        for i, unit in enumerate(self._units):
            body = unit.shape_node.getBodyNodePtr()
            node = body.createShapeNode(dart.dynamics.BoxShape(2 * unit.half + margin))
            node.createCollisionAspect()
            offset = unit.shape_node.getRelativeTransform().matrix() @ _xyz_yaw(*unit.center)
            node.setRelativeTransform(_iso(offset))
            node.setName(f"skelcsp-margin{self._proxy_count}#{i}")
            unit_of_frame[id(node)] = i
            group.addShapeFrame(node)
            nodes.append(node)
        proxies = _Proxies(group, nodes, unit_of_frame)
        self._proxies[margin] = proxies
        return proxies

    def _distance(self, i: int, j: int) -> float:
        # CollisionGroup.distance measures every pair inside one group, and dartpy binds
        # no distance filter (DistanceOption.distanceFilter is an unregistered type), so
        # a pair is measured in a group holding just its two shapes.
        key = (i, j) if i < j else (j, i)
        group = self._pair_groups.get(key)
        if group is None:
            group = self._detector.createCollisionGroup()
            group.addShapeFrame(self._units[key[0]].shape_node)
            group.addShapeFrame(self._units[key[1]].shape_node)
            self._pair_groups[key] = group
        return group.distance(dart.collision.DistanceOption(False, 0.0), None)

    def proximity(self, bodies: Sequence[str], horizon: float,
                  ignore: frozenset[frozenset[str]] = frozenset()) -> Proximity:
        """How near ``bodies`` come to every other body, up to ``horizon``, and the depth
        of every contact, self-contacts included (see the protocol).

        Contacts and their penetration depths come from the whole-scene FCL query of
        :meth:`collisions`; the clearance from FCL distances of the pairs of different
        bodies whose margin proxies overlap at the horizon.
        """
        if horizon <= 0:
            raise ValueError("horizon must be positive")
        if self._everything is None:
            raise RuntimeError("load() a scene first")
        members = self._selection(bodies)
        result = dart.collision.CollisionResult()
        self._everything.collide(self._option, result)
        units = self._unit_of_frame
        depths: dict[tuple[str, str], float] = {}
        for contact in result.getContacts():
            i = units[id(contact.collisionObject1.getShapeFrame())]
            j = units[id(contact.collisionObject2.getShapeFrame())]
            pair = tuple(sorted((self._units[i].name, self._units[j].name)))
            if (members[i] or members[j]) and frozenset(pair) not in ignore:
                depths[pair] = max(depths.get(pair, 0.0), abs(float(contact.penetrationDepth)))
        if depths:
            order = sorted(depths, key=lambda p: (-depths[p], p))
            return Proximity(0.0, order[0], tuple((a, b, depths[(a, b)]) for a, b in order))
        proxies = self._margin_proxies(float(horizon))
        result = dart.collision.CollisionResult()
        proxies.group.collide(self._proxy_option, result)
        best, nearest = float(horizon), None
        for contact in result.getContacts():
            i = proxies.unit_of_frame[id(contact.collisionObject1.getShapeFrame())]
            j = proxies.unit_of_frame[id(contact.collisionObject2.getShapeFrame())]
            a, b = self._units[i], self._units[j]
            pair = tuple(sorted((a.name, b.name)))
            if not (members[i] or members[j]) or a.owner == b.owner or frozenset(pair) in ignore:
                continue
            d = float(self._distance(i, j))
            if d < best or (d == best and nearest is not None and pair < nearest):
                best, nearest = d, pair
        return Proximity(max(best, 0.0), nearest)

    def collisions(self, bodies: Sequence[str] | None = None, margin: float = 0.0,
                   ignore: frozenset[frozenset[str]] = frozenset(),
                   self_collisions: bool = True) -> list[tuple[str, str]]:
        """Named pairs closer than ``margin`` (touching or penetrating when 0), among
        pairs that involve at least one of ``bodies`` (robot names count for all their
        links; None: every pair). Self-collisions of a robot count, except the pairs its
        description allows and adjacent links. Pairs in ``ignore`` are skipped.

        Contacts come from one FCL query over the whole scene (cheaper than a query of
        the named bodies against the rest: that updates two broad-phase structures).
        With a ``margin``, a second FCL query over the margin proxies (:class:`_Proxies`)
        finds the pairs of two different bodies (robot and scene, two scene bodies, two
        robots) that may be closer than it, and FCL's distance decides each. A robot's
        own links are checked for contact only, whatever the margin: the margin is a
        clearance against the world, and FCL's mesh-mesh distance costs 0.1-0.9 ms a
        pair (Panda links), which would make one margin check cost ~2.5 ms instead of
        ~0.15 ms. Each pair is listed once as ``(a, b)`` with ``a < b``, in sorted order.

        ``self_collisions=False`` (an extension of the simulator protocol) leaves out the
        pairs within one robot, for motions that cannot change them (a base move with the
        arm tucked); FCL then skips their narrow phase altogether.
        """
        if margin < 0:
            raise ValueError("margin must not be negative")
        if self._everything is None:
            raise RuntimeError("load() a scene first")
        members = None if bodies is None else self._selection(bodies)
        result = dart.collision.CollisionResult()
        self._everything.collide(self._option if self_collisions else self._proxy_option, result)
        found: set[frozenset[str]] = set()
        units = self._unit_of_frame
        for contact in result.getContacts():
            i = units[id(contact.collisionObject1.getShapeFrame())]
            j = units[id(contact.collisionObject2.getShapeFrame())]
            if members is None or members[i] or members[j]:
                found.add(frozenset((self._units[i].name, self._units[j].name)))
        if margin > 0:
            proxies = self._margin_proxies(float(margin))
            result = dart.collision.CollisionResult()
            proxies.group.collide(self._proxy_option, result)
            units = proxies.unit_of_frame
            for contact in result.getContacts():
                i = units[id(contact.collisionObject1.getShapeFrame())]
                j = units[id(contact.collisionObject2.getShapeFrame())]
                if members is not None and not (members[i] or members[j]):
                    continue
                a, b = self._units[i], self._units[j]
                pair = frozenset((a.name, b.name))
                if a.owner != b.owner and pair not in found and pair not in ignore \
                        and self._distance(i, j) < margin:
                    found.add(pair)
        return sorted(tuple(sorted(pair)) for pair in found if pair not in ignore)
