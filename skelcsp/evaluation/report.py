"""The bench's report: one JSON document of a run, and the table it prints.

Figures: deterministic counts first (path checks above all: a path check is a motion
plan, the dominant cost; they do not depend on machine load), search seconds second.
The report records the machine and the commit it ran on, since counts change when the
backend does and a figure is only comparable with its code.
"""

from __future__ import annotations

import os
import subprocess
import sys

from skelcsp.evaluation.grid import FIGURES, METRICS, PAPER_SPEEDUP, RATIO_METRICS, SKELCSP_FIGURES, Cell, Config
from skelcsp.evaluation.stats import aggregate, cell_labels, ratios, summary

__all__ = ["make_report", "render_table", "code_state", "format_duration", "path_checks_per_constraint"]


def format_duration(seconds: float) -> str:
    """``42s`` or ``3m07s``."""
    seconds = int(round(seconds))
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"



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
    """The report as the text table ``skelcsp bench`` prints."""
    agg = {(a["cell"], a["config"]): a for a in report["aggregates"]}
    configs = [c["name"] for c in report["configs"]]
    lines = []
    s = report["settings"]
    lines.append(f"skelcsp bench: {len(report['cells'])} cells x {len(configs)} configurations x "
                 f"{len(s['seeds'])} seeds = {len(report['runs'])} runs on {s['backend']}, "
                 f"timeout {s['timeout']:g} s, {s['jobs']} job(s), {report['machine']['cpu']} "
                 f"({report['machine']['cores']} cores), {format_duration(report['wall_seconds'])}")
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
        if cell.get("infeasible"):
            lines.append(f"{cell['name']}  (infeasible by construction: {cell['infeasible']}; {label})")
            if report["labels"].get(cell["name"], {}).get("seeds") and \
                    "feasible" in report["labels"][cell["name"]]["seeds"].values():
                lines.append("  ! a configuration found a solution on a scene built to have none")
        else:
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
    cells = [c["name"] for c in report["cells"] if not c.get("infeasible")]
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
    if report.get("skelcsp"):
        lines += _skelcsp_lines(report)
    if report["summary"]:
        lines.append("")
        lines.append("findings (geometric mean over the feasible cells of each series' ratio to the figure's "
                     "reference, the paper's method or skelcsp; >= where timed-out cells make it a lower bound):")
        for f in report["summary"]:
            source = "paper: " if f.get("reference", "paper") == "paper" else ""
            lines.append(f"  Figure {f['figure']} ({f['title']}): {source}{f['finding']}")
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


def _ratio_rows(rats: dict, cells: list[str], m: str, reference: str) -> list[list[str]]:
    rows = [[f"configuration / {reference}", *cells, "gmean (min over cells)"]]
    for c, per in rats.items():
        r = per[m]
        values = [x for x in r["cells"].values() if x]
        if not values:
            continue   # a configuration that did not run on these cells
        if r["gmean_at_least"] is not None:
            bound = ">=" if r["at_least"] else ""
            low = min(x["value"] for x in values)
            rng = f"{bound}{r['gmean_at_least']:.2f}x (min {low:.2f}x)"
        else:
            rng = "-"
        rows.append([c, *(_fmt_ratio(r["cells"].get(x)) for x in cells), rng])
    return rows


def _skelcsp_lines(report: dict) -> list[str]:
    """skelcsp against every other configuration, on the feasible and the infeasible
    cells, and its path checks per path constraint."""
    block = report["skelcsp"]
    lines = []
    for part, title in (("feasible", "feasible cells"), ("infeasible", "infeasible cells (the cost of a proof)")):
        rats = block.get(part) or {}
        cells = [c["name"] for c in report["cells"] if bool(c.get("infeasible")) == (part == "infeasible")]
        if not rats or not cells:
            continue
        for m in RATIO_METRICS:
            lines.append("")
            lines.append(f"skelcsp on {title}, {m.replace('_', ' ')}: each configuration's median over "
                         f"skelcsp's (>1: skelcsp better; same bench run)")
            lines += _columns(_ratio_rows(rats, cells, m, "skelcsp"))
    per = block.get("path_checks_per_constraint") or {}
    if per:
        lines.append("")
        lines.append("skelcsp's path checks per path constraint (1.00: no motion planned beyond the solution's):")
        lines += _columns([["cell", "median", "max over seeds"]] +
                          [[c, f"{v['median']:.2f}", f"{v['max']:.2f}"] for c, v in per.items()])
    return lines


