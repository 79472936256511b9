"""How fast ``skelcsp batch`` is, and that it loses nothing: the figures of docs/batch.md.

``python -m skelcsp.evaluation.throughput OUTDIR [--ray]`` writes a generated dataset
(:mod:`skelcsp.evaluation.dataset`) into OUTDIR and measures, in one run:

* jobs/s on the same 40 jobs with 1 and with 2 local workers (start-up included);
* the per-job overhead beyond the solve on a repeated scene, in a warm worker, next to
  a fresh ``skelcsp check`` process;
* the whole 1,000-job dataset on 2 workers: counts by status, lost and doubled ids;
* whether warm workers give the 40 jobs the results fresh processes give (``isolate``);
* with ``--ray``, the 40 jobs on a local Ray with 2 CPUs, and whether their results
  equal the local engine's.

It prints one JSON document (also saved as OUTDIR/figures.json); every result set is
kept as OUTDIR/*.jsonl.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from collections import Counter

from skelcsp import batch
from skelcsp.batch import content
from skelcsp.evaluation.dataset import write_dataset

__all__ = ["measure", "compare"]

def _timed_run(jobs, path: str, **kw) -> tuple[float, list[dict], list[float]]:
    """Run ``jobs``, keep the results in ``path``; wall seconds, results, arrival times."""
    start = time.perf_counter()
    results, arrivals = [], []
    with open(path, "w", encoding="utf-8") as fh:
        for r in batch.run(jobs, **kw):
            arrivals.append(time.perf_counter() - start)
            results.append(r)
            fh.write(json.dumps(r) + "\n")
    return time.perf_counter() - start, results, arrivals


def compare(a: list[dict], b: list[dict]) -> dict:
    """Two runs of the same jobs: the ids that timed out in either (the search limit is
    wall-clock, so those runs stopped at different places), and among the others those
    whose verdicts differ and those whose contents differ at all (bindings, counts)."""
    ra, rb = ({r["id"]: r for r in rs} for rs in (a, b))
    timed_out = sorted(i for i in ra if "timeout" in (ra[i]["status"], rb[i]["status"]))
    rest = [i for i in sorted(ra) if i not in timed_out]
    return {"compared": len(rest), "timed_out_in_either": len(timed_out),
            "verdicts_differ": [i for i in rest if ra[i]["status"] != rb[i]["status"]],
            "contents_differ": [i for i in rest if content(ra[i]) != content(rb[i])]}


def _fresh_check_overhead(job, runs: int = 3) -> float:
    """Median of (wall seconds of a fresh ``skelcsp check --json`` process - its search seconds)."""
    argv = [sys.executable, "-m", "skelcsp", "check", job.skeleton, "--scene", job.scene, "--seed", str(job.seed),
            "--json"]
    over = []
    for _ in range(runs):
        t = time.perf_counter()
        out = subprocess.run(argv, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - t
        over.append(wall - json.loads(out.stdout)["stats"]["seconds"])
    return statistics.median(over)


def measure(outdir: str, *, with_ray: bool = False, scenes: int = 500) -> dict:
    """Every figure of docs/batch.md; see the module docstring."""
    os.makedirs(outdir, exist_ok=True)
    jobs = batch.read_jobs(write_dataset(os.path.join(outdir, "dataset"), scenes, skeletons=("P1", "P1-object02")))
    forty = jobs[:40]
    fig: dict = {"machine": {"cores": os.cpu_count(),
                             "load_average_at_start": list(os.getloadavg())}, "jobs": len(jobs)}

    walls, sets = {}, {}
    for n in (1, 2):
        walls[n], sets[n], _ = _timed_run(forty, os.path.join(outdir, f"forty-{n}w.jsonl"), workers=n)
    fig["forty"] = {"wall_1_worker": round(walls[1], 1), "wall_2_workers": round(walls[2], 1),
                    "jobs_per_s_1": round(40 / walls[1], 2), "jobs_per_s_2": round(40 / walls[2], 2),
                    "speedup": round(walls[1] / walls[2], 2),
                    "statuses": dict(Counter(r["status"] for r in sets[2])),
                    "1_vs_2_workers": compare(sets[1], sets[2])}

    # The same job twenty times (ids aside): a repeated scene and seed on one warm worker.
    repeated = [jobs[0].model_copy(update={"id": f"r{i}"}) for i in range(20)]
    wall, res, arrivals = _timed_run(repeated, os.path.join(outdir, "repeated.jsonl"), workers=1)
    inside = [r["seconds"] - r["stats"]["seconds"] for r in res[1:]]
    gaps = [b - a for a, b in zip(arrivals, arrivals[1:])]
    solves = [r["stats"]["seconds"] for r in res[1:]]
    fig["overhead"] = {"job": jobs[0].id, "solve_median": round(statistics.median(solves), 4),
                       "in_worker_median_ms": round(1000 * statistics.median(inside), 1),
                       "end_to_end_median_ms": round(1000 * statistics.median(
                           g - s for g, s in zip(gaps, solves)), 1),
                       "first_job_s": round(arrivals[0], 2),
                       "fresh_check_process_s": round(_fresh_check_overhead(jobs[0]), 2)}

    iso_wall, iso, _ = _timed_run(forty, os.path.join(outdir, "forty-isolated.jsonl"), workers=2, isolate=True)
    fig["isolated"] = {"wall_2_workers": round(iso_wall, 1), "jobs_per_s": round(40 / iso_wall, 2),
                       "vs_warm_2_workers": compare(sets[2], iso)}

    wall, res, _ = _timed_run(jobs, os.path.join(outdir, "dataset-results.jsonl"), workers=2)
    ids = Counter(r["id"] for r in res)
    fig["dataset"] = {"wall_s": round(wall, 1), "jobs_per_s": round(len(jobs) / wall, 2),
                      "statuses": dict(Counter(r["status"] for r in res)),
                      "errors": dict(Counter(r.get("error") for r in res if r["status"] == "error")),
                      "lost": len({j.id for j in jobs} - set(ids)), "doubled": sum(n > 1 for n in ids.values()),
                      "by_skeleton": {sk: dict(Counter(r["status"] for r in res if r["id"].endswith(f"-{sk}")))
                                      for sk in ("P1", "P1-object02")}}

    if with_ray:
        import ray

        t = time.perf_counter()
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        init = time.perf_counter() - t
        try:
            wall, res, _ = _timed_run(forty, os.path.join(outdir, "forty-ray.jsonl"), engine="ray", workers=2)
        finally:
            ray.shutdown()
        fig["ray"] = {"init_s": round(init, 1), "wall_2_actors": round(wall, 1), "jobs_per_s": round(40 / wall, 2),
                      "vs_local_2_workers": compare(sets[2], res)}
    fig["machine"]["load_average_at_end"] = list(os.getloadavg())
    return fig


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m skelcsp.evaluation.throughput", description=__doc__.split("\n")[0])
    p.add_argument("outdir")
    p.add_argument("--ray", action="store_true", help="also run the 40 jobs on a local Ray (needs skelcsp[ray])")
    p.add_argument("--scenes", type=int, default=500, help="scenes of the dataset, two jobs each (default 500)")
    args = p.parse_args(argv)
    fig = measure(args.outdir, with_ray=args.ray, scenes=args.scenes)
    text = json.dumps(fig, indent=1)
    with open(os.path.join(args.outdir, "figures.json"), "w", encoding="utf-8") as fh:
        fh.write(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
