"""Seeded scenes for the evaluation grid (Table 11's obstacle levels).

:func:`generate_scene` takes the paper's Figure 2 layout (the shipped
``table2-scene.yaml``: the robot between two tables, three objects on ``table01``) and puts
``obstacles`` random fixed boxes and cylinders on **each** table, the way section 5.2
places them on both the pick and the place table.

What it keeps free, and why
---------------------------
An obstacle is rejected (and redrawn) when its footprint

* leaves the table top, or touches another obstacle or any object's initial footprint
  (the start poses must stay collision-free, or every check fails trivially);
* enters a **keep-clear zone**. The zones are what keeps at least one solution of the
  cell free, so an obstacle level makes the search harder without making the cell
  infeasible:

  - around each *target* object (the objects the skeletons pick: ``object03`` and
    ``object01`` by default): a disc of :data:`HAND_CLEARANCE` radius, for the open
    fingers and the lift, and a corridor of the same half-width from the object to the
    nearest table edge, for the approach, the pre-grasp back-off and the forearm behind
    the hand. The base ring around the object always has a candidate facing that edge
    (8 or 16 angles include the four axis directions), so that approach stays reachable;
  - on the place table: ``placements`` cells of the placement grid (the near row, the
    most central cells at least :data:`PLACEMENT_GAP` apart, so two placed objects and the
    hand placing the second do not touch), each with the same disc and corridor.

Everything else of each table is fair game, including the other placement cells and the
other sides of the targets: obstacles there remove candidates and force backtracking.
Nothing here proves a cell feasible (that is the solver's job); the bench labels each cell
by the verdicts it gets. With ``keep_clear=False`` the zones are dropped (only the start
poses stay free), which can make a cell infeasible on purpose.

Infeasible by construction
--------------------------
:func:`infeasible_scene` builds the paper's layout changed so that no solution exists, in
one of the ways of :data:`INFEASIBLE_KINDS`, each failing at a different point of the
skeleton: the first pick, the first place, the second place (P2). The proofs are
geometric, not sampled: they hold for every candidate of D1 and D2 (the bench labels each
cell by its verdicts and flags a feasible one).

Determinism: each table draws from its own ``random.Random`` seeded with a string (Python
hashes a str seed with SHA-512, the same in every process), and obstacles are drawn one
after another, so the first 3 obstacles of a 6-obstacle scene are those of the 3-obstacle
scene with the same seed: O3 adds to O2 rather than reshuffling it.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from itertools import combinations

from skelcsp.schemas.scene import Body, Plane, Scene

__all__ = ["generate_scene", "infeasible_scene", "keep_clear_zones", "Zone", "OBSTACLE_LEVELS",
           "INFEASIBLE_KINDS", "footprint_radius", "HAND_CLEARANCE", "PLACEMENT_GAP", "save_scene"]

#: Table 11: obstacles on each table.
OBSTACLE_LEVELS = {"O1": 0, "O2": 3, "O3": 6}

#: Half the Panda hand's span across its closing direction (its link is 0.2 m across)
#: plus 2 cm: an obstacle this far from the approach line misses the hand.
HAND_CLEARANCE = 0.12
#: Lateral distance between two kept placement cells: a hand (0.1 m half-span) placing
#: one object next to another (0.025 m half-width) must not touch it.
PLACEMENT_GAP = 0.25
#: Gap between an obstacle and an object's or another obstacle's footprint.
BODY_GAP = 0.02
#: How far inside the table edge an obstacle's footprint must stay.
EDGE_MARGIN = 0.01
#: The obstacles of the hand-made O2/O3 scenes: 6 cm boxes and cylinders, 15 cm tall.
OBSTACLE_SHAPES = (("box", (0.06, 0.06, 0.15)), ("box", (0.06, 0.06, 0.15)), ("cylinder", (0.06, 0.15)))
MAX_TRIES = 5000

#: Scenes infeasible by construction: kind -> why no solution exists.
INFEASIBLE_KINDS = {
    "boxed-object": "four posts stand at the corners of object03, taller than it and 2 cm from it: "
                    "every grasp's palm (0.2 m across) hits one",
    "closed-table": "table02 is shut in a box (four walls and a lid) with room for the objects: "
                    "they fit inside, no arm reaches in",
    "one-place": "obstacles fill every placement cell of table02 but one: the first object fits, "
                 "the second (skeleton P2) has nowhere to go",
}
#: The posts of ``boxed-object``: cylinders this wide and tall.
POST_SIZE = (0.04, 0.15)


@dataclass(frozen=True)
class Zone:
    """A keep-clear region on one plane, in the plane's own frame (u along its size[0]).

    A disc (``radius`` > 0, centre ``u0, v0``) or an axis-aligned rectangle
    ``[u0, u1] x [v0, v1]``. ``why`` says what it protects."""

    plane: str
    u0: float
    v0: float
    u1: float = 0.0
    v1: float = 0.0
    radius: float = 0.0
    why: str = ""

    def hits(self, u: float, v: float, r: float) -> bool:
        """Whether a disc footprint of radius ``r`` at (u, v) enters the zone."""
        if self.radius > 0:
            return math.hypot(u - self.u0, v - self.v0) < self.radius + r
        du = max(self.u0 - u, 0.0, u - self.u1)
        dv = max(self.v0 - v, 0.0, v - self.v1)
        return math.hypot(du, dv) < r


def footprint_radius(body: Body) -> float:
    """Radius of a disc that covers the body's footprint whatever its yaw (conservative)."""
    hx, hy = body.half_extent_xy()
    return hx if body.shape == "cylinder" else math.hypot(hx, hy)


