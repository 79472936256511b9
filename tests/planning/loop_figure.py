"""Figure for the TAMP loop: planner calls and time per shipped example.

    python tests/planning/loop_figure.py [--runs 3] [--out loop-figure.png]

Each example runs ``skelcsp plan ... --json`` in a fresh process ``--runs`` times; the
figure shows the median wall time from process start, split into planner calls, motion
checks, blame (prefix checks), the rest of the loop, and start-up (imports, scene and
PDDL loading), with the number of planner calls and plans checked on each bar. It also
prints the numbers as a Markdown table. Needs the ``planning`` extra and matplotlib.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

from skelcsp.schemas.load import builtin

PDDL = builtin("pddl")
EXAMPLES = builtin("examples")
CASES = [
    ("table2\n(first plan feasible)", "table2.pddl", "table2-scene.yaml"),
    ("table3-blocked\n(second plan feasible)", "table3-blocked.pddl", "table3-blocked.yaml"),
    ("table3-infeasible\n(no feasible plan)", "table3-infeasible.pddl", "table3-infeasible.yaml"),
]
PARTS = ["planner", "check", "blame", "other", "start-up"]


def run_case(problem: str, scene: str) -> dict:
    """One fresh process: wall seconds and the loop's own JSON."""
    cmd = [sys.executable, "-m", "skelcsp", "plan", str(PDDL / "pick-place.pddl"), str(PDDL / problem),
           "--scene", str(EXAMPLES / scene), "--json"]
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    wall = time.perf_counter() - start
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    out = json.loads(proc.stdout)
    parts = dict(out["seconds_by_part"])
    parts["start-up"] = max(0.0, wall - out["seconds"])
    return {"wall": wall, "parts": parts, "calls": out["planner_calls"], "plans": out["plans_checked"],
            "status": out["status"]}


def main() -> None:
    """Run the examples, print the table, write the figure."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default="loop-figure.png")
    args = ap.parse_args()
    rows = []
    for label, problem, scene in CASES:
        runs = [run_case(problem, scene) for _ in range(args.runs)]
        mid = sorted(runs, key=lambda r: r["wall"])[len(runs) // 2]
        rows.append((label, mid, statistics.median(r["wall"] for r in runs),
                     min(r["wall"] for r in runs), max(r["wall"] for r in runs)))
    print("| example | verdict | planner calls | plans checked | wall s (median, min-max) | "
          + " | ".join(f"{p} s" for p in PARTS) + " |")
    print("|---" * (5 + len(PARTS)) + "|")
    for label, mid, med, lo, hi in rows:
        print(f"| {label.splitlines()[0]} | {mid['status']} | {mid['calls']} | {mid['plans']} | "
              f"{med:.2f} ({lo:.2f}-{hi:.2f}) | " + " | ".join(f"{mid['parts'][p]:.2f}" for p in PARTS) + " |")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    colors = {"planner": "#4c72b0", "check": "#dd8452", "blame": "#c44e52", "other": "#8c8c8c",
              "start-up": "#cccccc"}
    for i, (label, mid, *_rest) in enumerate(rows):
        bottom = 0.0
        for part in PARTS:
            value = mid["parts"][part]
            ax.bar(i, value, bottom=bottom, color=colors[part], label=part if i == 0 else None, width=0.6)
            bottom += value
        ax.text(i, bottom + 0.1, f"{mid['calls']} planner call{'s' if mid['calls'] != 1 else ''}\n"
                f"{mid['plans']} plan{'s' if mid['plans'] != 1 else ''} checked\n{mid['status']}",
                ha="center", va="bottom", fontsize=9)
    ax.set_xticks(range(len(rows)), [r[0] for r in rows], fontsize=9)
    ax.set_ylabel(f"seconds (median of {args.runs} fresh processes)")
    ax.set_title("skelcsp plan: Fast Downward + motion checks, per shipped example")
    ax.set_ylim(0, max(r[1]["wall"] for r in rows) * 1.35)
    ax.legend(loc="upper left", fontsize=9)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"\nfigure: {args.out}")


if __name__ == "__main__":
    main()
