"""Pictures of the bench's figures (``skelcsp bench --plots``); needs matplotlib."""

from __future__ import annotations

import os

__all__ = ["write_plots"]


def write_plots(report: dict, outdir: str) -> list[str]:
    """One PNG per figure: median search seconds and path checks per problem instance,
    one bar per configuration, whiskers min-max over seeds, hatched if any run timed out."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(outdir, exist_ok=True)
    agg = {(a["cell"], a["config"]): a for a in report["aggregates"]}
    written = []
    for f, fig in sorted(report["figures"].items(), key=lambda kv: int(kv[0])):
        series = fig["series"]
        # The cells the figure's configurations ran on (infeasible cells run only some).
        cells = [c["name"] for c in report["cells"] if any((c["name"], s["config"]) in agg for s in series)]
        ticks = []
        for c in cells:
            label = report["labels"].get(c, {}).get("label", "")
            ticks.append(c.replace("-", "", 2) + ("" if label == "feasible" else f"\n({label})"))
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
