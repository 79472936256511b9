"""``skelcsp bench``: the paper's evaluation grid (Tables 9-11, Figures 9-13), skelcsp's
method against it (Figures 14-15) and infeasible cells."""

from __future__ import annotations

import json
import os
import sys
import time

from skelcsp.cli._common import EXIT_INFEASIBLE as EXIT_FAILED, EXIT_INPUT, EXIT_OK, count, file_name, seconds
from skelcsp.evaluation import (DEFAULT_FIGURES, DEFAULT_SEEDS, DEFAULT_TIMEOUT, DOMAINS, FIGURES, INFEASIBLE,
                                OBSTACLES, QUICK, SKELCSP_FIGURES, SKELETONS, build_plan, code_state, dedup_configs,
                                describe, make_report, render_table, run_plan, select_cells, write_plots,
                                write_scenes)

__all__ = ["register"]


class _BadInput(Exception):
    pass


def _choices(text: str | None, allowed, what: str, default) -> tuple:
    if text is None:
        return tuple(default)
    items = [t.strip() for t in text.split(",") if t.strip()]
    allowed = [str(a) for a in allowed]
    bad = [t for t in items if t not in allowed]
    if bad or not items:
        from skelcsp.schemas.errors import did_you_mean

        hint = did_you_mean(bad[0], allowed) if bad else f"expected some of {', '.join(allowed)}"
        raise _BadInput(f"bad {what} {','.join(bad) or repr(text)}: {hint}")
    return tuple(dict.fromkeys(items))


def _seeds(text: str | None, default) -> tuple[int, ...]:
    if text is None:
        return tuple(default)
    try:
        seeds = tuple(dict.fromkeys(int(t) for t in text.split(",") if t.strip()))
    except ValueError:
        raise _BadInput(f"bad --seeds {text!r}: expected comma-separated integers such as 0,1,2") from None
    if not seeds or any(s < 0 for s in seeds):
        raise _BadInput(f"bad --seeds {text!r}: expected non-negative integers such as 0,1,2")
    return seeds


def _cmd_bench(args) -> int:
    try:
        return _bench(args)
    except _BadInput as exc:
        print(f"skelcsp bench: {exc}", file=sys.stderr)
        return EXIT_INPUT


