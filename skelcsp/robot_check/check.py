"""Validate a robot plugin the way its developer fixes it (``skelcsp robot-check NAME``).

NAME is a registered robot plugin (``skelcsp robots``) or a robot description YAML file,
so a description can be checked before its entry point exists. Two stages:

1. **The description against its URDF** (no simulator): the URDF and SRDF are found;
   every joint and link the description names exists (with the closest name suggested);
   arm joints move, lie on the chain from the root to the end effector and belong to one
   hand only; tuck, IK seeds, open fingers and fixed joints are inside the joint limits;
   every collision mesh file exists.
2. **Each backend** (``--backend pybullet|dart|all``): the URDF loads; the tucked robot
   touches nothing (itself, its base box), also while each hand holds a small box; the
   end-effector frame approaches along z (the wrist lies behind the grasp point); IK
   reaches grasp poses in front of the base (a grid of horizontal side grasps, the
   orientation the samplers use), with the hand's reach summarised per height.

Every problem is one line naming the hand, joint or link to fix.
"""

from __future__ import annotations

import os
import statistics
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from skelcsp.schemas.errors import InputError, PluginError, did_you_mean

if TYPE_CHECKING:   # annotations only: the functions that compute import numpy themselves
    import numpy as np

__all__ = ["check_robot", "Report"]

# IK targets: side grasps (approach +x of the base, thumb/x axis up) on a grid in front
# of the base, at the heights tabletop manipulation uses.
_TARGET_HEIGHTS = (0.5, 0.7, 0.9, 1.1)
_TARGET_LATERAL = (-0.2, 0.0, 0.2)
_TARGET_DEPTHS = 8          # 0.1 m apart, from 5 cm before the base's front edge on
_PROBE = "robot-check-box"  # the object a tucked hand is made to hold


@dataclass
class Report:
    """What a check found: problems (the plugin needs fixing) and notes (facts)."""

    robot: str
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def problem(self, text: str) -> None:
        self.problems.append(text)

    def note(self, text: str) -> None:
        self.notes.append(text)


# -- loading the description ------------------------------------------------------------
def _load(name: str, report: Report):
    from skelcsp.plugins import available, load_robot
    from skelcsp.schemas.robot import RobotDescription

    path = Path(name)
    if name.endswith((".yaml", ".yml")) or (os.path.isfile(path) and name not in available("skelcsp.robots")):
        try:
            return RobotDescription.from_yaml(path), f"file {path}"
        except InputError as exc:
            for p in exc.problems:
                report.problem(str(p))
            return None, None
    try:
        desc = load_robot(name)
    except PluginError as exc:
        report.problem(str(exc))
        return None, None
    info = available("skelcsp.robots")[name]
    return desc, f"plugin {name} ({info.target} from {info.distribution})"


# -- stage 1: the description against its URDF ------------------------------------------
@dataclass
class _Urdf:
    links: dict[str, ET.Element]
    joints: dict[str, ET.Element]
    parent_joint: dict[str, str]    # child link -> joint

    def limits(self, joint: str) -> tuple[float, float] | None:
        j = self.joints[joint]
        if j.get("type") == "continuous":
            return None
        lim = j.find("limit")
        if lim is None or lim.get("lower") is None or lim.get("upper") is None:
            return None
        return float(lim.get("lower")), float(lim.get("upper"))

    def chain(self, link: str) -> list[str]:
        """Joints from the root down to ``link``."""
        out = []
        while link in self.parent_joint:
            joint = self.parent_joint[link]
            out.append(joint)
            link = self.joints[joint].find("parent").get("link")
        return out[::-1]


def _origin(element) -> np.ndarray:
    import numpy as np

    from skelcsp.schemas.robot import ToolFrame

    o = element.find("origin")
    if o is None:
        return np.eye(4)
    xyz = tuple(float(v) for v in (o.get("xyz") or "0 0 0").split())
    rpy = tuple(float(v) for v in (o.get("rpy") or "0 0 0").split())
    return np.asarray(ToolFrame(xyz=xyz, rpy=rpy).matrix())


def _joint_motion(joint, value: float) -> np.ndarray:
    import numpy as np

    from skelcsp.schemas.geometry import Pose

    m = np.eye(4)
    kind = joint.get("type")
    axis_el = joint.find("axis")
    axis = np.array([float(v) for v in (axis_el.get("xyz") if axis_el is not None else "1 0 0").split()])
    if kind in ("revolute", "continuous") and value:
        m = Pose.from_axis_angle(axis, value).matrix()
    elif kind == "prismatic" and value:
        m[:3, 3] = axis / np.linalg.norm(axis) * value
    return m


