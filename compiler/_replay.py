"""Replay: a plan's trajectories re-checked state by state on a backend, with the joint
values they record (no IK, no planning).

Between consecutive waypoints the motion is the straight line in configuration space
(:class:`~skelcsp.compiler.Trajectory`); replay steps along it so that coordinates in
metres move at most ``linear_step`` together (a base's x and y: the distance on the
floor) and each coordinate in radians at most ``angular_step``, and asks the backend's
``proximity`` at every state: how near the robot and what it holds come to everything
else, and which pairs touch, how deep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from skelcsp.schemas import deadline
from skelcsp.schemas.errors import SkelcspError
from skelcsp.schemas.limits import MAX_REPLAY_STATES

__all__ = ["replay", "ReplayReport", "interpolate", "LINEAR_STEP", "ANGULAR_STEP", "HORIZON"]

#: Default replay resolution: 1 cm, and 1 degree.
LINEAR_STEP, ANGULAR_STEP = 0.01, math.radians(1.0)
#: Clearances are measured up to this distance (m); farther is reported as this.
HORIZON = 0.1


@dataclass
class ReplayReport:
    """One trajectory replayed on one backend.

    ``clearance`` is the smallest clearance over every state (capped at ``horizon``),
    ``nearest`` the pair there and ``at`` when (s from the trajectory's start).
    ``penetrations`` lists each pair found in contact: ``{"a", "b", "depth"}`` (the
    deepest, m; None when the backend cannot measure it), ``"first"`` (s) and
    ``"states"`` (how many states).
    """

    constraint: str
    step: int
    kind: str
    states: int
    clearance: float
    horizon: float
    nearest: tuple[str, str] | None = None
    at: float = 0.0
    penetrations: list[dict] = field(default_factory=list)

    @property
    def clean(self) -> bool:
        """No state of the trajectory touches anything."""
        return not self.penetrations

    def to_dict(self) -> dict:
        return {"constraint": self.constraint, "step": self.step, "kind": self.kind, "states": self.states,
                "clean": self.clean, "clearance": round(self.clearance, 6), "horizon": self.horizon,
                "nearest": None if self.nearest is None else list(self.nearest), "at": round(self.at, 6),
                "penetrations": self.penetrations}


def _steps(trajectory, linear_step: float, angular_step: float) -> list[int]:
    """How many steps each segment between waypoints takes at the resolution."""
    metres = [i for i, u in enumerate(trajectory.units) if u == "m"]
    radians = [i for i, u in enumerate(trajectory.units) if u != "m"]
    steps = []
    for a, b in zip(trajectory.waypoints, trajectory.waypoints[1:]):
        lin = math.sqrt(sum((b[i] - a[i]) ** 2 for i in metres))
        ang = max((abs(b[i] - a[i]) for i in radians), default=0.0)
        n = max(lin / linear_step, ang / angular_step)
        # A jump of 1e308 overflows to infinity: more than any replay may take, as told.
        steps.append(max(1, math.ceil(n - 1e-9)) if n <= MAX_REPLAY_STATES else MAX_REPLAY_STATES + 1)
    return steps


def state_count(trajectory, linear_step: float = LINEAR_STEP, angular_step: float = ANGULAR_STEP) -> int:
    """How many states :func:`interpolate` gives, without making them."""
    return 1 + sum(_steps(trajectory, linear_step, angular_step))


def interpolate(trajectory, linear_step: float = LINEAR_STEP,
                angular_step: float = ANGULAR_STEP) -> list[tuple[float, tuple[float, ...]]]:
    """``(time, state)`` along a trajectory at the given resolution, its waypoints
    included."""
    points = list(zip(trajectory.times, trajectory.waypoints))
    out = [points[0]]
    for ((ta, a), (tb, b)), n in zip(zip(points, points[1:]), _steps(trajectory, linear_step, angular_step)):
        for k in range(1, n + 1):
            f = k / n
            out.append((ta + (tb - ta) * f, tuple(x + (y - x) * f for x, y in zip(a, b))))
    return out


def replay(trajectories, backend, *, linear_step: float = LINEAR_STEP, angular_step: float = ANGULAR_STEP,
           horizon: float = HORIZON) -> list[ReplayReport]:
    """Replay every trajectory on ``backend`` (which must offer ``proximity``, as every
    :class:`~skelcsp.backends.geometric.GeometricBackend` does); one report each, in
    order."""
    if linear_step <= 0 or angular_step <= 0:
        raise SkelcspError(f"replay resolution must be positive, got {linear_step} m and {angular_step} rad")
    # Looked up on the class: a backend answering every hook through __getattr__ has none.
    if not callable(getattr(type(backend), "proximity", None)):
        raise SkelcspError(f"backend {getattr(backend, 'name', backend)!r} offers no proximity(): "
                           "it checks skeletons but cannot replay trajectories")
    total = sum(state_count(t, linear_step, angular_step) for t in trajectories)
    if total > MAX_REPLAY_STATES:
        raise SkelcspError(f"replaying at {linear_step:g} m and {math.degrees(angular_step):g} degrees would take "
                           f"more than {MAX_REPLAY_STATES:,} states: give a coarser resolution, or trajectories "
                           "whose waypoints are nearer each other")
    reports = []
    for trajectory in trajectories:
        report = ReplayReport(trajectory.constraint, trajectory.step, trajectory.kind, 0, horizon, horizon)
        touching: dict[tuple[str, str], dict] = {}
        for t, state in interpolate(trajectory, linear_step, angular_step):
            deadline.check("replaying trajectories")
            report.states += 1
            seen = backend.proximity(trajectory.world, robot=trajectory.robot, base=trajectory.base_at(state),
                             arms=trajectory.arms_at(state), horizon=horizon)
            if seen.clearance < report.clearance or (report.nearest is None and seen.nearest is not None):
                report.clearance, report.nearest, report.at = seen.clearance, seen.nearest, t
            for a, b, depth in seen.penetrations:
                entry = touching.setdefault((a, b), {"a": a, "b": b, "depth": depth, "first": round(t, 6),
                                                     "states": 0})
                entry["states"] += 1
                if depth is not None and (entry["depth"] is None or depth > entry["depth"]):
                    entry["depth"] = depth
        report.penetrations = sorted(touching.values(), key=lambda e: (-(e["depth"] or 0.0), e["a"], e["b"]))
        for e in report.penetrations:
            e["depth"] = None if e["depth"] is None else round(e["depth"], 6)
        reports.append(report)
    return reports
