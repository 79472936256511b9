"""The floor map: where one robot's base may stand, on a lattice of the floor, in one world state.

A base path moves a rigid body: the robot with its arms in their travel configuration
(tucked, or carrying) and what it holds. :class:`FloorMap` decides, for every node of a
lattice -- x and y every ``resolution`` metres, the heading at ``headings`` equal steps
-- whether the robot standing there keeps its clearance from everything, and labels the
connected components of the free nodes (a node's neighbours are the 26 around it, the
heading wrapping round). Two base poses whose nearby nodes lie in different components
are *not connected at that resolution*: like a sampled domain, this is a proof over the
discretisation, not over the continuum (a passage narrower than the lattice can resolve
is missed), and the reason says so.

Deciding a node costs a simulator check, and a map has a hundred thousand nodes or more, so most are
decided from outlines first. Every robot part (the world box of each link, held object
and base box, from :meth:`Simulator.bounding_boxes` at the base's origin, grown by the
clearance) and every obstacle (a convex outline on the floor with the heights it spans)
give, per heading, the convex set of base positions where the two could come within the
clearance (their Minkowski difference). A node outside every such set is free without a
check. A node inside the set of an *exact* pair -- the description's base box against a
box obstacle at the same height, which the simulator models exactly -- is blocked
without a check. The others are *unknown*, and are checked only when a search needs
them: a path on the map is an A* search over the lattice from a node the query's start
attaches to (by a straight, densely checked motion) to one its goal attaches to, and it
decides each unknown node it reaches, once for the map: a path then costs the checks
along its way, not those of the whole band around every obstacle. A search that reaches
no goal node has visited the start's whole component, which is then labelled: no later
query from it searches again. A search that grows past :data:`_LAZY_POPS` nodes is
likely to visit a whole component (a proof that two poses are not connected), and the
map is finished the way that costs less for that: a flood from the free nodes decides
every unknown node they reach, and array code labels every component at once. The
backend re-checks the path densely in the simulator, as every path, and falls back to
OMPL when that fails.
"""

from __future__ import annotations

import heapq
import math
from collections import deque
from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

import numpy as np

from skelcsp.schemas.geometry import wrap_angle

__all__ = ["Outline", "FloorMap", "box_outline", "points_outline"]

State = tuple[float, float, float]

_UNKNOWN, _FREE, _BLOCKED = 0, 1, 2
# Nodes a lazy search visits before the map is completed at once (FloorMap._complete).
_LAZY_POPS = 2000


@dataclass(frozen=True)
class Outline:
    """A convex outline on the floor: counter-clockwise ``corners`` (n x 2, world x and
    y), spanning heights ``z`` (low, high). ``exact`` says the body is exactly this prism
    in the simulator (a box standing upright), so overlapping it is a collision."""

    corners: np.ndarray
    z: tuple[float, float]
    exact: bool = False


def box_outline(size: Sequence[float], center: Sequence[float], yaw: float, exact: bool = True) -> Outline:
    """The outline of an upright box of ``size`` (x, y, z) centred at ``center`` (x, y, z),
    turned by ``yaw``."""
    hx, hy, hz = size[0] / 2, size[1] / 2, size[2] / 2
    c, s = math.cos(yaw), math.sin(yaw)
    corners = np.array([[center[0] + c * x - s * y, center[1] + s * x + c * y]
                        for x, y in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))])
    return Outline(corners, (center[2] - hz, center[2] + hz), exact)