def _wrist_in_grasp_frame(urdf: _Urdf, hand, values: dict[str, float]):
    """Where the wrist (the child link of the hand's last arm joint along the chain)
    lies in the grasp frame (end-effector link times tool_frame), from the URDF's joint
    origins; None when the end effector is not below an arm joint."""
    import numpy as np

    chain = urdf.chain(hand.end_effector)
    arm = [j for j in chain if j in hand.arm_joints]
    if not arm:
        return None
    m = np.eye(4)
    for joint in chain[chain.index(arm[-1]) + 1:]:
        j = urdf.joints[joint]
        m = m @ _origin(j) @ _joint_motion(j, values.get(joint, 0.0))
    if hand.tool_frame is not None:
        m = m @ np.asarray(hand.tool_frame.matrix())
    return np.linalg.inv(m)[:3, 3]


def _parse_urdf(path: Path) -> _Urdf:
    root = ET.parse(path).getroot()
    links = {e.get("name"): e for e in root.findall("link")}
    joints = {e.get("name"): e for e in root.findall("joint")}
    parent_joint = {j.find("child").get("link"): name for name, j in joints.items()}
    return _Urdf(links, joints, parent_joint)


def _check_description(desc, report: Report, out) -> _Urdf | None:
    from skelcsp.backends.robot_files import allowed_pairs, missing_meshes, resolve_urdf

    try:
        path, dirs = resolve_urdf(desc.urdf, desc.source)
    except (FileNotFoundError, OSError) as exc:
        report.problem(f"urdf: {exc}")
        return None
    try:
        urdf = _parse_urdf(path)
    except ET.ParseError as exc:
        report.problem(f"urdf: {path} is not valid XML: {exc}")
        return None
    out(f"  urdf: {path}")
    out(f"        {len(urdf.links)} links, {len(urdf.joints)} joints"
        + (f"; package folders: {', '.join(f'{k}={v}' for k, v in dirs.items())}" if dirs else ""))
    missing = missing_meshes(path, dirs)
    for link, fn in missing[:5]:
        report.problem(f"link {link!r}: collision mesh {fn} not found"
                       + ("" if not fn.startswith("package://") else
                          f" (known package folders: {', '.join(dirs) or 'none'}; set urdf.package_dirs)"))
    if len(missing) > 5:
        report.problem(f"{len(missing) - 5} more collision meshes not found")

    def joint_problem(where: str, joint: str) -> bool:
        if joint in urdf.joints:
            return False
        report.problem(f"{where}: joint {joint!r} not in URDF; {did_you_mean(joint, urdf.joints)}")
        return True

    def link_problem(where: str, link: str, allow_base: bool = False) -> bool:
        if link in urdf.links or (allow_base and link == "base" and not desc.base.urdf_is_base):
            return False
        report.problem(f"{where}: link {link!r} not in URDF; {did_you_mean(link, urdf.links)}")
        return True

    def within(where: str, joints, values, what: str) -> None:
        if len(values) != len(joints):
            report.problem(f"{where}: {what} has {len(values)} values for {len(joints)} joints")
            return
        for joint, value in zip(joints, values):
            if joint not in urdf.joints:
                continue
            lim = urdf.limits(joint)
            if lim is not None and not (lim[0] - 1e-6 <= value <= lim[1] + 1e-6):
                report.problem(f"{where}: {what} value {value:g} for {joint!r} is outside its limits "
                               f"[{lim[0]:g}, {lim[1]:g}]")

    owner: dict[str, str] = {}
    for hname, hand in desc.hands.items():
        where = f"hand {hname!r}"
        bad = [j for j in hand.arm_joints if joint_problem(where, j)]
        ee_ok = not link_problem(where + " end_effector", hand.end_effector)
        for j in hand.arm_joints:
            if j in bad:
                continue
            kind = urdf.joints[j].get("type")
            if kind not in ("revolute", "continuous", "prismatic"):
                report.problem(f"{where}: arm joint {j!r} is {kind}: it cannot move the arm")
            if j in owner:
                report.problem(f"{where}: arm joint {j!r} also belongs to hand {owner[j]!r}")
            owner[j] = hname
            if j in desc.fixed_joints:
                report.problem(f"{where}: arm joint {j!r} is also in fixed_joints")
        if ee_ok:
            chain = urdf.chain(hand.end_effector)
            off = [j for j in hand.arm_joints if j not in bad and j not in chain]
            for j in off:
                report.problem(f"{where}: arm joint {j!r} does not move end effector "
                               f"{hand.end_effector!r} (not on its chain from the URDF root)")
            held = dict(desc.fixed_joints)
            held.update(zip(hand.finger_joints, hand.finger_open))
            wrist = None if off or bad else _wrist_in_grasp_frame(urdf, hand, held)
            # The approach axis z points from the palm to the object, so the wrist lies
            # behind the grasp point; a link frame approaching along x (PR2's tool frame
            # without a tool_frame) puts it at z = 0.
            if wrist is not None and wrist[2] >= -1e-3:
                x, y, z = wrist
                report.problem(f"{where}: the wrist lies at ({x:+.3f}, {y:+.3f}, {z:+.3f}) m in the "
                               f"grasp frame, not behind it along z: the grasp frame's z axis must be "
                               f"the approach direction (give the hand a tool_frame turning "
                               f"{hand.end_effector!r}'s frame)")
        within(where, hand.arm_joints, hand.tuck, "tuck")
        for i, seed in enumerate(hand.ik_seeds):
            within(where, hand.arm_joints, seed, f"ik_seeds[{i}]")
        for j in hand.finger_joints:
            joint_problem(where + " finger_joints", j)
        if hand.finger_joints or hand.finger_open:
            within(where, hand.finger_joints, hand.finger_open, "finger_open")
        for link in hand.gripper_links:
            link_problem(where + " gripper_links", link)
        tool = ""
        if hand.tool_frame is not None:
            tool = f", tool_frame xyz {list(hand.tool_frame.xyz)} rpy {list(hand.tool_frame.rpy)}"
        out(f"  hand {hname}: {len(hand.arm_joints)} arm joints, end effector {hand.end_effector}{tool}")
    for joint, value in desc.fixed_joints.items():
        if not joint_problem("fixed_joints", joint):
            within("fixed_joints", [joint], [value], "value")
    for a, b in desc.allowed_collisions:
        for link in (a, b):
            link_problem("allowed_collisions", link, allow_base=True)
    for link in desc.ignore_links:
        link_problem("ignore_links", link)
    if desc.urdf.srdf:
        try:
            _, srdf = allowed_pairs(desc)
        except (FileNotFoundError, OSError, ET.ParseError) as exc:
            report.problem(f"urdf.srdf: {exc}")
        else:
            unknown = sorted({x for pair in srdf for x in pair if x not in urdf.links})
            out(f"  srdf: {len(srdf)} allowed pairs" + (
                f" ({len(unknown)} links not in the URDF, their pairs ignored: "
                f"{', '.join(unknown[:4])}{' ...' if len(unknown) > 4 else ''})" if unknown else ""))
    return urdf