def _to_plane(plane: Plane, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(plane.yaw), math.sin(plane.yaw)
    dx, dy = x - plane.center[0], y - plane.center[1]
    return (c * dx + s * dy, -s * dx + c * dy)


def _to_world(plane: Plane, u: float, v: float) -> tuple[float, float]:
    c, s = math.cos(plane.yaw), math.sin(plane.yaw)
    return (plane.center[0] + c * u - s * v, plane.center[1] + s * u + c * v)


def _edges(plane: Plane, u: float, v: float) -> dict[str, float]:
    """Distance from (u, v) to each edge of the plane, by edge name."""
    hx, hy = plane.size[0] / 2, plane.size[1] / 2
    return {"+u": hx - u, "-u": hx + u, "+v": hy - v, "-v": hy + v}


def _facing_edge(plane: Plane, x: float, y: float) -> str:
    """The plane edge whose outward normal points most towards the world point (x, y)."""
    u, v = _to_plane(plane, x, y)
    hx, hy = plane.size[0] / 2, plane.size[1] / 2
    # Normalise by the half-sizes so a long table's side is not favoured by its length.
    scores = {"+u": u / hx, "-u": -u / hx, "+v": v / hy, "-v": -v / hy}
    return max(scores, key=lambda k: (scores[k], k))


def _approach(plane: Plane, name: str, u: float, v: float, edge: str, why: str) -> list[Zone]:
    """A disc around (u, v) and a corridor from it across ``edge`` of the plane."""
    hx, hy = plane.size[0] / 2, plane.size[1] / 2
    w = HAND_CLEARANCE
    if edge == "+u":
        rect = (u, v - w, hx + w, v + w)
    elif edge == "-u":
        rect = (-hx - w, v - w, u, v + w)
    elif edge == "+v":
        rect = (u - w, v, u + w, hy + w)
    else:
        rect = (u - w, -hy - w, u + w, v)
    return [Zone(name, u, v, radius=w, why=f"{why}: hand around it"),
            Zone(name, *rect, why=f"{why}: approach across the {edge} edge")]


def _placement_cells(scene: Scene, plane_name: str, body: Body, n: int, edge: str) -> list[tuple[float, float]]:
    """The ``n`` placement-grid cells to keep free, in plane coordinates: in the grid row
    nearest ``edge``, as central as possible, pairwise at least PLACEMENT_GAP apart."""
    # The grid is the compiler's own sampler, so the kept cells are real candidates.
    from skelcsp.compiler import placement_grid

    plane = scene.planes[plane_name]
    cells = [_to_plane(plane, c.rel.xyz[0], c.rel.xyz[1])
             for c in placement_grid(scene.sampling.resolved("placement"), plane, plane_name, body, 0.0)]
    if not cells:
        raise ValueError(f"the placement grid of {plane_name} is empty: nothing to keep free")
    nearest = min(_edges(plane, *c)[edge] for c in cells)
    row = [c for c in cells if _edges(plane, *c)[edge] <= nearest + 1e-6]
    along = 1 if edge in ("+u", "-u") else 0   # the coordinate that varies along the row
    best = None
    for combo in combinations(row, n):
        if all(abs(a[along] - b[along]) >= PLACEMENT_GAP - 1e-9 for a, b in combinations(combo, 2)):
            key = (max(abs(c[along]) for c in combo), sum(abs(c[along]) for c in combo), combo)
            best = key if best is None or key < best else best
    if best is None:
        raise ValueError(f"cannot keep {n} placement cells of {plane_name} free, "
                         f"{PLACEMENT_GAP} m apart, in its row of {len(row)} cells nearest the {edge} edge")
    return list(best[2])


def keep_clear_zones(scene: Scene, *, targets: tuple[str, ...] = ("object03", "object01"),
                     place_on: str = "table02", placements: int = 2) -> list[Zone]:
    """The keep-clear zones of ``scene`` (see the module docstring)."""
    zones: list[Zone] = []
    for name in targets:
        body = scene.objects.get(name)
        if body is None:
            raise ValueError(f"target {name!r} is not an object of the scene")
        if body.on is None:
            raise ValueError(f"target {name!r} must stand `on` a plane")
        plane = scene.planes[body.on]
        u, v = _to_plane(plane, *body.xy)
        # The shortest reach over the table: the least arm over obstacles' heads.
        edges = _edges(plane, u, v)
        edge = min(edges, key=lambda k: (edges[k], k))
        zones += _approach(plane, body.on, u, v, edge, f"pick {name}")
    if placements > 0:
        if place_on not in scene.planes:
            raise ValueError(f"place table {place_on!r} is not a plane of the scene")
        plane = scene.planes[place_on]
        # The side facing where the robot starts: placing from the aisle between the
        # tables, the way the Figure 2 layout is meant to be worked.
        robot = next(iter(scene.robots.values()))
        edge = _facing_edge(plane, robot.base[0], robot.base[1])
        # Any object sizes the grid's z only; the cells' xy are the same for all.
        body = scene.objects[targets[0]] if targets else next(iter(scene.objects.values()))
        for i, (u, v) in enumerate(_placement_cells(scene, place_on, body, placements, edge)):
            zones += _approach(plane, place_on, u, v, edge, f"placement cell {i + 1}")
    return zones


def _base_scene() -> Scene:
    from skelcsp.schemas.load import builtin, load_scene

    return load_scene(builtin("examples/table2-scene.yaml"))


def generate_scene(obstacles: int, *, seed: int, domain: str = "D1", base: Scene | None = None,
                   targets: tuple[str, ...] = ("object03", "object01"), place_on: str = "table02",
                   placements: int = 2, keep_clear: bool = True) -> Scene:
    """A scene with ``obstacles`` obstacles on each plane of ``base`` (default: the paper's
    Figure 2 layout), sampling preset ``domain`` (``"D1"`` or ``"D2"``).

    The same arguments give the same scene in every process. Raises ``ValueError`` if the
    arguments are bad or the obstacles do not fit.
    """
    if not isinstance(obstacles, int) or obstacles < 0:
        raise ValueError(f"obstacles must be a non-negative integer, got {obstacles!r}")
    if domain not in ("D1", "D2"):
        raise ValueError(f"domain must be D1 or D2, got {domain!r}")
    base = base or _base_scene()
    data = base.model_dump(mode="json", exclude_none=True)
    data["obstacles"] = {}
    data["sampling"] = {**data.get("sampling", {}), "preset": domain}
    scene = Scene.model_validate(data)
    zones = keep_clear_zones(scene, targets=targets, place_on=place_on, placements=placements) if keep_clear else []
    placed: dict[str, Body] = {}
    for plane_name in sorted(scene.planes):
        plane = scene.planes[plane_name]
        rng = random.Random(f"skelcsp-scenegen:{seed}:{plane_name}")
        taken = [(_to_plane(plane, *scene.body_center(n)[:2]), footprint_radius(b))
                 for n, b in scene.objects.items() if b.on == plane_name or b.xyz is not None]
        for i in range(obstacles):
            shape, size = OBSTACLE_SHAPES[i % len(OBSTACLE_SHAPES)]
            yaw = rng.uniform(0.0, math.pi / 2) if shape == "box" else 0.0
            probe = Body(shape=shape, size=size, on=plane_name, xy=(0.0, 0.0))
            r = footprint_radius(probe)
            hx, hy = plane.size[0] / 2 - r - EDGE_MARGIN, plane.size[1] / 2 - r - EDGE_MARGIN
            if hx < 0 or hy < 0:
                raise ValueError(f"plane {plane_name} is too small for an obstacle")
            for _ in range(MAX_TRIES):
                u, v = rng.uniform(-hx, hx), rng.uniform(-hy, hy)
                if any(math.hypot(u - c[0], v - c[1]) < r + cr + BODY_GAP for c, cr in taken):
                    continue
                if any(z.plane == plane_name and z.hits(u, v, r) for z in zones):
                    continue
                break
            else:
                raise ValueError(f"could not place obstacle {i + 1} of {obstacles} on {plane_name} "
                                 f"in {MAX_TRIES} tries: the table is too full")
            x, y = _to_world(plane, u, v)
            name = f"{plane_name}_obs{i + 1}"
            placed[name] = Body(shape=shape, size=size, on=plane_name, xy=(round(x, 4), round(y, 4)),
                                yaw=round(yaw + plane.yaw, 4) if shape == "box" else 0.0)
            taken.append(((u, v), r))
    data["obstacles"] = {n: b.model_dump(mode="json", exclude_none=True) for n, b in placed.items()}
    return Scene.model_validate(data)


def save_scene(scene: Scene, path: str, comment: str = "") -> None:
    """Write ``scene`` as the YAML that ``skelcsp check --scene`` reads (a ``#`` comment first)."""
    import yaml

    with open(path, "w", encoding="utf-8") as fh:
        if comment:
            fh.write(f"# {comment}\n")
        yaml.safe_dump(scene.model_dump(mode="json", exclude_none=True), fh, sort_keys=False)


def infeasible_scene(kind: str, *, domain: str = "D1", base: Scene | None = None, target: str = "object03",
                     place_on: str = "table02") -> Scene:
    """The paper's layout (or ``base``), sampling preset ``domain``, made infeasible the
    way ``kind`` (a key of :data:`INFEASIBLE_KINDS`) says. Raises ``ValueError`` on a bad
    kind or domain."""
    if kind not in INFEASIBLE_KINDS:
        raise ValueError(f"unknown infeasible kind {kind!r}; expected one of {', '.join(INFEASIBLE_KINDS)}")
    if domain not in ("D1", "D2"):
        raise ValueError(f"domain must be D1 or D2, got {domain!r}")
    base = base or _base_scene()
    data = base.model_dump(mode="json", exclude_none=True)
    data["sampling"] = {**data.get("sampling", {}), "preset": domain}
    scene = Scene.model_validate(data)
    obstacles = dict(data.get("obstacles", {}))
    if kind == "boxed-object":
        body = scene.objects[target]
        x, y, _ = scene.body_center(target)
        hx, hy = body.half_extent_xy()
        # Centres 2 cm off each corner, along the diagonal: clear of the object, inside
        # the span of any hand whose fingers reach it.
        off = POST_SIZE[0] / 2 + 0.02 / math.sqrt(2)
        for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
            c, s_ = math.cos(body.yaw), math.sin(body.yaw)
            u, v = sx * (hx + off), sy * (hy + off)
            obstacles[f"post{i + 1}"] = {"shape": "cylinder", "size": list(POST_SIZE), "on": body.on,
                                         "xy": [round(x + c * u - s_ * v, 4), round(y + s_ * u + c * v, 4)]}
    elif kind == "closed-table":
        plane = scene.planes[place_on]
        tallest = max(b.height for b in scene.objects.values())
        t = 0.02  # wall and lid thickness
        inner = plane.height + tallest + 0.05  # the lid's underside
        hu, hv = plane.size[0] / 2, plane.size[1] / 2
        c, s_ = math.cos(plane.yaw), math.sin(plane.yaw)

        def panel(name, u, v, du, dv, z, dz):
            x, y = plane.center[0] + c * u - s_ * v, plane.center[1] + s_ * u + c * v
            obstacles[name] = {"shape": "box", "size": [du, dv, dz], "xyz": [round(x, 4), round(y, 4), round(z, 4)],
                               "yaw": plane.yaw}

        wall_z, wall_h = (plane.height + inner) / 2, inner - plane.height
        panel("wall_u_plus", hu - t / 2, 0.0, t, 2 * hv, wall_z, wall_h)
        panel("wall_u_minus", -hu + t / 2, 0.0, t, 2 * hv, wall_z, wall_h)
        panel("wall_v_plus", 0.0, hv - t / 2, 2 * hu - 2 * t, t, wall_z, wall_h)
        panel("wall_v_minus", 0.0, -hv + t / 2, 2 * hu - 2 * t, t, wall_z, wall_h)
        panel("lid", 0.0, 0.0, 2 * hu, 2 * hv, inner + t / 2, t)
    else:  # one-place
        plane = scene.planes[place_on]
        body = scene.objects[target]
        robot = next(iter(scene.robots.values()))
        keep = _placement_cells(scene, place_on, body, 1, _facing_edge(plane, robot.base[0], robot.base[1]))[0]
        from skelcsp.compiler import placement_grid

        for i, cand in enumerate(placement_grid(scene.sampling.resolved("placement"), plane, place_on, body, 0.0)):
            u, v = _to_plane(plane, cand.rel.xyz[0], cand.rel.xyz[1])
            if math.hypot(u - keep[0], v - keep[1]) < 1e-6:
                continue
            shape, size = OBSTACLE_SHAPES[0]
            obstacles[f"{place_on}_fill{i + 1}"] = {"shape": shape, "size": list(size), "on": place_on,
                                                    "xy": [round(cand.rel.xyz[0], 4), round(cand.rel.xyz[1], 4)]}
    data["obstacles"] = obstacles
    return Scene.model_validate(data)
