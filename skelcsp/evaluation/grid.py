"""The evaluation grid of section 5.2: its cells, configurations and runs.

The grid is skeletons P1/P2 (Table 9) x domain sets D1/D2 (Table 10) x obstacle levels
O1/O2/O3 (Table 11), each cell a scene from :mod:`skelcsp.evaluation.scenegen`, run over several
seeds for every solver configuration that Figures 9-13 compare. A configuration that
appears in several figures (the paper's own one appears in all five) runs once per cell
and seed.

Beyond the paper: Figure 14 sets skelcsp's own method (the ``skelcsp`` preset) against
the paper's and its two baselines, Figure 15 takes skelcsp's search apart one switch at
a time, and **infeasible cells** (scenes infeasible by construction, see
:func:`skelcsp.evaluation.scenegen.infeasible_scene`) measure what proving infeasibility
costs; only the configurations of Figures 14 and 15 run on them.

Nothing here imports the solver until a configuration's options are asked for, so the
command line's parser stays light.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Cell", "Config", "RunSpec", "CONFIGS", "FIGURES", "DEFAULT_FIGURES", "SKELCSP_FIGURES",
           "SKELETONS", "DOMAINS", "OBSTACLES", "INFEASIBLE", "METRICS", "RATIO_METRICS", "PAPER_SPEEDUP",
           "QUICK", "DEFAULT_SEEDS", "DEFAULT_TIMEOUT", "select_cells", "dedup_configs", "build_plan"]

#: Table 9: the skeletons, shipped with skelcsp.
SKELETONS = {"P1": "examples/table2.yaml", "P2": "examples/p2.yaml"}
#: Table 10: sampling presets.
DOMAINS = ("D1", "D2")
#: Table 11: obstacles on each table (same numbers as skelcsp.evaluation.scenegen.OBSTACLE_LEVELS,
#: repeated here so building the parser imports nothing heavy).
OBSTACLES = {"O1": 0, "O2": 3, "O3": 6}
#: Infeasible cells: kind (skelcsp.evaluation.scenegen.INFEASIBLE_KINDS, repeated for the same
#: reason) -> the skeletons it makes infeasible. They take the paper's layout, D1, no
#: random obstacles.
INFEASIBLE = {"boxed-object": ("P1", "P2"), "closed-table": ("P1", "P2"), "one-place": ("P2",)}
INFEASIBLE_DOMAIN = "D1"

#: Every configuration the figures compare: name -> (preset, overrides).
CONFIGS: dict[str, tuple[str, dict]] = {
    "paper": ("paper", {}),
    "no-preprocessing": ("paper", {"preprocessing": False}),
    "mrv": ("paper", {"ordering": "mrv"}),
    "degree": ("paper", {"ordering": "degree"}),
    "random": ("paper", {"ordering": "random"}),
    "no-constraint-ordering": ("paper", {"constraint_ordering": False}),
    "pose-fc": ("paper", {"propagation": "pose-fc"}),
    "fc": ("paper", {"propagation": "fc"}),
    "ac": ("paper", {"propagation": "ac"}),
    "no-propagation": ("paper", {"propagation": "none"}),
    "lozano-perez": ("lozano-perez", {}),
    "lagriffoul": ("lagriffoul", {}),
    "skelcsp": ("skelcsp", {}),
    "skelcsp-group": ("skelcsp", {"path_checks": "group"}),
    "skelcsp-on-bind": ("skelcsp", {"path_checks": "on-bind"}),
    "skelcsp-no-backjumping": ("skelcsp", {"backjumping": False}),
    "skelcsp-no-nogoods": ("skelcsp", {"nogoods": False}),
    "skelcsp-full-fc": ("skelcsp", {"propagation": "pose-fc"}),
    "skelcsp-paper-ordering": ("skelcsp", {"ordering": "paper"}),
}

#: Figure -> title, series [(label in the figure, configuration)], the paper's finding
#: in words, and its order of the series, fastest first.
FIGURES: dict[int, dict] = {
    9: {"title": "preprocessing", "series": [("with preprocessing", "paper"), ("without", "no-preprocessing")],
        "finding": "search with preprocessing is faster than without",
        "order": ["with preprocessing", "without"]},
    10: {"title": "variable ordering",
         "series": [("ours", "paper"), ("MRV", "mrv"), ("DH", "degree"), ("random", "random")],
         "finding": "ours fastest, then MRV, DH, random", "order": ["ours", "MRV", "DH", "random"]},
    11: {"title": "constraint ordering",
         "series": [("with constraint ordering", "paper"), ("without", "no-constraint-ordering")],
         "finding": "with constraint ordering is faster than without",
         "order": ["with constraint ordering", "without"]},
    12: {"title": "constraint propagation",
         "series": [("pose-only FC (ours)", "pose-fc"), ("FC", "fc"), ("AC", "ac"), ("none", "no-propagation")],
         "finding": "pose-only FC fastest, then FC, AC, none",
         "order": ["pose-only FC (ours)", "FC", "AC", "none"]},
    13: {"title": "comparison with previous methods",
         "series": [("ours", "paper"), ("Lozano-Perez (MRV + AC)", "lozano-perez"),
                    ("Lagriffoul (action order + pose FC)", "lagriffoul")],
         "finding": "ours fastest, then Lagriffoul, Lozano-Perez; 1.4x-6.0x faster than both",
         "order": ["ours", "Lagriffoul (action order + pose FC)", "Lozano-Perez (MRV + AC)"]},
    14: {"title": "skelcsp against the paper's method and its baselines",
         "series": [("skelcsp", "skelcsp"), ("paper", "paper"), ("Lozano-Perez", "lozano-perez"),
                    ("Lagriffoul", "lagriffoul")],
         "finding": "(not in the paper) skelcsp plans only the paths its solution needs and is the fastest",
         "order": ["skelcsp", "paper", "Lagriffoul", "Lozano-Perez"], "reference": "skelcsp"},
    15: {"title": "skelcsp's search, one switch at a time",
         "series": [("skelcsp", "skelcsp"), ("paths at group end", "skelcsp-group"),
                    ("paths on binding", "skelcsp-on-bind"), ("no backjumping", "skelcsp-no-backjumping"),
                    ("no nogoods", "skelcsp-no-nogoods"), ("full forward checking", "skelcsp-full-fc"),
                    ("paper's ordering", "skelcsp-paper-ordering")],
         "finding": "(not in the paper) each switch of the skelcsp preset saves path checks or time",
         "order": ["skelcsp", "full forward checking", "paths at group end", "no nogoods", "no backjumping",
                   "paths on binding", "paper's ordering"],
         "reference": "skelcsp"},
}
#: The figures about skelcsp itself: their configurations also run on the infeasible cells.
SKELCSP_FIGURES = (14, 15)
#: What ``skelcsp bench`` runs without ``--figures``: Figure 15's ablation only on request.
DEFAULT_FIGURES = (9, 10, 11, 12, 13, 14)
PAPER_SPEEDUP = (1.4, 6.0)

#: Figures of each run, in the order tables print them.
METRICS = ("path_checks", "pose_checks", "cache_hits", "nodes", "backtracks", "seconds")
RATIO_METRICS = ("path_checks", "seconds")

#: ``--quick``: the smallest grid that still shows every figure's configurations on an
#: empty and a cluttered scene, and skelcsp's on an infeasible one.
QUICK = {"skeletons": ("P1",), "domains": ("D1",), "obstacles": ("O1", "O3"), "infeasible": ("boxed-object",),
         "seeds": (0, 1), "timeout": 20.0}
DEFAULT_SEEDS = (0, 1, 2)
DEFAULT_TIMEOUT = 60.0
#: Seconds a worker may take beyond the search timeout (interpreter start, imports, scene

@dataclass(frozen=True, order=True)
class Cell:
    """One problem instance of the grid: skeleton, domain set, obstacle level, and for an
    infeasible cell the kind of scene (a key of :data:`INFEASIBLE`)."""

    skeleton: str
    domain: str
    obstacles: str
    infeasible: str = ""

    @property
    def name(self) -> str:
        if self.infeasible:
            return f"{self.skeleton}-{self.domain}-{self.infeasible}"
        return f"{self.skeleton}-{self.domain}-{self.obstacles}"

    @property
    def n_obstacles(self) -> int:
        return OBSTACLES[self.obstacles]


@dataclass(frozen=True)
class Config:
    """A distinct solver configuration; ``aliases`` are the other names that resolved to
    the same options (``pose-fc`` is ``paper``)."""

    name: str
    preset: str
    overrides: tuple = ()
    aliases: tuple = ()

    def options(self, **extra):
        from skelcsp.compiler import options_from

        return options_from(self.preset, **dict(self.overrides), **extra)


@dataclass(frozen=True)
class RunSpec:
    """One run: a cell, a configuration and a seed."""

    cell: Cell
    config: Config
    seed: int


def select_cells(skeletons=tuple(SKELETONS), domains=DOMAINS, obstacles=tuple(OBSTACLES),
                 infeasible=()) -> list[Cell]:
    """The cells of the grid, in the paper's order (P, then D, then O), then the
    infeasible cells of the chosen kinds for the chosen skeletons."""
    cells = [Cell(p, d, o) for p in SKELETONS if p in skeletons for d in DOMAINS if d in domains
             for o in OBSTACLES if o in obstacles]
    cells += [Cell(p, INFEASIBLE_DOMAIN, "O1", kind) for kind in INFEASIBLE if kind in infeasible
              for p in SKELETONS if p in skeletons and p in INFEASIBLE[kind]]
    return cells


def _options_key(preset: str, overrides: dict) -> tuple:
    from skelcsp.compiler import options_from

    o = options_from(preset, **overrides)
    return (o.ordering, o.propagation, o.preprocessing, o.constraint_ordering, o.path_checks, o.backjumping,
            o.nogoods)


def dedup_configs(figures=tuple(FIGURES), key=_options_key) -> tuple[list[Config], dict[str, str]]:
    """The distinct configurations the chosen figures need, and name -> canonical name.

    Two names whose options are equal (``key``) are one configuration, named after the
    first in CONFIGS order; the paper's preset thus runs once, whatever figures ask."""
    wanted = {name for f in figures for _, name in FIGURES[f]["series"]}
    canonical: dict[str, str] = {}
    by_key: dict[tuple, str] = {}
    for name, (preset, overrides) in CONFIGS.items():
        k = key(preset, overrides)
        canonical[name] = by_key.setdefault(k, name)
    configs: dict[str, Config] = {}
    for name in CONFIGS:
        if name not in wanted:
            continue
        c = canonical[name]
        preset, overrides = CONFIGS[c]
        previous = configs.get(c)
        aliases = (previous.aliases if previous else ()) + ((name,) if name != c else ())
        configs[c] = Config(c, preset, tuple(sorted(overrides.items())), aliases)
    return list(configs.values()), canonical


def _skelcsp_configs() -> set[str]:
    return {name for f in SKELCSP_FIGURES for _, name in FIGURES[f]["series"]}


def build_plan(cells: list[Cell], configs: list[Config], seeds) -> list[RunSpec]:
    """Every run, seed-major: an interrupted bench has covered all cells for its first
    seeds rather than all seeds of its first cells. An infeasible cell runs only the
    configurations of Figures 14 and 15."""
    mine = _skelcsp_configs()
    return [RunSpec(cell, config, seed) for seed in seeds for cell in cells for config in configs
            if not cell.infeasible or config.name in mine or mine & set(config.aliases)]