# -- stage 2: each backend --------------------------------------------------------------
def _backends(choice: str, report: Report) -> list[str]:
    from skelcsp.plugins import available

    known = sorted(available("skelcsp.backends"))
    if choice != "all":
        if choice not in known:
            report.problem(f"--backend: unknown backend {choice!r}; {did_you_mean(choice, known)}")
            return []
        return [choice]
    return known


def _side_grasp(x: float, y: float, z: float):
    """The hand at (x, y, z) approaching along +x, its x axis up, fingers closing along
    y (the samplers' side grasp of an object on the far side)."""
    from skelcsp.schemas.geometry import Pose

    return Pose.from_matrix([[0.0, 0.0, 1.0, x], [0.0, -1.0, 0.0, y], [1.0, 0.0, 0.0, z],
                             [0.0, 0.0, 0.0, 1.0]])


def _probe_scene(desc):
    from skelcsp.schemas.scene import Scene

    width = round(min(0.05, 0.8 * min(h.opening for h in desc.hands.values())), 4)
    return Scene.model_validate({
        "robots": {"robot": {"plugin": desc.name, "base": [0.0, 0.0, 0.0]}},
        "objects": {_PROBE: {"shape": "box", "size": [width, width, 0.12], "xyz": [50.0, 50.0, 0.5]}},
    }), width


def _check_robot_in_backend(name: str, desc, report: Report, out, optional: bool = False) -> None:
    """Load the robot in backend ``name`` and check its tuck, each tucked hand carrying a
    box, and each hand's IK reach there."""
    from skelcsp.backends.geometric import GeometricBackend
    from skelcsp.backends.protocol import World
    from skelcsp.schemas.geometry import Pose
    from skelcsp.plugins import load_backend

    try:
        cls = load_backend(name)
    except PluginError as exc:
        # Under --backend all, a backend whose optional dependency is missing (the
        # registry's "... which is not installed; install it with ...") is skipped: the
        # robot is not at fault. Asked for by name, or broken otherwise, it is a problem.
        if optional and "which is not installed" in str(exc):
            out(f"{name}: skipped: {exc}")
        else:
            report.problem(f"{name}: {exc}")
        return
    scene, width = _probe_scene(desc)
    start = time.perf_counter()
    try:
        backend = cls(scene, {"robot": desc}, seed=0)
    except Exception as exc:  # whatever the engine says about the model is the finding
        report.problem(f"{name}: the robot does not load: {type(exc).__name__}: {exc}")
        return
    out(f"{name}: loaded in {time.perf_counter() - start:.2f} s")
    try:
        if not isinstance(backend, GeometricBackend):
            out("  not a GeometricBackend: only loading was checked")
            return
        sim = backend.sim
        backend.stage(World(), "robot", Pose())
        pairs = sim.collisions(["robot"])
        if pairs:
            for a, b in pairs:
                report.problem(f"{name}: tuck: {a} touches {b} (every hand tucked, base at the origin); "
                               f"change a tuck, or add the pair to allowed_collisions if it touches by design")
        else:
            out("  tuck: touches nothing (self and base)")
        for hname, hand in desc.hands.items():
            _check_carry(name, backend, sim, desc, hname, width, report, out)
            _check_reach(name, backend, desc, hname, report, out)
    finally:
        backend.close()


