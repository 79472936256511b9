"""OMPL helpers: SE(2) and joint-space planning for a validity function, then a dense re-check.

Both planners follow the same recipe:

1. The straight motion from start to goal is checked densely first, then any waypoint
   shortcuts the caller offers (through a natural arm pose, along a straight line of the
   hand, a path on the floor map). They need no random numbers at all, and most motions
   pass one of them.
2. Otherwise OMPL's RRT-Connect plans with the *planning* validity function (the backend
   gives it a clearance margin) at a coarse resolution, without simplification: only
   feasibility is asked, and the simplifier costs more than planning (figures in
   docs/backends.md).
3. The returned path is interpolated at a fine resolution and every state re-checked with
   the *dense* validity function: checking at the planner's resolution misses grazes of a
   few millimetres (docs/backends.md). A path that fails the re-check is planned again
   while the budget lasts.

Budget: OMPL is stopped by a count, never by the clock. ``budget`` is the number of
states OMPL may check (validity calls) in one query, summed over its plans; a
:class:`ompl.base.PlannerTerminationCondition` reads the count, which the validity
callback keeps. The same query then does the same work on an idle and on a saturated
machine, and "no path" means "none within N states checked", which the reason says.

Random numbers and determinism
------------------------------
Every OMPL sampler and nearest-neighbour structure takes its seed as the next number of
one process-wide seed generator, which ``ompl.util.RNG.setSeed`` reseeds. OMPL logs an
error when that happens after the first seed was drawn ("Changing seed now will not lead
to deterministic sampling"), but reseeds all the same: ``RNGSeedGenerator::setSeed`` in
OMPL's ``RandomNumbers.cpp`` reseeds its generator after the check, and a plan made
right after ``setSeed(s)`` checks the same states every time (docs/backends.md). So
each solve reseeds the stream just before it makes its planner, from the backend's seed,
the query's start and goal and the attempt number (:func:`query_seed`), with OMPL's log
silenced for that call. A path verdict is then a function of the seed and the query
alone: the same in any process, whatever was planned before it, in whatever order a
search, a batch or a worker pool asks. The budget is counted, so this holds on any
machine load. OMPL is imported only when a motion gets that far: a check whose motions
all pass step 1 never loads it.
"""

from __future__ import annotations

import functools
import hashlib
import math
import time
from dataclasses import dataclass
from typing import Callable, Sequence

from skelcsp.schemas.geometry import wrap_angle

__all__ = ["PlanResult", "query_seed", "plan_se2", "plan_joints", "stable_seed", "shorten",
           "interpolate_se2", "interpolate_joints", "all_valid", "first_shortcut"]

State = tuple[float, ...]
Validity = Callable[[State], bool]

@dataclass(frozen=True)
class PlanResult:
    """A planning outcome: the checked path (states) or why there is none."""

    path: tuple[State, ...] | None
    reason: str = ""
    direct: bool = False      # True when no OMPL plan was needed (straight motion, shortcut)
    attempts: int = 0         # OMPL solves run
    checked: int = 0          # states OMPL checked, against the budget
    seconds: float = 0.0

    @property
    def found(self) -> bool:
        return self.path is not None


def stable_seed(*parts) -> int:
    """A 63-bit seed from the repr of ``parts``, the same in every process (Python's
    ``hash()`` of a string is salted per process)."""
    digest = hashlib.blake2b(repr(parts).encode(), digest_size=8).digest()
    return int.from_bytes(digest, "big") >> 1


def query_seed(seed: int, start: State, goal: State, attempt: int) -> int:
    """OMPL's seed for one solve: a function of the backend's ``seed``, the query and
    the attempt, in OMPL's range (1 .. 2**31 - 1; it rejects 0)."""
    return stable_seed("ompl", seed, start, goal, attempt) % (2**31 - 1) + 1


