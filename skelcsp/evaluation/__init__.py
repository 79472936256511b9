"""The paper's evaluation (section 5.2): ``skelcsp bench``'s grid, runs, statistics and report.

* :mod:`~skelcsp.evaluation.grid` -- cells, configurations and the plan of runs;
* :mod:`~skelcsp.evaluation.scenegen` -- the seeded scenes of the obstacle levels (imported on
  its own: it loads the scene models, which the command line's parser does not need);
* :mod:`~skelcsp.evaluation.runner` -- running the plan through the batch engine, each run in a fresh process;
* :mod:`~skelcsp.evaluation.stats` -- medians, speed-ups and cell labels, timeouts as bounds;
* :mod:`~skelcsp.evaluation.report` -- the JSON report and its table;
* :mod:`~skelcsp.evaluation.plots` -- one picture per figure (needs matplotlib).
"""

from skelcsp.evaluation.grid import (CONFIGS, DEFAULT_FIGURES, DEFAULT_SEEDS, DEFAULT_TIMEOUT, DOMAINS, FIGURES,
                                     INFEASIBLE, METRICS, OBSTACLES, PAPER_SPEEDUP, QUICK, RATIO_METRICS,
                                     SKELCSP_FIGURES, SKELETONS, Cell, Config, RunSpec, build_plan, dedup_configs,
                                     select_cells)
from skelcsp.evaluation.plots import write_plots
from skelcsp.evaluation.report import code_state, format_duration, make_report, render_table
from skelcsp.evaluation.runner import GRACE, describe, plan_jobs, run_plan, write_scenes
from skelcsp.evaluation.stats import aggregate, cell_labels, ratios, summary

__all__ = ["Cell", "Config", "RunSpec", "CONFIGS", "FIGURES", "DEFAULT_FIGURES", "SKELCSP_FIGURES", "SKELETONS",
           "DOMAINS", "OBSTACLES", "INFEASIBLE", "METRICS",
           "RATIO_METRICS", "PAPER_SPEEDUP", "QUICK", "DEFAULT_SEEDS", "DEFAULT_TIMEOUT", "GRACE",
           "select_cells", "dedup_configs", "build_plan", "run_plan", "plan_jobs",
           "write_scenes", "describe",
           "aggregate", "ratios", "cell_labels", "summary", "make_report", "render_table", "code_state",
           "format_duration", "write_plots"]