def _check_carry(name, backend, sim, desc, hname, width, report, out) -> None:
    from skelcsp.backends.protocol import Held, World
    from skelcsp.schemas.geometry import Pose

    hand = desc.hands[hname]
    grasp = _side_grasp(0.0, 0.0, 0.0)       # object frame -> hand: centred, upright
    backend.stage(World(held=(Held(hname, _PROBE, grasp),)), "robot", Pose())
    ee = sim.end_effector("robot", hname)
    ignore = frozenset(frozenset({_PROBE, f"robot/{link}"}) for link in hand.gripper_links)
    hits = [p for p in sim.collisions([_PROBE], ignore=ignore) if _PROBE in p]
    if hits:
        others = sorted({n for p in hits for n in p if n != _PROBE})
        report.problem(f"{name}: hand {hname!r}: tucked, holding a {width} x {width} x 0.12 m box, "
                       f"the box touches {', '.join(others)} (base moves carry objects tucked; "
                       f"change the tuck, or list the links in gripper_links if they hold it)")
    else:
        out(f"  hand {hname}: tucked at {_xyz(ee)}, holding a {width} m box it touches nothing")


def _check_reach(name, backend, desc, hname, report, out) -> None:
    from skelcsp.schemas.geometry import Pose

    front = desc.base.size[0] / 2
    xs = [round(front - 0.05 + 0.1 * i, 3) for i in range(_TARGET_DEPTHS)]
    reached: dict[float, list[float]] = {z: [] for z in _TARGET_HEIGHTS}
    times = []
    total = 0
    for z in _TARGET_HEIGHTS:
        for y in _TARGET_LATERAL:
            for x in xs:
                total += 1
                t = time.perf_counter()
                q = backend.arm_ik("robot", hname, Pose(), _side_grasp(x, y, z))
                times.append(time.perf_counter() - t)
                if q is not None:
                    reached[z].append(x)
    count = sum(len(v) for v in reached.values())
    per = "; ".join(f"z {z:.1f}: " + (f"x {min(v):.2f}-{max(v):.2f} ({len(v)})" if v else "none")
                    for z, v in reached.items())
    out(f"  hand {hname}: IK reached {count}/{total} side grasps in front of the base "
        f"(x {xs[0]:.2f}-{xs[-1]:.2f} m, y {_TARGET_LATERAL[0]:+.1f}..{_TARGET_LATERAL[-1]:+.1f} m), "
        f"median {1000 * statistics.median(times):.1f} ms")
    out(f"    reached by height: {per}")
    if count == 0:
        report.problem(f"{name}: hand {hname!r}: IK reached none of {total} side grasps in front of "
                       f"the base (x {xs[0]:.2f}-{xs[-1]:.2f} m, z {_TARGET_HEIGHTS[0]}-"
                       f"{_TARGET_HEIGHTS[-1]} m): check arm_joints, end_effector, tool_frame and "
                       f"fixed_joints (a torso held low?)")


def _xyz(pose) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in pose.xyz) + ")"


# -- the whole check --------------------------------------------------------------------
def check_robot(name: str, backend: str = "all", out=lambda *_: None) -> Report:
    """Check robot plugin (or description file) ``name`` on ``backend`` (a name or
    ``all``); ``out`` receives the progress lines. Returns the :class:`Report`."""
    from skelcsp.backends.stdio import stdout_to_stderr

    report = Report(name)
    desc, origin = _load(name, report)
    if desc is None:
        return report
    report.robot = desc.name
    out(f"robot {desc.name}: {origin}")
    out(f"  base: {'its own (urdf_is_base)' if desc.base.urdf_is_base else 'a collision box'} "
        f"{list(desc.base.size)} m, reach {desc.reach_radius} m; hands: {', '.join(desc.hands)}")
    if _check_description(desc, report, out) is None or report.problems:
        # A description that does not match its URDF would fail in the engines for the
        # same reasons, less clearly.
        return report
    names = _backends(backend, report)
    for b in names:
        # Engines print from C (PyBullet's loader, OMPL): keep this command's own lines
        # readable on stdout.
        with stdout_to_stderr(True):
            lines: list[str] = []
            _check_robot_in_backend(b, desc, report, lines.append, optional=backend == "all")
        for line in lines:
            out(line)
    return report