def path_checks_per_constraint(records: list[dict], config: str = "skelcsp") -> dict[str, dict]:
    """cell -> median and max over seeds of a configuration's path checks divided by the
    skeleton's number of path constraints, on the cells where it found a solution."""
    import statistics

    by_cell: dict[str, list[float]] = {}
    for r in records:
        s = r.get("stats") or {}
        if r["config"] == config and r["status"] == "feasible" and s.get("path_constraints"):
            by_cell.setdefault(r["cell"], []).append(s["path_checks"] / s["path_constraints"])
    return {c: {"median": statistics.median(v), "max": max(v), "n": len(v)} for c, v in by_cell.items()}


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


def code_state() -> dict:
    """The commit the bench ran on and whether the solver or backends had local edits:
    counts change when the backend does, so a figure is only comparable with its code."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        head = subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=10)
        # Paths from the repository's top: the solver's folders sit beside skelcsp/.
        dirty = subprocess.run(["git", "-C", here, "status", "--porcelain", "--",
                                *(f":(top){d}" for d in ("backends", "compiler", "plugins", "schemas"))],
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return {}
    if head.returncode != 0:
        return {}
    return {"commit": head.stdout.strip(),
            "modified": [line[3:] for line in dirty.stdout.splitlines() if line.strip()]}


def make_report(records: list[dict], cells: list[Cell], configs: list[Config], canonical: dict,
                figures, settings: dict, wall: float) -> dict:
    """The whole report of a bench run: machine, code, settings, per-cell aggregates,
    speed-ups, per-figure findings, and every run's record."""
    agg = aggregate(records)
    names = [c.name for c in configs]
    feasible = [c.name for c in cells if not c.infeasible]
    infeasible = [c.name for c in cells if c.infeasible]
    # The paper's speed-ups are over the baselines of its own figures.
    mine = {n for f in SKELCSP_FIGURES for _, n in FIGURES[f]["series"]} - {"paper", "lozano-perez", "lagriffoul"}
    rats = ratios(agg, feasible, [n for n in names if n not in mine]) if "paper" in names else {}
    skelcsp = {}
    if "skelcsp" in names:
        skelcsp = {"feasible": ratios(agg, feasible, names, reference="skelcsp") if feasible else {},
                   "infeasible": ratios(agg, infeasible, names, reference="skelcsp") if infeasible else {},
                   "path_checks_per_constraint": path_checks_per_constraint(
                       [r for r in records if r["cell"] in feasible])}
    by_reference = {"paper": rats, "skelcsp": skelcsp.get("feasible", {})}
    return {
        "machine": {"cpu": _cpu(), "cores": os.cpu_count(), "python": sys.version.split()[0],
                    "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None},
        "code": code_state(),
        "settings": settings,
        "wall_seconds": round(wall, 1),
        "cells": [{"name": c.name, "skeleton": c.skeleton, "domain": c.domain, "obstacles": c.obstacles,
                   "obstacles_per_table": c.n_obstacles, "infeasible": c.infeasible} for c in cells],
        "configs": [{"name": c.name, "preset": c.preset, "overrides": dict(c.overrides), "aliases": list(c.aliases)}
                    for c in configs],
        "figures": {str(f): {"title": FIGURES[f]["title"], "finding": FIGURES[f]["finding"],
                             "series": [{"label": lab, "config": canonical[n]} for lab, n in FIGURES[f]["series"]]}
                    for f in figures},
        "labels": cell_labels(records),
        "aggregates": list(agg.values()),
        "ratios": rats,
        "skelcsp": skelcsp,
        "summary": summary(agg, by_reference, figures, canonical) if rats or by_reference["skelcsp"] else [],
        "runs": records,
    }
