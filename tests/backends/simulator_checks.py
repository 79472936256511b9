"""Checks of simulator primitives that every Simulator must pass (shared by the
PyBullet and DART test modules, which each build their own scene and simulator)."""

from __future__ import annotations

import random

from skelcsp.schemas.geometry import Pose


def self_collisions_are_reported_and_allowed_pairs_never(sim, desc, robot: str, hand: str,
                                                         base_xy: tuple[float, float], samples: int) -> None:
    """Random arm configurations far from everything: self-collisions show up, but never
    a pair the description allows nor adjacent links (link6-link7)."""
    sim.set_base(robot, Pose.from_xy_yaw(*base_xy, 0.0))
    rng = random.Random(5)
    limits = sim.arm_limits(robot, hand)
    allowed = {frozenset((f"{robot}/{a}", f"{robot}/{b}")) for a, b in desc.allowed_collisions}
    adjacent = frozenset((f"{robot}/panda_link6", f"{robot}/panda_link7"))
    seen = 0
    for _ in range(samples):
        sim.set_arm(robot, hand, [rng.uniform(lo, hi) for lo, hi in limits])
        for a, b in sim.collisions([robot]):
            assert a < b
            if a.startswith(f"{robot}/") and b.startswith(f"{robot}/"):
                seen += 1
                assert frozenset((a, b)) not in allowed
                # Adjacent links are filtered, through shapeless links too (link7-hand).
                assert frozenset((a, b)) != adjacent
    assert seen > 10
