"""Statistics of the grid's runs: medians with timeouts as lower bounds, speed-ups, labels.

A run that hits the timeout is reported as timed out and its figures as lower bounds:
what it had done when stopped. Medians, ratios and their geometric means carry that
through (``exact``, ``bound``, ``at_least``) rather than dropping such runs, which would
flatter the configuration that timed out.
"""

from __future__ import annotations

import math
import statistics
from collections import Counter

from skelcsp.evaluation.grid import FIGURES, METRICS, RATIO_METRICS

__all__ = ["aggregate", "ratios", "cell_labels", "summary"]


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
    """baseline / paper on one metric; ``bound`` says what a timeout makes of it.

    A reference median of 0 (no path check at all, proving a cell infeasible) counts as
    1: the ratio is then a lower bound, and 1 when the baseline made none either."""
    if not base or not paper:
        return None
    if paper["median"] <= 0:
        if base["median"] <= 0:
            return {"value": 1.0, "bound": "=" if base["exact"] else ">="}
        return {"value": base["median"], "bound": ">=" if paper["exact"] else "?"}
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
    """Per figure: each series' geometric-mean ratio to the figure's reference (the
    paper's method, or skelcsp for Figures 14 and 15; path checks, seconds; over every
    cell, those where the series timed out at their lower bound) and the observed order
    next to the paper's. ``rats`` maps a reference to its :func:`ratios`."""
    out = []
    for f in figures:
        fig = FIGURES[f]
        reference = fig.get("reference", "paper")
        rows = []
        for label, name in fig["series"]:
            c = canonical[name]
            if c == reference:
                rows.append({"label": label, "config": c, "path_checks": 1.0, "seconds": 1.0,
                             "path_checks_bound": False, "seconds_bound": False})
                continue
            r = rats.get(reference, {}).get(c, {})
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
        out.append({"figure": f, "title": fig["title"], "finding": fig["finding"], "reference": reference,
                    "series": rows,
                    "paper_order": paper_order, "observed_order": observed, "agrees": agrees})
    return out
