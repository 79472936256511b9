"""``skelcsp bench``: the evaluation grid of section 5.2 (Tables 9-11, Figures 9-13).

The grid is skeletons P1/P2 (Table 9) x domain sets D1/D2 (Table 10) x obstacle levels
O1/O2/O3 (Table 11), each cell a scene from :mod:`skelcsp.evaluation.scenegen`, run over several
seeds for every solver configuration that Figures 9-13 compare. A configuration that
appears in several figures (the paper's own one appears in all five) runs once per cell
and seed.

Each run is its own ``python -m skelcsp.evaluation.bench`` process, for two reasons: OMPL seeds its
generator once per process (see ``skelcsp.backends._motion``), so only a fresh process
makes a run's paths depend on its seed alone; and a run stuck inside a C++ planner can be
killed at its deadline without taking the bench down. The seed drives the scene's
obstacles, the backend's IK restarts and planner, and random variable ordering.

Figures: deterministic counts first (path checks above all: a path check is a motion
plan, the dominant cost; they do not depend on machine load), search seconds second. A
run that hits the timeout is reported as timed out and its figures as lower bounds.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import subprocess
import sys
import threading
import time
from collections import Counter
from dataclasses import dataclass

__all__ = ["Cell", "Config", "RunSpec", "CONFIGS", "FIGURES", "SKELETONS", "DOMAINS",
           "OBSTACLES", "METRICS", "select_cells", "dedup_configs", "build_plan", "aggregate",
           "ratios", "cell_labels", "summary", "run_plan"]



#: Table 9: the skeletons, shipped with skelcsp.
SKELETONS = {"P1": "examples/table2.yaml", "P2": "examples/p2.yaml"}
#: Table 10: sampling presets.
DOMAINS = ("D1", "D2")
#: Table 11: obstacles on each table (same numbers as skelcsp.evaluation.scenegen.OBSTACLE_LEVELS,
#: repeated here so building the parser imports nothing heavy).
OBSTACLES = {"O1": 0, "O2": 3, "O3": 6}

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
}
PAPER_SPEEDUP = (1.4, 6.0)

#: Figures of each run, in the order tables print them.
METRICS = ("path_checks", "pose_checks", "cache_hits", "nodes", "backtracks", "seconds")
RATIO_METRICS = ("path_checks", "seconds")

#: ``--quick``: the smallest grid that still shows every figure's configurations on an
#: empty and a cluttered scene.
QUICK = {"skeletons": ("P1",), "domains": ("D1",), "obstacles": ("O1", "O3"), "seeds": (0, 1), "timeout": 20.0}
DEFAULT_SEEDS = (0, 1, 2)
DEFAULT_TIMEOUT = 60.0
#: Seconds a worker may take beyond the search timeout (interpreter start, imports, scene
#: and robot loading) before it is killed and counted as timed out.
GRACE = 60.0


# -- the grid --------------------------------------------------------------------------
@dataclass(frozen=True, order=True)
class Cell:
    """One problem instance of the grid: skeleton, domain set, obstacle level."""

    skeleton: str
    domain: str
    obstacles: str

    @property
    def name(self) -> str:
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
    cell: Cell
    config: Config
    seed: int


def select_cells(skeletons=tuple(SKELETONS), domains=DOMAINS, obstacles=tuple(OBSTACLES)) -> list[Cell]:
    """The cells of the grid, in the paper's order (P, then D, then O)."""
    return [Cell(p, d, o) for p in SKELETONS if p in skeletons for d in DOMAINS if d in domains
            for o in OBSTACLES if o in obstacles]


def _options_key(preset: str, overrides: dict) -> tuple:
    from skelcsp.compiler import options_from

    o = options_from(preset, **overrides)
    return (o.ordering, o.propagation, o.preprocessing, o.constraint_ordering)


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


def build_plan(cells: list[Cell], configs: list[Config], seeds) -> list[RunSpec]:
    """Every run, seed-major: an interrupted bench has covered all cells for its first
    seeds rather than all seeds of its first cells."""
    return [RunSpec(cell, config, seed) for seed in seeds for cell in cells for config in configs]