def _bench(args) -> int:
    from skelcsp.batch import Progress

    quick = args.quick
    skeletons = _choices(args.skeletons, SKELETONS, "--skeletons", QUICK["skeletons"] if quick else SKELETONS)
    domains = _choices(args.domains, DOMAINS, "--domains", QUICK["domains"] if quick else DOMAINS)
    obstacles = _choices(args.obstacles, OBSTACLES, "--obstacles", QUICK["obstacles"] if quick else OBSTACLES)
    figures = tuple(int(f) for f in _choices(args.figures, FIGURES, "--figures", DEFAULT_FIGURES))
    if args.infeasible == "none":
        infeasible = ()
    else:
        infeasible = _choices(args.infeasible, INFEASIBLE, "--infeasible",
                              QUICK["infeasible"] if quick else INFEASIBLE)
    if not set(figures) & set(SKELCSP_FIGURES):
        infeasible = ()   # only skelcsp's figures run there
    seeds = _seeds(args.seeds, QUICK["seeds"] if quick else DEFAULT_SEEDS)
    timeout = args.timeout if args.timeout is not None else (QUICK["timeout"] if quick else DEFAULT_TIMEOUT)
    jobs = args.jobs if args.jobs is not None else max(1, min(2, os.cpu_count() or 1))
    if args.plots:
        # Checked now, not after half an hour of runs.
        try:
            import matplotlib  # noqa: F401
        except ModuleNotFoundError:
            print("skelcsp bench: --plots needs matplotlib: pip install 'skelcsp[plots]'", file=sys.stderr)
            return EXIT_INPUT

    if args.load:
        try:
            with open(args.load, encoding="utf-8") as fh:
                saved = json.load(fh)
            records = saved["runs"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise _BadInput(f"cannot read --load {args.load}: {exc}") from None
        settings = saved.get("settings", {})
        if args.figures is None and settings.get("figures"):
            figures = tuple(f for f in settings["figures"] if f in FIGURES)
        wall = saved.get("wall_seconds", 0.0)
        present = {r["cell"] for r in records}
        cells = [c for c in select_cells(infeasible=tuple(INFEASIBLE)) if c.name in present]
        configs, canonical = dedup_configs(figures)
        have = {r["config"] for r in records}
        configs = [c for c in configs if c.name in have]
    else:
        _fail_unless_backend_loads(args.backend, args.json)
        cells = select_cells(skeletons, domains, obstacles, infeasible)
        configs, canonical = dedup_configs(figures)
        plan = build_plan(cells, configs, seeds)
        if args.scenes:
            write_scenes(args.scenes, cells, seeds)
        print(f"skelcsp bench: {len(plan)} runs ({len(cells)} cells x {len(configs)} configurations x "
              f"{len(seeds)} seeds), {jobs} at a time, timeout {timeout:g} s", file=sys.stderr)
        settings = {"backend": args.backend, "seeds": list(seeds), "timeout": timeout, "jobs": jobs,
                    "quick": quick, "figures": list(figures)}
        code_before = code_state()
        start = time.perf_counter()
        # Ctrl-C and SIGTERM stop every worker in run_plan, then exit 130 / 143 in main.
        with Progress(len(plan), describe=describe, unit="run") as progress:
            records = run_plan(plan, args.backend, timeout, jobs, progress)
        wall = time.perf_counter() - start
    report = make_report(records, cells, configs, canonical, figures, settings, wall)
    if args.load:   # the machine and code of the run, not of this re-rendering
        report["machine"] = saved.get("machine", report["machine"])
        report["code"] = saved.get("code", {})
    elif code_before != report["code"]:
        report["code"]["changed_during_run"] = True
        report["code"]["at_start"] = code_before
        print("skelcsp bench: warning: the solver or backend code changed while the bench ran "
              f"({code_before.get('commit')} -> {report['code'].get('commit')}); its figures mix versions",
              file=sys.stderr)
    if args.save:
        with open(args.save, "w", encoding="utf-8") as fh:
            json.dump(report, fh, indent=1)
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        print(render_table(report))
    if args.plots:
        for path in write_plots(report, args.plots):
            print(f"wrote {path}", file=sys.stderr)
    errors = sum(r["status"] == "error" for r in records)
    if errors:
        print(f"skelcsp bench: {errors} run(s) failed; see the report", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _fail_unless_backend_loads(name: str, quiet_stdout: bool) -> None:
    """Fail fast (exit 2) on an unknown or uninstallable backend, before any run."""
    from skelcsp.backends.stdio import stdout_to_stderr as _stdout_to_stderr
    from skelcsp.plugins import load_backend

    with _stdout_to_stderr(quiet_stdout):   # importing pybullet prints to fd 1
        load_backend(name)                  # PluginError -> exit 2 in skelcsp.cli.main


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "bench", help="run the evaluation grid of the paper (Tables 9-11, Figures 9-13) and skelcsp against it",
        description="Run skeletons P1/P2 x domain sets D1/D2 x obstacle levels O1-O3 over seeds for every "
        "solver configuration of Figures 9-13 and skelcsp's (Figure 14; its ablation, Figure 15, on request), "
        "and skelcsp's configurations on scenes infeasible by construction; print medians, spreads, the "
        "speed-ups of the paper's method and skelcsp's ratios to every other configuration.")
    p.add_argument("--quick", action="store_true",
                   help="a small grid (P1, D1, O1 and O3, one infeasible cell, seeds 0,1, timeout 20 s): "
                        "about a minute")
    p.add_argument("--skeletons", help="comma-separated subset of P1,P2")
    p.add_argument("--domains", help="comma-separated subset of D1,D2")
    p.add_argument("--obstacles", help="comma-separated subset of O1,O2,O3")
    p.add_argument("--figures", help="comma-separated subset of 9,...,15 (default: 9-14; 15 is skelcsp's "
                                     "ablation)")
    p.add_argument("--infeasible", help=f"comma-separated kinds of infeasible cells, of {','.join(INFEASIBLE)}, "
                                        "or none (default: all; --quick: boxed-object)")
    p.add_argument("--seeds", help=f"comma-separated seeds (default: {','.join(map(str, DEFAULT_SEEDS))})")
    p.add_argument("--timeout", type=seconds, help=f"search time limit per run, seconds (default {DEFAULT_TIMEOUT:g})")
    p.add_argument("--backend", default="pybullet", help="geometry backend (default: pybullet)")
    p.add_argument("--jobs", type=count(1, 64), help="runs at a time (default: 2, or 1 on a single core)")
    p.add_argument("--json", action="store_true", help="print the whole report as JSON only")
    p.add_argument("--plots", type=file_name, metavar="DIR", help="write figure9.png ... figure13.png (needs matplotlib)")
    p.add_argument("--save", type=file_name, metavar="FILE", help="also write the JSON report to FILE")
    p.add_argument("--load", type=file_name, metavar="FILE", help="re-render a saved JSON report instead of running")
    p.add_argument("--scenes", type=file_name, metavar="DIR", help="write the generated scenes as YAML to DIR")
    p.set_defaults(run=_cmd_bench)