def interpolate_se2(a: State, b: State, step: float, radius: float) -> list[State]:
    """States from ``a`` to ``b`` (both included), consecutive ones at most ``step``
    apart in translation and in ``radius`` times the (shortest) yaw change."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    dyaw = wrap_angle(b[2] - a[2])
    n = max(1, math.ceil(max(math.hypot(dx, dy), abs(dyaw) * radius) / step))
    return [(a[0] + dx * i / n, a[1] + dy * i / n, wrap_angle(a[2] + dyaw * i / n)) for i in range(n + 1)]


def interpolate_joints(a: State, b: State, step: float) -> list[State]:
    """States from ``a`` to ``b`` (both included), no joint moving more than ``step``
    between consecutive ones."""
    deltas = [y - x for x, y in zip(a, b)]
    n = max(1, math.ceil(max(abs(d) for d in deltas) / step))
    pairs = list(zip(a, deltas))
    # x + (y - x) * i / n, evaluated in that order: the same floats as the formula.
    return [tuple([x + d * i / n for x, d in pairs]) for i in range(n + 1)]


@functools.lru_cache(maxsize=256)
def _bisection_order(n: int) -> tuple[int, ...]:
    """Indices 0..n-1 coarse to fine (middle first), so a blocked motion fails early."""
    order, seen = [], set()
    stride = 1
    while stride < n:
        stride *= 2
    while stride >= 1:
        for i in range(stride // 2 if stride > 1 else 0, n, stride):
            if i not in seen:
                seen.add(i)
                order.append(i)
        stride //= 2
    order.extend(i for i in range(n) if i not in seen)
    return tuple(order)


def all_valid(states: Sequence[State], valid: Validity) -> bool:
    """Whether every state is valid, checked coarse to fine (a blocked motion fails early)."""
    return all(valid(states[i]) for i in _bisection_order(len(states)))


def _plan(space, to_state, from_state, valid: Validity, start: State, goal: State,
          resolution: float, budget: int, ompl_seed: int,
          reach: float | None = None) -> tuple[list[State] | None, int]:
    """One RRT-Connect solve stopped after ``budget`` validity calls, its random numbers
    drawn from ``ompl_seed``: the raw path (list of states) or None, and the number of
    states checked. ``reach`` is the planner's range, the longest edge it grows (None:
    OMPL's default, a fifth of the space's extent)."""
    import ompl.base as ob
    import ompl.geometric as og
    import ompl.util as ou

    # Reseeded before the planner exists: its sampler and trees draw their seeds as they
    # are made. After the first seed was drawn OMPL logs an error here and reseeds anyway
    # (see the module docstring), so its log is off for that call.
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(ompl_seed)
    ou.setLogLevel(ou.LOG_WARN)
    checked = 0

    def check(s) -> bool:
        nonlocal checked
        checked += 1
        return bool(valid(from_state(s)))

    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(check)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(resolution)
    planner = og.RRTConnect(si)
    if reach is not None:
        planner.setRange(reach)
    ss.setPlanner(planner)
    s, g = space.allocState(), space.allocState()
    to_state(s, start)
    to_state(g, goal)
    ss.setStartAndGoalStates(s, g)
    # Read by the planner between its iterations: a query may overrun by the states of
    # one extension, the same ones every run.
    ss.solve(ob.PlannerTerminationCondition(lambda: checked >= budget))
    if not ss.haveExactSolutionPath():
        return None, checked
    path = ss.getSolutionPath()
    return [from_state(path.getState(i)) for i in range(path.getStateCount())], checked


def _chain(states: Sequence[State], densify) -> list[State]:
    dense = [states[0]]
    for a, b in zip(states, states[1:]):
        dense.extend(densify(a, b)[1:])
    return dense


def first_shortcut(start: State, goal: State, shortcuts, densify, dense_valid: Validity) -> tuple[State, ...] | None:
    """The first of ``shortcuts`` (waypoint lists, or callables returning one or None)
    whose path from ``start`` to ``goal`` passes the dense check, as its states."""
    for via in shortcuts:
        # A callable is asked for its waypoints only now (it may cost IK).
        if callable(via):
            via = via()
            if via is None:
                continue
        states = [start, *via, goal]
        if all_valid(_chain(states, densify), dense_valid):
            return tuple(states)
    return None


def shorten(states: Sequence[State], densify, dense_valid: Validity) -> tuple[State, ...]:
    """``states`` (a valid path) with detours cut: from each kept state, straight to the
    farthest later one the dense check lets it reach.

    RRT-Connect's raw paths wander (a loop of the arm on its way to a table); a robot
    should not. OMPL's own ``PathSimplifier`` would do this, with random shortcuts and
    at more cost than the plan itself (docs/backends.md); this greedy pass is a function
    of the path alone. It is not counted against the budget: the verdict is already
    decided.
    """
    out = [states[0]]
    i, last = 0, len(states) - 1
    while i < last:
        j = last
        while j > i + 1 and not all_valid(densify(states[i], states[j]), dense_valid):
            j -= 1
        out.append(states[j])
        i = j
    return tuple(out)


def _run(make_space, to_state, from_state, valid, dense_valid, start, goal, densify,
         budget, attempts, seed, shortcuts=(), straight=True, reach=None) -> PlanResult:
    """Plan: straight motion, shortcuts, then RRT-Connect on ``make_space()`` (its state
    space and validity resolution; made only if it comes to that)."""
    t0 = time.perf_counter()
    if straight and all_valid(densify(start, goal), dense_valid):
        return PlanResult((start, goal), direct=True, seconds=time.perf_counter() - t0)
    # Candidate paths through given waypoints, also deterministic.
    found = first_shortcut(start, goal, shortcuts, densify, dense_valid)
    if found is not None:
        return PlanResult(found, direct=True, seconds=time.perf_counter() - t0)
    grazes = tries = checked = 0
    space = resolution = None
    while tries < attempts and checked < budget:
        tries += 1
        if space is None:
            space, resolution = make_space()
        raw, n = _plan(space, to_state, from_state, valid, start, goal, resolution, budget - checked,
                       query_seed(seed, start, goal, tries), reach)
        checked += n
        if raw is None:
            break
        if all_valid(_chain(raw, densify), dense_valid):
            return PlanResult(shorten(raw, densify, dense_valid), attempts=tries, checked=checked,
                              seconds=time.perf_counter() - t0)
        grazes += 1
    if grazes:
        reason = f"every path found grazed an obstacle on dense re-check ({grazes} tries)"
    else:
        reason = f"no path within a budget of {budget} states checked"
    return PlanResult(None, reason, attempts=tries, checked=checked, seconds=time.perf_counter() - t0)


def plan_se2(valid: Validity, start: State, goal: State,
             bounds: tuple[float, float, float, float], *, budget: int = 10000,
             dense_valid: Validity | None = None, step: float = 0.02, dense_step: float = 0.01,
             radius: float = 0.5, attempts: int = 3, shortcuts=(), straight: bool = True,
             seed: int = 0) -> PlanResult:
    """A path of (x, y, yaw) states from ``start`` to ``goal`` inside ``bounds``
    (xmin, xmax, ymin, ymax).

    ``valid`` decides states while planning (checked every ``step`` metres of motion,
    a yaw change counting ``radius`` metres per radian); ``dense_valid`` (default
    ``valid``) re-checks the result every ``dense_step``. ``shortcuts`` are waypoint
    lists (or callables returning one, or None) tried, densely checked, after the
    straight motion and before OMPL, which checks at most ``budget`` states.
    ``straight=False`` skips the straight motion (the caller has tried it). ``seed``
    fixes OMPL's random numbers, with the query (:func:`query_seed`).
    """
    dense_valid = dense_valid or valid
    # OMPL's SE(2) yaw lies in [-pi, pi): a goal at pi is out of bounds and skipped.
    start = (start[0], start[1], wrap_angle(start[2]))
    goal = (goal[0], goal[1], wrap_angle(goal[2]))

    def make_space():
        import ompl.base as ob

        space = ob.SE2StateSpace()
        rb = ob.RealVectorBounds(2)
        rb.setLow(0, bounds[0])
        rb.setHigh(0, bounds[1])
        rb.setLow(1, bounds[2])
        rb.setHigh(1, bounds[3])
        space.setBounds(rb)
        # SE2 distance is |dxy| + 0.5 |dyaw|; the resolution is a fraction of the extent.
        return space, step / space.getMaximumExtent()

    def to_state(s, v):
        s.setXY(v[0], v[1])
        s.setYaw(v[2])

    def from_state(s):
        return (s.getX(), s.getY(), s.getYaw())

    def densify(a, b):
        return interpolate_se2(a, b, dense_step, radius)

    return _run(make_space, to_state, from_state, valid, dense_valid, start, goal, densify,
                budget, attempts, seed, shortcuts, straight)


def plan_joints(valid: Validity, start: State, goal: State, limits: Sequence[tuple[float, float]],
                *, budget: int = 10000, dense_valid: Validity | None = None, step: float = 0.05,
                dense_step: float = 0.01, attempts: int = 3, shortcuts=(),
                reach: float | None = None, seed: int = 0) -> PlanResult:
    """A path of joint configurations from ``start`` to ``goal`` inside ``limits``.

    ``valid`` decides states while planning (checked every ``step`` radians of joint-space
    distance); ``dense_valid`` (default ``valid``) re-checks the result with no joint
    moving more than ``dense_step`` between checks. ``shortcuts`` as for
    :func:`plan_se2`. ``reach`` is RRT-Connect's range in joint space, rad (L2; None:
    OMPL's default, a fifth of the extent of ``limits``). ``seed`` as for :func:`plan_se2`.
    """
    dense_valid = dense_valid or valid
    n = len(limits)

    def make_space():
        import ompl.base as ob

        space = ob.RealVectorStateSpace(n)
        rb = ob.RealVectorBounds(n)
        for i, (lo, hi) in enumerate(limits):
            rb.setLow(i, lo)
            rb.setHigh(i, hi)
        space.setBounds(rb)
        return space, step / space.getMaximumExtent()

    def to_state(s, v):
        for i in range(n):
            s[i] = float(v[i])

    def from_state(s):
        return tuple(s[i] for i in range(n))

    def densify(a, b):
        return interpolate_joints(a, b, dense_step)

    return _run(make_space, to_state, from_state, valid, dense_valid, tuple(start), tuple(goal), densify,
                budget, attempts, seed, shortcuts, reach=reach)