# -- running ---------------------------------------------------------------------------
def _worker_env() -> dict:
    env = dict(os.environ)
    # Parallel jobs must not also spread each run over every core (numpy's BLAS would).
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env[var] = "1"
    return env


def _spec_json(spec: RunSpec, backend: str, timeout: float) -> str:
    return json.dumps({"skeleton": spec.cell.skeleton, "domain": spec.cell.domain,
                       "obstacles": spec.cell.n_obstacles, "seed": spec.seed, "preset": spec.config.preset,
                       "overrides": dict(spec.config.overrides), "backend": backend, "timeout": timeout})


def run_one(spec: RunSpec, backend: str, timeout: float, procs: set, lock: threading.Lock,
            stop: threading.Event | None = None) -> dict | None:
    """Run one check in a fresh process and return its record: the cell, configuration
    and seed, ``status`` (feasible, infeasible, timeout, error), the solver's ``stats``,
    ``setup_seconds`` and ``process_seconds``. None if ``stop`` was set before it began."""
    started = time.perf_counter()
    if stop is not None and stop.is_set():
        return None
    proc = subprocess.Popen([sys.executable, "-m", "skelcsp.evaluation.bench"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_worker_env())
    with lock:
        procs.add(proc)
    try:
        out, err = proc.communicate(_spec_json(spec, backend, timeout), timeout=timeout + GRACE)
        killed = False
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        killed = True
    finally:
        with lock:
            procs.discard(proc)
    wall = time.perf_counter() - started
    rec = {"cell": spec.cell.name, "skeleton": spec.cell.skeleton, "domain": spec.cell.domain,
           "obstacles": spec.cell.obstacles, "config": spec.config.name, "seed": spec.seed,
           "process_seconds": round(wall, 3)}
    if killed:
        return {**rec, "status": "timeout", "killed": True, "stats": {"seconds": timeout}, "error": None}
    lines = [line for line in out.splitlines() if line.strip()]
    try:
        result = json.loads(lines[-1]) if proc.returncode == 0 and lines else None
    except json.JSONDecodeError:
        result = None
    if result is None:
        tail = "\n".join(err.strip().splitlines()[-8:])
        return {**rec, "status": "error", "stats": {}, "error": f"worker exit {proc.returncode}: {tail}"}
    return {**rec, **result, "error": None}


class Progress:
    """A progress line on stderr: redrawn in place on a terminal, one line per run
    otherwise (logs of a CI job or a redirected stderr)."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.done, self.width = total, 0, width
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.perf_counter()
        self.counts: Counter = Counter()

    def update(self, rec: dict) -> None:
        self.done += 1
        self.counts[rec["status"]] += 1
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.done * (self.total - self.done)
        filled = round(self.width * self.done / max(1, self.total))
        bar = "#" * filled + "." * (self.width - filled)
        tally = " ".join(f"{k[0].upper()}{v}" for k, v in sorted(self.counts.items()))
        text = (f"[{bar}] {self.done}/{self.total} {_clock(elapsed)} elapsed, ~{_clock(eta)} left  {tally}  "
                f"last: {rec['cell']} {rec['config']} seed {rec['seed']} {rec['status']}")
        if self.tty:
            self.stream.write("\r\x1b[K" + text)
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


def run_plan(plan: list[RunSpec], backend: str, timeout: float, jobs: int, progress: Progress | None = None) -> list[dict]:
    """Run every spec, ``jobs`` at a time; records in plan order."""
    from concurrent.futures import ThreadPoolExecutor

    from concurrent.futures import as_completed

    procs: set = set()
    lock = threading.Lock()
    stop = threading.Event()
    records: list[dict | None] = [None] * len(plan)
    futures: dict = {}
    pool = ThreadPoolExecutor(max_workers=jobs)
    try:
        futures = {pool.submit(run_one, spec, backend, timeout, procs, lock, stop): i
                   for i, spec in enumerate(plan)}
        for fut in as_completed(futures):
            rec = fut.result()
            records[futures[fut]] = rec
            if progress and rec is not None:
                progress.update(rec)
    except KeyboardInterrupt:
        stop.set()
        for f in futures:
            f.cancel()
        with lock:
            for p in list(procs):   # only the workers this bench started
                p.kill()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return [r for r in records if r is not None]


def _worker_main() -> int:
    """One run: a JSON spec on stdin, one JSON line on stdout (the last line)."""
    spec = json.loads(sys.stdin.read())
    real_stdout = os.dup(1)
    # pybullet prints its build time and OMPL logs on fd 1: keep the result line alone.
    os.dup2(2, 1)
    try:
        from skelcsp.evaluation.scenegen import generate_scene
        from skelcsp.compiler import check, compile_skeleton, options_from
        from skelcsp.plugins import load_backend
        from skelcsp.schemas.load import builtin

        t0 = time.perf_counter()
        scene = generate_scene(spec["obstacles"], seed=spec["seed"], domain=spec["domain"])
        compiled = compile_skeleton(builtin(SKELETONS[spec["skeleton"]]), scene=scene)
        backend = load_backend(spec["backend"])(compiled.scene, compiled.model.robots, seed=spec["seed"])
        setup = time.perf_counter() - t0
        try:
            options = options_from(spec["preset"], **spec["overrides"], seed=spec["seed"], timeout=spec["timeout"])
            result = check(compiled, backend, options)
        finally:
            backend.close()
        stats = {k: v for k, v in result.stats.items() if k != "seconds_by_kind"}
        stats["seconds_by_kind"] = result.stats.get("seconds_by_kind", {})
        out = {"status": result.status, "stats": stats, "setup_seconds": round(setup, 3),
               "reason": result.reason}
    finally:
        sys.stdout.flush()
        os.dup2(real_stdout, 1)
        os.close(real_stdout)
    sys.stdout.write(json.dumps(out) + "\n")
    sys.stdout.flush()
    return 0


# -- aggregation -----------------------------------------------------------------------
def _median_bounds(values: list[float], censored: list[bool]) -> tuple[float, float]:
    """Bounds of the median when censored values are only known to be >= recorded: the
    median of the recorded values, and the median with censored ones at +infinity."""
    low = statistics.median(values)
    high = statistics.median([math.inf if c else v for v, c in zip(values, censored)])
    return low, high


def aggregate(records: list[dict]) -> dict[tuple[str, str], dict]:
    """(cell, config) -> {runs, statuses, metrics: {metric: {median, min, max, exact}}}.

    A timed-out run's figures are what it had done when stopped: lower bounds. ``exact``
    is False when they could move the median; then ``median`` is a lower bound."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in records:
        groups.setdefault((r["cell"], r["config"]), []).append(r)
    out = {}
    for key, runs in groups.items():
        statuses = Counter(r["status"] for r in runs)
        metrics = {}
        for m in METRICS:
            pairs = [(r["stats"][m], r["status"] == "timeout") for r in runs
                     if r["status"] != "error" and r["stats"].get(m) is not None]
            if not pairs:
                metrics[m] = None
                continue
            values, censored = [p[0] for p in pairs], [p[1] for p in pairs]
            low, high = _median_bounds(values, censored)
            metrics[m] = {"median": low, "min": min(values), "max": max(values), "exact": low == high,
                          "n": len(values), "censored": sum(censored)}
        out[key] = {"cell": key[0], "config": key[1], "runs": len(runs), "statuses": dict(statuses),
                    "seeds": sorted(r["seed"] for r in runs), "metrics": metrics}
    return out


def _ratio(base: dict | None, paper: dict | None) -> dict | None:
    """baseline / paper on one metric; ``bound`` says what a timeout makes of it."""
    if not base or not paper or paper["median"] <= 0:
        return None
    value = base["median"] / paper["median"]
    if base["exact"] and paper["exact"]:
        bound = "="
    elif paper["exact"]:
        bound = ">="        # the baseline's true median is only larger
    elif base["exact"]:
        bound = "<="        # the paper's true median is only larger
    else:
        return {"value": value, "bound": "?"}
    return {"value": value, "bound": bound}


def _gmean(values: list[float]) -> float | None:
    if not values or min(values) <= 0:
        return None
    return math.exp(statistics.fmean(math.log(v) for v in values))


def ratios(agg: dict, cells: list[str], configs: list[str], reference: str = "paper") -> dict:
    """config -> metric -> cell -> ratio of the config's median to the reference's
    (a speed-up of the paper's method when > 1), plus range and geometric mean over the
    cells where the ratio is exact."""
    out = {}
    for c in configs:
        if c == reference:
            continue
        out[c] = {}
        for m in RATIO_METRICS:
            per_cell = {}
            for cell in cells:
                a, p = agg.get((cell, c)), agg.get((cell, reference))
                if a and p:
                    per_cell[cell] = _ratio(a["metrics"].get(m), p["metrics"].get(m))
            exact = [r["value"] for r in per_cell.values() if r and r["bound"] == "="]
            lower = [r["value"] for r in per_cell.values() if r and r["bound"] == ">="]
            out[c][m] = {
                "cells": per_cell,
                "min": min(exact) if exact else None, "max": max(exact) if exact else None,
                "gmean": _gmean(exact),
                "exact_cells": len(exact),
                # Cells where the baseline timed out: its speed-up is at least this.
                "at_least": lower,
                # Over exact and timed-out cells together: dropping the cells where a
                # baseline timed out would flatter it; counting them at their lower bound
                # gives a lower bound of the mean (exact when no cell timed out).
                "gmean_at_least": _gmean(exact + lower),
                "wins": sum(1 for r in per_cell.values() if r and r["value"] > 1 and r["bound"] in ("=", ">=")),
                "losses": sum(1 for r in per_cell.values() if r and r["value"] < 1 and r["bound"] in ("=", "<=")),
                "ties": sum(1 for r in per_cell.values() if r and r["value"] == 1 and r["bound"] == "="),
            }
    return out


def cell_labels(records: list[dict]) -> dict[str, dict]:
    """cell -> {label, per seed verdicts, disagreements}.

    A seed of a cell is feasible if any configuration found a solution, infeasible if
    none did and one finished its search, unknown if all timed out. Configurations that
    finish with different verdicts on the same scene are listed: over the same sampled
    domains they should agree, so a disagreement points at the backend (a path query that
    failed within its planning time in one process and not in another)."""
    by_cell_seed: dict[tuple[str, int], dict[str, str]] = {}
    for r in records:
        by_cell_seed.setdefault((r["cell"], r["seed"]), {})[r["config"]] = r["status"]
    cells: dict[str, dict] = {}
    for (cell, seed), verdicts in sorted(by_cell_seed.items()):
        done = set(verdicts.values())
        verdict = "feasible" if "feasible" in done else "infeasible" if "infeasible" in done else "unknown"
        entry = cells.setdefault(cell, {"seeds": {}, "disagreements": []})
        entry["seeds"][seed] = verdict
        if {"feasible", "infeasible"} <= done:
            entry["disagreements"].append(
                {"seed": seed, "infeasible": sorted(c for c, s in verdicts.items() if s == "infeasible"),
                 "feasible": sorted(c for c, s in verdicts.items() if s == "feasible")})
    for entry in cells.values():
        tally = Counter(entry["seeds"].values())
        entry["label"] = next(iter(tally)) if len(tally) == 1 else ", ".join(
            f"{n} {v}" for v, n in sorted(tally.items()))
    return cells


def summary(agg: dict, rats: dict, figures, canonical: dict[str, str]) -> list[dict]:
    """Per figure: each series' geometric-mean ratio to the paper's method (path checks,
    seconds; over every cell, those where the series timed out at their lower bound) and
    the observed order next to the paper's."""
    out = []
    for f in figures:
        fig = FIGURES[f]
        rows = []
        for label, name in fig["series"]:
            c = canonical[name]
            if c == "paper":
                rows.append({"label": label, "config": c, "path_checks": 1.0, "seconds": 1.0,
                             "path_checks_bound": False, "seconds_bound": False})
                continue
            r = rats.get(c, {})
            row = {"label": label, "config": c}
            for m in RATIO_METRICS:
                rm = r.get(m, {})
                row[m] = rm.get("gmean_at_least")
                row[m + "_bound"] = bool(rm.get("at_least"))   # then row[m] is a lower bound
            rows.append(row)
        observed = {}
        for m in RATIO_METRICS:
            known = [x for x in rows if x[m] is not None]
            observed[m] = [x["label"] for x in sorted(known, key=lambda x: x[m])]
        # Compared over the series measured on both sides (a series that always timed
        # out has no exact ratio and drops out of both orders).
        paper_order = list(fig["order"])
        agrees = {m: observed[m] == [lab for lab in paper_order if lab in observed[m]] for m in RATIO_METRICS}
        out.append({"figure": f, "title": fig["title"], "finding": fig["finding"], "series": rows,
                    "paper_order": paper_order, "observed_order": observed, "agrees": agrees})
    return out


# -- output ----------------------------------------------------------------------------
def _num(v: float, metric: str) -> str:
    if metric == "seconds":
        return f"{v:.2f}" if v < 100 else f"{v:.0f}"
    return f"{v:.0f}" if float(v).is_integer() else f"{v:.1f}"


def _fmt_metric(m: dict | None, metric: str) -> str:
    if not m:
        return "-"
    med = ("" if m["exact"] else ">=") + _num(m["median"], metric)
    if m["min"] == m["max"]:
        return med
    return f"{med} ({_num(m['min'], metric)}-{_num(m['max'], metric)})"


def _fmt_status(statuses: dict) -> str:
    return " ".join(f"{n}{s[0].upper()}" for s, n in sorted(statuses.items()))


def _fmt_ratio(r: dict | None) -> str:
    if not r:
        return "-"
    prefix = {"=": "", ">=": ">=", "<=": "<=", "?": "?"}[r["bound"]]
    return f"{prefix}{r['value']:.2f}x"


def _columns(rows: list[list[str]]) -> list[str]:
    """Left-aligned columns as wide as their widest entry, two spaces apart."""
    widths = [max(len(r[i]) for r in rows if i < len(r)) for i in range(max(map(len, rows)))]
    return ["  " + "  ".join(x.ljust(w) for x, w in zip(r, widths)).rstrip() for r in rows]


def render_table(report: dict) -> str:
    agg = {(a["cell"], a["config"]): a for a in report["aggregates"]}
    configs = [c["name"] for c in report["configs"]]
    lines = []
    s = report["settings"]
    lines.append(f"skelcsp bench: {len(report['cells'])} cells x {len(configs)} configurations x "
                 f"{len(s['seeds'])} seeds = {len(report['runs'])} runs on {s['backend']}, "
                 f"timeout {s['timeout']:g} s, {s['jobs']} job(s), {report['machine']['cpu']} "
                 f"({report['machine']['cores']} cores), {_clock(report['wall_seconds'])}")
    code = report.get("code") or {}
    if code.get("commit"):
        dirty = f", local edits in {', '.join(code['modified'])}" if code.get("modified") else ""
        mixed = "; CODE CHANGED DURING THE RUN" if code.get("changed_during_run") else ""
        lines.append(f"code: commit {code['commit']}{dirty}{mixed}")
    lines.append("status: F feasible, I infeasible, T timed out, E error; figures: median (min-max) over seeds; "
                 ">= marks a median that timed-out runs make a lower bound")
    headers = ("path checks", "pose checks", "cache hits", "nodes", "backtracks", "seconds")
    for cell in report["cells"]:
        label = report["labels"].get(cell["name"], {}).get("label", "?")
        lines.append("")
        lines.append(f"{cell['name']}  ({cell['obstacles_per_table']} obstacles per table; {label})")
        rows = []
        for c in configs:
            a = agg.get((cell["name"], c))
            if a:
                rows.append([c, _fmt_status(a["statuses"])] + [_fmt_metric(a["metrics"].get(m), m) for m in METRICS])
        lines += _columns([["configuration", "runs", *headers]] + rows)
        for d in report["labels"].get(cell["name"], {}).get("disagreements", []):
            lines.append(f"  ! seed {d['seed']}: verdicts disagree: infeasible {', '.join(d['infeasible'])}; "
                         f"feasible {', '.join(d['feasible'])}")
    rats = report["ratios"]
    cells = [c["name"] for c in report["cells"]]
    if rats:
        for m in RATIO_METRICS:
            lines.append("")
            lines.append(f"speed-up of the paper's method on {m.replace('_', ' ')} (baseline / paper, "
                         f">1: paper better; same bench run)")
            rows = [["baseline", *cells, "range over exact cells"]]
            for c, per in rats.items():
                r = per[m]
                rng = (f"{r['min']:.2f}x-{r['max']:.2f}x, gmean {r['gmean']:.2f}x" if r["min"] is not None
                       and r["gmean"] is not None else "-")
                if r["at_least"]:
                    rng += f"; >={min(r['at_least']):.2f}x in {len(r['at_least'])} cells where it timed out"
                rows.append([c, *(_fmt_ratio(r["cells"].get(x)) for x in cells), rng])
            lines += _columns(rows)
        lines.append("")
        lines.append(f"the paper reports its method {PAPER_SPEEDUP[0]}x-{PAPER_SPEEDUP[1]}x faster than "
                     f"Lozano-Perez and Lagriffoul (search time, Figure 13).")
        for name in ("lozano-perez", "lagriffoul"):
            if name in rats:
                for m in RATIO_METRICS:
                    r = rats[name][m]
                    if r["min"] is not None:
                        lines.append(f"  ours vs {name:<13} on {m.replace('_', ' '):<12}: "
                                     f"{r['min']:.2f}x-{r['max']:.2f}x over {r['exact_cells']} cells "
                                     f"(paper better in {r['wins']}, equal in {r['ties']}, worse in {r['losses']})")
    if report["summary"]:
        lines.append("")
        lines.append("findings (geometric mean over cells of each series' ratio to the paper's method; "
                     ">= where timed-out cells make it a lower bound):")
        for f in report["summary"]:
            lines.append(f"  Figure {f['figure']} ({f['title']}): paper: {f['finding']}")
            for m in RATIO_METRICS:
                series = "  ".join(
                    f"{x['label']} {'>=' if x.get(m + '_bound') else ''}{x[m]:.2f}" if x[m] is not None
                    else f"{x['label']} -" for x in f["series"])
                verdict = "same order" if f["agrees"][m] else "order: " + " < ".join(f["observed_order"][m])
                lines.append(f"    {m.replace('_', ' '):<12} {series}   [{verdict}]")
    errors = [r for r in report["runs"] if r["status"] == "error"]
    if errors:
        lines.append("")
        lines.append(f"{len(errors)} run(s) failed:")
        for r in errors[:5]:
            lines.append(f"  {r['cell']} {r['config']} seed {r['seed']}: {r['error']}")
    return "\n".join(lines)


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    import platform

    return platform.processor() or platform.machine() or "unknown CPU"


def _code_state() -> dict:
    """The commit the bench ran on and whether the solver or backends had local edits:
    counts change when the backend does, so a figure is only comparable with its code."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        head = subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=10)
        dirty = subprocess.run(["git", "-C", here, "status", "--porcelain", "--", "backends", "compiler",
                                "plugins", "schemas"], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return {}
    if head.returncode != 0:
        return {}
    return {"commit": head.stdout.strip(),
            "modified": [line[3:] for line in dirty.stdout.splitlines() if line.strip()]}


def make_report(records: list[dict], cells: list[Cell], configs: list[Config], canonical: dict,
                figures, settings: dict, wall: float) -> dict:
    agg = aggregate(records)
    names = [c.name for c in configs]
    rats = ratios(agg, [c.name for c in cells], names) if "paper" in names else {}
    return {
        "machine": {"cpu": _cpu(), "cores": os.cpu_count(), "python": sys.version.split()[0],
                    "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None},
        "code": _code_state(),
        "settings": settings,
        "wall_seconds": round(wall, 1),
        "cells": [{"name": c.name, "skeleton": c.skeleton, "domain": c.domain, "obstacles": c.obstacles,
                   "obstacles_per_table": c.n_obstacles} for c in cells],
        "configs": [{"name": c.name, "preset": c.preset, "overrides": dict(c.overrides), "aliases": list(c.aliases)}
                    for c in configs],
        "figures": {str(f): {"title": FIGURES[f]["title"], "finding": FIGURES[f]["finding"],
                             "series": [{"label": lab, "config": canonical[n]} for lab, n in FIGURES[f]["series"]]}
                    for f in figures},
        "labels": cell_labels(records),
        "aggregates": list(agg.values()),
        "ratios": rats,
        "summary": summary(agg, rats, figures, canonical) if rats else [],
        "runs": records,
    }


def write_plots(report: dict, outdir: str) -> list[str]:
    """One PNG per figure: median search seconds and path checks per problem instance,
    one bar per configuration, whiskers min-max over seeds, hatched if any run timed out."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(outdir, exist_ok=True)
    agg = {(a["cell"], a["config"]): a for a in report["aggregates"]}
    cells = [c["name"] for c in report["cells"]]
    ticks = []
    for c in cells:
        label = report["labels"].get(c, {}).get("label", "")
        ticks.append(c.replace("-", "") + ("" if label == "feasible" else f"\n({label})"))
    written = []
    for f, fig in sorted(report["figures"].items(), key=lambda kv: int(kv[0])):
        series = fig["series"]
        plot, axes = plt.subplots(2, 1, figsize=(max(6, 1.1 * len(cells) + 2), 7), sharex=True)
        width = 0.8 / max(1, len(series))
        for ax, metric, ylabel in ((axes[0], "seconds", "search time (s)"), (axes[1], "path_checks", "path checks")):
            for k, s in enumerate(series):
                xs, ys, lo, hi, hatch = [], [], [], [], []
                for i, c in enumerate(cells):
                    a = agg.get((c, s["config"]))
                    m = a["metrics"].get(metric) if a else None
                    if not m:
                        continue
                    xs.append(i - 0.4 + width * (k + 0.5))
                    ys.append(max(m["median"], 1e-3))
                    lo.append(max(m["median"] - m["min"], 0))
                    hi.append(max(m["max"] - m["median"], 0))
                    hatch.append(a["statuses"].get("timeout", 0) > 0)
                bars = ax.bar(xs, ys, width, yerr=[lo, hi], capsize=2, label=s["label"], color=f"C{k}")
                for b, h in zip(bars, hatch):
                    if h:
                        b.set_hatch("//")
                        b.set_edgecolor("black")
            ax.set_yscale("log")
            ax.set_ylabel(ylabel)
            ax.grid(axis="y", alpha=0.3)
        axes[0].legend(fontsize=7, ncol=min(4, len(series)), loc="upper left")
        plot.suptitle(f"Figure {f}: {fig['title']}")
        axes[0].set_title("median over seeds, whiskers min-max; hatched: a run timed out (a lower bound)",
                          fontsize=8)
        axes[1].set_xticks(range(len(cells)))
        axes[1].set_xticklabels(ticks, fontsize=8)
        axes[1].set_xlabel("problem instance")
        plot.tight_layout()
        path = os.path.join(outdir, f"figure{f}.png")
        plot.savefig(path, dpi=110)
        plt.close(plot)
        written.append(path)
    return written


if __name__ == "__main__":
    sys.exit(_worker_main())
