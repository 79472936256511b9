"""What a robot description and its URDF say about self-collision, whatever the engine.

Every simulator checks a robot's links against each other and must skip the same pairs,
or the backends would disagree on the robot's own body. Those pairs follow from the
URDF's tree and the description alone, so they are decided here, once, and each
simulator only applies them (PyBullet filters pairs by name, DART blacklists body-node
pairs).

>>> from skelcsp.plugins.robots import mobile_panda
>>> from skelcsp.backends.robot_files import resolve_urdf
>>> desc = mobile_panda()
>>> tree = LinkTree.from_urdf(resolve_urdf(desc.urdf)[0])
>>> pairs = allowed_self_collisions(desc, tree)
>>> frozenset({"panda_link7", "panda_hand"}) in pairs    # joined through the shapeless link8
True
>>> frozenset({"panda_link5", "panda_link7"}) in pairs   # moved apart by arm joint 6
False
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from skelcsp.backends.robot_files import allowed_pairs
from skelcsp.schemas.errors import did_you_mean
from skelcsp.schemas.robot import RobotDescription

__all__ = ["LinkTree", "allowed_self_collisions", "joint_limits", "JointLimit", "BASE_LINK", "DEFAULT_JOINT_SPEED"]

#: rad/s (m/s for a prismatic joint) of a joint whose URDF gives no velocity limit.
DEFAULT_JOINT_SPEED = 1.0

#: The name of a robot's base box among its links (``"<robot>/base"`` in collision
#: pairs), when the URDF is not its own base.
BASE_LINK = "base"


@dataclass(frozen=True)
class LinkTree:
    """The kinematic tree of a URDF: each link's parent link and the joint between them,
    and how many ``<collision>`` elements each link has."""

    root: str
    parent: dict[str, str]      # link -> parent link (the root has none)
    joint: dict[str, str]       # link -> the joint joining it to its parent
    collisions: dict[str, int]  # every link -> number of <collision> elements

    @classmethod
    def from_urdf(cls, path: str | Path) -> "LinkTree":
        """Read the tree of a URDF file."""
        robot = ET.parse(path).getroot()
        collisions = {link.get("name"): len(link.findall("collision")) for link in robot.iter("link")}
        parent: dict[str, str] = {}
        joint: dict[str, str] = {}
        for j in robot.iter("joint"):
            child, up = j.find("child"), j.find("parent")
            if child is not None and up is not None:
                parent[child.get("link")] = up.get("link")
                joint[child.get("link")] = j.get("name")
        root = next((link for link in collisions if link not in parent), next(iter(collisions), ""))
        return cls(root, parent, joint, collisions)


def allowed_self_collisions(desc: RobotDescription, tree: LinkTree) -> frozenset[frozenset[str]]:
    """The link pairs of a robot that no check looks at (URDF link names; the base box is
    :data:`BASE_LINK`):

    * **adjacent links**: a link and its nearest ancestor that has collision geometry
      (the Panda's link7 and hand are joined through the shapeless link8);
    * **rigid groups**: two links that no hand's arm joint moves relative to each other
      (a PR2's base, torso and head; a palm and its fingers, held open). Their contact
      never changes: a pair touching there would touch in every check, a pair apart
      never touches;
    * the description's ``allowed_collisions``, and its SRDF's pairs (those naming a link
      this URDF lacks are dropped: they can never touch).

    A base box sits under the URDF root, rigidly. Links in ``ignore_links`` have no
    collision geometry here. Raises ValueError for an ``allowed_collisions`` or
    ``ignore_links`` entry naming no link of the URDF.
    """
    links = set(tree.collisions)
    for name in desc.ignore_links:
        if name not in links:
            raise ValueError(f"robot {desc.name!r}: ignore_links names unknown link {name!r}: "
                             f"{did_you_mean(name, links)}")
    parent, joint = dict(tree.parent), dict(tree.joint)
    shaped = {link for link, n in tree.collisions.items() if n and link not in desc.ignore_links}
    if not desc.base.urdf_is_base:
        parent[tree.root] = BASE_LINK
        shaped.add(BASE_LINK)
    known = links | {BASE_LINK}

    pairs: set[frozenset[str]] = set()
    for link in shaped:
        up = parent.get(link)
        while up is not None and up not in shaped:
            up = parent.get(up)
        if up is not None:
            pairs.add(frozenset((link, up)))

    moving = {j for hand in desc.hands.values() for j in hand.arm_joints}

    def rigid_root(link: str) -> str:
        while link in parent and joint.get(link) not in moving:
            link = parent[link]
        return link

    groups: dict[str, list[str]] = {}
    for link in sorted(shaped):
        groups.setdefault(rigid_root(link), []).append(link)
    for group in groups.values():
        for i, a in enumerate(group):
            for b in group[i + 1:]:
                pairs.add(frozenset((a, b)))

    explicit, from_srdf = allowed_pairs(desc)
    for a, b in explicit:
        for x in (a, b):
            if x not in known:
                raise ValueError(f"robot {desc.name!r}: allowed_collisions names unknown link {x!r}: "
                                 f"{did_you_mean(x, links)}")
        pairs.add(frozenset((a, b)))
    pairs.update(frozenset((a, b)) for a, b in from_srdf if a in known and b in known)
    return frozenset(p for p in pairs if len(p) == 2)


@dataclass(frozen=True)
class JointLimit:
    """What a URDF says about how one joint moves: ``unit`` "rad" (revolute,
    continuous) or "m" (prismatic), and its velocity limit in that unit per second
    (:data:`DEFAULT_JOINT_SPEED` when the URDF gives none or 0)."""

    unit: str
    velocity: float


def joint_limits(path: str | Path) -> dict[str, JointLimit]:
    """The :class:`JointLimit` of every movable joint of a URDF file, by joint name."""
    out = {}
    for j in ET.parse(path).getroot().findall("joint"):
        kind = j.get("type")
        if kind not in ("revolute", "continuous", "prismatic"):
            continue
        limit = j.find("limit")
        try:
            velocity = float(limit.get("velocity")) if limit is not None else 0.0
        except (TypeError, ValueError):
            velocity = 0.0
        out[j.get("name")] = JointLimit("m" if kind == "prismatic" else "rad",
                                        velocity if velocity > 0 else DEFAULT_JOINT_SPEED)
    return out