def points_outline(points: np.ndarray) -> Outline:
    """The outline of a body through points of it (n x 3, world): their hull on the floor
    and the heights they span; never exact."""
    return Outline(_hull(points[:, :2]), (float(points[:, 2].min()), float(points[:, 2].max())))


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of a few 2-D points, counter-clockwise (Andrew's monotone chain; cheaper
    than importing Qhull for an object's corners)."""
    pts = sorted(set(map(tuple, np.round(points, 9).tolist())))
    if len(pts) <= 2:
        return np.asarray(pts, float)

    def half(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.asarray(lower[:-1] + upper[:-1], float)


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return a[0] <= b[1] and b[0] <= a[1]


def _disc(radius: float, outside: bool) -> np.ndarray:
    """A 16-gon inside a disc of ``radius`` (its corners on the circle), or around it."""
    n = 16
    rad = radius / math.cos(math.pi / n) if outside else radius
    t = np.arange(n) * 2 * math.pi / n
    return np.stack([rad * np.cos(t), rad * np.sin(t)], axis=1)


def _normals(corners: np.ndarray) -> np.ndarray:
    """Outward unit normals of the edges of a convex counter-clockwise polygon (none for
    a point; a segment's two sides)."""
    edges = np.roll(corners, -1, axis=0) - corners
    n = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
    length = np.linalg.norm(n, axis=1)
    keep = length > 1e-12
    return n[keep] / length[keep, None]


def _fill(corners: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Which points (xs[:, None], ys[None, :]) lie in the convex counter-clockwise polygon
    ``corners`` (its edges included): at each x, above every edge running rightwards
    (the lower chain) and below every edge running leftwards (the upper chain)."""
    x0, y0 = corners[:, 0], corners[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    dx = x1 - x0
    slanted = np.abs(dx) > 1e-12
    slope = np.where(slanted, (y1 - y0) / np.where(slanted, dx, 1.0), 0.0)
    lines = y0[:, None] + (xs[None, :] - x0[:, None]) * slope[:, None]
    right, left = slanted & (dx > 0), slanted & (dx < 0)
    lo = lines[right].max(axis=0) if right.any() else np.full(len(xs), -np.inf)
    hi = lines[left].min(axis=0) if left.any() else np.full(len(xs), np.inf)
    eps = 1e-9
    within = (xs >= x0.min() - eps) & (xs <= x0.max() + eps)
    return within[:, None] & (ys[None, :] >= lo[:, None] - eps) & (ys[None, :] <= hi[:, None] + eps)


def _dilate(mask: np.ndarray) -> np.ndarray:
    """``mask`` (heading, x, y) grown by one node along every axis at once (the 26
    neighbours), the heading wrapping round."""
    out = mask | np.roll(mask, 1, axis=0) | np.roll(mask, -1, axis=0)
    for axis in (1, 2):
        grown = out.copy()
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[axis], hi[axis] = slice(None, -1), slice(1, None)
        grown[tuple(hi)] |= out[tuple(lo)]
        grown[tuple(lo)] |= out[tuple(hi)]
        out = grown
    return out


def _components(free: np.ndarray) -> np.ndarray:
    """Labels (1, 2, ...; 0 off ``free``) of the 26-connected components of ``free``
    (heading, x, y), the heading wrapping round.

    Runs of free nodes along y are joined with the runs of the neighbouring rows that
    they touch (diagonals included) by union-find. Written here rather than taken from
    ``scipy.ndimage.label`` because importing SciPy's ndimage costs about 0.2 s, which
    every fresh ``skelcsp check`` that builds a floor map would pay, and the wrap-round
    heading needed a second pass with it anyway.
    """
    K, nx, _ = free.shape
    edges = np.diff(np.pad(free, ((0, 0), (0, 0), (1, 1))).astype(np.int8), axis=2)
    begin = np.argwhere(edges == 1)            # (k, i, j): row-major, so runs in order
    end = np.argwhere(edges == -1)[:, 2]       # one past each run's last node
    labels = np.zeros(free.shape, np.int32)
    if not len(begin):
        return labels
    row = begin[:, 0] * nx + begin[:, 1]
    first = np.searchsorted(row, np.arange(K * nx + 1))   # runs of row r: first[r]:first[r+1]
    start = begin[:, 2]
    parent = list(range(len(begin)))

    def root(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    # Each pair of neighbouring rows once: (k, i) with (k, i+1) and with (k+1, i-1..i+1).
    offsets = {(0, 1), (1, -1), (1, 0), (1, 1)} if K > 1 else {(0, 1)}
    for k in range(K):
        for i in range(nx):
            r = k * nx + i
            a0, a1 = int(first[r]), int(first[r + 1])
            if a0 == a1:
                continue
            for dk, di in offsets:
                ii = i + di
                if not 0 <= ii < nx:
                    continue
                q = ((k + dk) % K) * nx + ii
                b0, b1 = int(first[q]), int(first[q + 1])
                a, b = a0, b0
                while a < a1 and b < b1:
                    # Runs [s, e) touch when they overlap or meet diagonally.
                    if start[a] <= end[b] and start[b] <= end[a]:
                        ra, rb = root(a), root(b)
                        if ra != rb:
                            parent[max(ra, rb)] = min(ra, rb)
                    if end[a] < end[b]:
                        a += 1
                    else:
                        b += 1
    roots = np.array([root(a) for a in range(len(begin))])
    _, run_label = np.unique(roots, return_inverse=True)
    labels[free] = np.repeat(run_label.astype(np.int32) + 1, end - start)
    return labels


class FloorMap:
    """The free nodes of one robot's base in one world state (see the module docstring).

    ``bounds`` (xmin, xmax, ymin, ymax) is the floor covered; ``check(state)`` says
    whether the robot at (x, y, yaw) keeps ``clearance`` from everything (a simulator
    query); ``parts`` are outlines containing the robot with its base at the origin,
    heading zero, ``exact_parts`` the ones it is exactly (its base box); ``obstacles`` everything else's outlines; ``turn_radius`` converts a heading
    change into metres for path lengths; ``heights`` is the robot's height range, for
    :meth:`widest_way`.
    """

    def __init__(self, bounds: tuple[float, float, float, float], resolution: float, headings: int,
                 clearance: float, check: Callable[[State], bool], parts: Iterable[Outline],
                 obstacles: Iterable[Outline], exact_parts: Iterable[Outline] = (),
                 turn_radius: float = 0.5, heights: tuple[float, float] = (0.0, math.inf)):
        if resolution <= 0 or headings < 1:
            raise ValueError("a floor map needs a positive resolution and at least one heading")
        self.resolution = float(resolution)
        self.headings = int(headings)
        self.clearance = float(clearance)
        self.heights = heights
        self._check = check
        self._turn = turn_radius * 2 * math.pi / self.headings
        r = self.resolution
        # Nodes on multiples of the resolution, so maps of one scene share their nodes.
        self.x0 = math.floor(bounds[0] / r) * r
        self.y0 = math.floor(bounds[2] / r) * r
        self.nx = int(math.ceil((bounds[1] - self.x0) / r)) + 1
        self.ny = int(math.ceil((bounds[3] - self.y0) / r)) + 1
        self.xs = self.x0 + r * np.arange(self.nx)
        self.ys = self.y0 + r * np.arange(self.ny)
        self.yaws = [-math.pi + k * 2 * math.pi / self.headings for k in range(self.headings)]
        self.obstacles = list(obstacles)
        self.checks = 0
        self.status = np.zeros((self.headings, self.nx, self.ny), np.int8)
        self._outline_pass(list(parts), list(exact_parts))
        # Component of each free node a search has visited whole (1, 2, ...; 0: not yet).
        self._component = np.zeros(self.status.shape, np.int32)
        self._labelled = 0
        self._complete_map = False

    # -- building ---------------------------------------------------------------------
    def _outline_pass(self, parts: list[Outline], exact_parts: list[Outline]) -> None:
        """Nodes decided from outlines (module docstring); the rest stay unknown.

        An exact part against an exact obstacle at its height is decided by their
        distance, which is the distance of the base position to their Minkowski
        difference. Any other pair marks the nodes where the two could come within the
        clearance as unknown, except a part lying inside an exact part's footprint
        against an obstacle at that exact part's height: it stays farther from the
        obstacle than the exact part, which decides.
        """
        c = self.clearance
        maybe = np.zeros(self.status.shape, bool)
        blocked = np.zeros(self.status.shape, bool)
        pairs = []
        for ob in self.obstacles:
            for part in parts:
                if part.z[0] - c > ob.z[1] or ob.z[0] > part.z[1] + c:
                    continue
                lo, hi = part.corners.min(axis=0), part.corners.max(axis=0)
                if any(_overlap(e.z, ob.z) and np.all(lo >= e.corners.min(axis=0) - 1e-9)
                       and np.all(hi <= e.corners.max(axis=0) + 1e-9) for e in exact_parts):
                    continue
                pairs.append((part, ob, False))
        for e in exact_parts:
            for ob in self.obstacles:
                if e.z[0] - c > ob.z[1] or ob.z[0] > e.z[1] + c:
                    continue
                pairs.append((e, ob, ob.exact and _overlap(e.z, ob.z)))
        # Every pair is decided at all headings at once, by half-planes: a point lies in a
        # Minkowski sum of convex polygons exactly when it lies below the sum of their
        # support functions along every edge normal of every summand (numpy over the
        # headings, instead of building each heading's polygon in Python).
        outer, inner = _disc(c, outside=True), _disc(c, outside=False)
        cs, sn = np.cos(self.yaws), np.sin(self.yaws)
        rot = np.stack([np.stack([cs, -sn], -1), np.stack([sn, cs], -1)], 1)   # (K, 2, 2)
        disc_normals = _normals(outer)
        for part, ob, decided in pairs:
            # Base positions b with (turned part + b) within c of the obstacle: the
            # obstacle plus the reflected turned part plus a disc of radius c; a 16-gon
            # around the disc gives a superset, one inside it a subset.
            turned = -np.einsum("vj,kij->kvi", part.corners, rot)                  # (K, V, 2)
            ob_normals = _normals(ob.corners)
            normals = np.concatenate([
                np.broadcast_to(ob_normals, (len(rot),) + ob_normals.shape),
                -np.einsum("vj,kij->kvi", _normals(part.corners), rot),
                np.broadcast_to(disc_normals, (len(rot),) + disc_normals.shape)], axis=1)
            support = (np.einsum("kmi,vi->kmv", normals, ob.corners).max(-1)
                       + np.einsum("kmi,kvi->kmv", normals, turned).max(-1))
            lo = ob.corners.min(axis=0) + turned.min(axis=(0, 1))
            hi = ob.corners.max(axis=0) + turned.max(axis=(0, 1))
            self._paint_all(maybe, normals, support + np.einsum("kmi,vi->kmv", normals, outer).max(-1),
                            lo + outer.min(axis=0), hi + outer.max(axis=0))
            if decided:
                self._paint_all(blocked, normals, support + np.einsum("kmi,vi->kmv", normals, inner).max(-1),
                                lo + inner.min(axis=0), hi + inner.max(axis=0))
        self.status[~maybe] = _FREE
        self.status[blocked] = _BLOCKED

    def _window(self, lo, hi) -> tuple[int, int, int, int] | None:
        """The index ranges (i0, i1, j0, j1) of the nodes in the box lo..hi (x, y), or
        None when it misses the map."""
        r = self.resolution
        i0 = max(0, int(math.floor((lo[0] - self.x0) / r)))
        i1 = min(self.nx, int(math.ceil((hi[0] - self.x0) / r)) + 1)
        j0 = max(0, int(math.floor((lo[1] - self.y0) / r)))
        j1 = min(self.ny, int(math.ceil((hi[1] - self.y0) / r)) + 1)
        return None if i0 >= i1 or j0 >= j1 else (i0, i1, j0, j1)

    def _paint(self, layer: np.ndarray, polygon: np.ndarray) -> None:
        """Mark the nodes inside the convex polygon (its edges included)."""
        window = self._window(polygon.min(axis=0), polygon.max(axis=0))
        if window is None:
            return
        i0, i1, j0, j1 = window
        layer[i0:i1, j0:j1] |= _fill(polygon, self.xs[i0:i1], self.ys[j0:j1])

    def _paint_all(self, layers: np.ndarray, normals: np.ndarray, support: np.ndarray,
                   lo: np.ndarray, hi: np.ndarray) -> None:
        """Mark, in every heading's layer, the nodes inside the convex polygon given as
        half-planes ``normals . p <= support`` (per heading), inside the box lo..hi."""
        window = self._window(lo, hi)
        if window is None:
            return
        i0, i1, j0, j1 = window
        xs, ys = self.xs[i0:i1], self.ys[j0:j1]
        inside = np.ones((len(normals), i1 - i0, j1 - j0), bool)
        for m in range(normals.shape[1]):
            nx, ny = normals[:, m, 0], normals[:, m, 1]
            inside &= (nx[:, None, None] * xs[None, :, None] + ny[:, None, None] * ys[None, None, :]
                       <= support[:, m, None, None] + 1e-9)
        layers[:, i0:i1, j0:j1] |= inside

    def _decide(self, node) -> int:
        """The status of ``node``, checked in the simulator if it is unknown."""
        status = self.status[node]
        if status == _UNKNOWN:
            self.checks += 1
            status = _FREE if self._check(self.state(node)) else _BLOCKED
            self.status[node] = status
        return status

    def _neighbours(self, k: int, i: int, j: int):
        for dk in (-1, 0, 1):
            kk = (k + dk) % self.headings
            for di in (-1, 0, 1):
                ii = i + di
                if not 0 <= ii < self.nx:
                    continue
                for dj in (-1, 0, 1):
                    jj = j + dj
                    if (dk or di or dj) and 0 <= jj < self.ny:
                        yield kk, ii, jj, dk, di, dj

    def _frontier(self) -> np.ndarray:
        """Unknown nodes next to a free one."""
        return _dilate(self.status == _FREE) & (self.status == _UNKNOWN)

    def _flood(self, seeds) -> None:
        """Check unknown nodes from ``seeds`` on, spreading through the free ones."""
        status = self.status
        queue = deque()
        queued = set()
        for node in seeds:
            node = tuple(int(v) for v in node)
            if status[node] == _UNKNOWN and node not in queued:
                queued.add(node)
                queue.append(node)
        while queue:
            node = queue.popleft()
            if self._decide(node) != _FREE:
                continue
            for kk, ii, jj, *_ in self._neighbours(*node):
                nb = (kk, ii, jj)
                if status[nb] == _UNKNOWN and nb not in queued:
                    queued.add(nb)
                    queue.append(nb)

    def _complete(self) -> None:
        """Decide every unknown node a free one reaches (a flood from the free space
        inwards) and label every component: what a search that would visit most of the
        map costs less as (the flood checks only the band around obstacles, in lattice
        order, and the labels are counted in arrays)."""
        self._flood(np.argwhere(self._frontier()))
        labels = _components(self.status == _FREE)
        # New numbers: a label handed out before never names another component.
        self._component = np.where(labels > 0, labels + self._labelled, 0).astype(np.int32)
        self._labelled += int(labels.max(initial=0))
        self._complete_map = True

    def _label(self, nodes) -> int:
        """Record ``nodes`` as one whole component; its label."""
        self._labelled += 1
        index = tuple(np.array(list(nodes)).T)
        self._component[index] = self._labelled
        return self._labelled

    # -- reading ----------------------------------------------------------------------
    def state(self, node) -> State:
        """The base pose (x, y, yaw) of a node (heading, x index, y index)."""
        k, i, j = node
        return (float(self.xs[i]), float(self.ys[j]), self.yaws[k])

    def covers(self, state: State) -> bool:
        """Whether ``state`` lies on the floor the map covers."""
        return (self.xs[0] <= state[0] <= self.xs[-1]) and (self.ys[0] <= state[1] <= self.ys[-1])

    def component(self, node) -> int:
        """The label of ``node``'s component once a search has visited it whole, else 0."""
        return int(self._component[node])

    def nearby(self, state: State, cells: int = 2, turns: int = 2) -> list[tuple[int, int, int]]:
        """The free nodes within ``cells`` lattice steps and ``turns`` headings of
        ``state``, nearest first (ties in lattice order), deciding unknown ones."""
        r = self.resolution
        fi, fj = (state[0] - self.x0) / r, (state[1] - self.y0) / r
        fk = (wrap_angle(state[2]) + math.pi) / (2 * math.pi / self.headings)
        nodes = []
        for di in range(-cells, cells + 2):
            i = int(math.floor(fi)) + di
            if not 0 <= i < self.nx:
                continue
            for dj in range(-cells, cells + 2):
                j = int(math.floor(fj)) + dj
                if not 0 <= j < self.ny:
                    continue
                for dk in range(-turns, turns + 2):
                    k = int(math.floor(fk)) + dk
                    dyaw = abs(fk - k) * 2 * math.pi / self.headings
                    nodes.append((math.hypot((fi - i) * r, (fj - j) * r) + dyaw * self._turn,
                                  (k % self.headings, i, j)))
        nodes.sort()
        return [n for _, n in nodes if self._decide(n) == _FREE]

    def path(self, starts: Sequence[tuple[int, int, int]], goals: Sequence[tuple[int, int, int]],
             goal_xy: tuple[float, float]) -> list[tuple[int, int, int]] | None:
        """A short lattice path from any of ``starts`` to any of ``goals`` (weighted A*:
        a feasible path is asked for, and the backend shortens it), or None (one start's
        component is then labelled searched). A move costs its length, a heading step
        ``turn_radius`` times its angle; unknown nodes are decided as the search reaches
        them."""
        r = self.resolution
        goal_set = set(goals)
        gx, gy = (goal_xy[0] - self.x0) / r, (goal_xy[1] - self.y0) / r
        gk = {k for k, _, _ in goals}
        K = self.headings

        # Heading steps from each heading to the nearest goal heading, times their cost.
        turn = [min((min(abs(k - q), K - abs(k - q)) for q in gk), default=0) * self._turn for k in range(K)]
        far = r if gk else 0.0

        def h(node):
            k, i, j = node
            return far * math.hypot(i - gx, j - gy) + turn[k]

        best = {s: 0.0 for s in starts}
        pops = 0
        parent: dict = {s: None for s in starts}
        # Ties go to the deeper node, and the heuristic counts twice: the search heads for
        # the goal instead of widening over equally good headings.
        heap = [(2 * h(s), 0.0, s) for s in sorted(starts)]
        heapq.heapify(heap)
        status = self.status
        steps = {}
        while heap:
            _, neg, node = heapq.heappop(heap)
            g = -neg if neg else 0.0
            if g > best[node] + 1e-12:
                continue
            pops += 1
            if pops == _LAZY_POPS and not self._complete_map:
                # A search this wide is likely to visit the whole component: finish the
                # map the cheaper way, then go on or stop by its labels.
                self._complete()
                labels = {int(self._component[s]) for s in starts}
                if not any(int(self._component[n]) in labels for n in goal_set):
                    return None
            if node in goal_set:
                out = []
                while node is not None:
                    out.append(node)
                    node = parent[node]
                return out[::-1]
            for kk, ii, jj, dk, di, dj in self._neighbours(*node):
                nb = (kk, ii, jj)
                if status[nb] != _FREE and (status[nb] != _UNKNOWN or self._decide(nb) != _FREE):
                    continue
                cost = steps.get((dk, di, dj))
                if cost is None:
                    cost = steps[(dk, di, dj)] = math.hypot(di * r, dj * r) + abs(dk) * self._turn
                ng = g + cost
                if ng < best.get(nb, math.inf) - 1e-12:
                    best[nb] = ng
                    parent[nb] = node
                    heapq.heappush(heap, (ng + 2 * h(nb), -ng, nb))
        # Every free node the start reaches was pushed: that is its whole component
        # (with several starts, perhaps several components, which stay unlabelled).
        if len(starts) == 1 and not self._complete_map:
            self._label(best)
        return None

    # -- explaining ---------------------------------------------------------------------
    def region(self, node) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) of the base positions in ``node``'s component (a
        free node), which is searched whole if no search has been."""
        if not self._component[node]:
            self.path([node], [], (0.0, 0.0))
        cells = np.argwhere((self._component == self._component[node]).any(axis=0))
        i0, j0 = cells.min(axis=0)
        i1, j1 = cells.max(axis=0)
        return (float(self.xs[i0]), float(self.xs[i1]), float(self.ys[j0]), float(self.ys[j1]))

    def widest_way(self, start: tuple[float, float], goal: tuple[float, float],
                   heights: tuple[float, float]) -> tuple[float, tuple[float, float]] | None:
        """Where a way from ``start`` to ``goal`` (x, y) is narrowest for a point moving
        between the obstacles that reach into ``heights``, on the widest such way: (the
        passage's width, its middle), or None when no way exists at all (one of them is
        walled in)."""
        from scipy import ndimage

        r = self.resolution
        blocked = np.zeros((self.nx, self.ny), bool)
        for ob in self.obstacles:
            if ob.z[0] <= heights[1] and heights[0] <= ob.z[1]:
                self._paint(blocked, ob.corners)
        clear = ndimage.distance_transform_edt(~blocked) * r
        s = self._cell(start)
        g = self._cell(goal)
        eight = np.ones((3, 3), int)

        def joined(t):
            lab, _ = ndimage.label(clear >= t, eight)
            return lab[s] > 0 and lab[s] == lab[g], lab

        if not joined(r / 2)[0]:
            return None
        levels = np.unique(clear[clear >= r / 2])
        lo, hi = 0, len(levels) - 1        # joined at levels[lo]; find the last level that is
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if joined(levels[mid])[0]:
                lo = mid
            else:
                hi = mid - 1
        t = levels[lo]
        if lo + 1 >= len(levels):
            return 2 * t, start
        _, above = joined(levels[lo + 1])
        a = ndimage.distance_transform_edt(above != above[s])
        b = ndimage.distance_transform_edt(above != above[g])
        _, at = joined(t)
        pinch = (at == at[s]) & (clear < levels[lo + 1])
        score = np.where(pinch, np.maximum(a, b), np.inf)
        i, j = np.unravel_index(int(np.argmin(score)), score.shape)
        return 2 * t, (float(self.xs[i]), float(self.ys[j]))

    def _cell(self, xy) -> tuple[int, int]:
        r = self.resolution
        i = min(self.nx - 1, max(0, int(round((xy[0] - self.x0) / r))))
        j = min(self.ny - 1, max(0, int(round((xy[1] - self.y0) / r))))
        return i, j
