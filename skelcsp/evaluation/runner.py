"""Runs of the grid, each in a fresh process, a few at a time, with a progress line.

Each run is its own ``python -m skelcsp.evaluation.runner`` process, for two reasons: OMPL
seeds its generator once per process (see ``skelcsp.backends._motion``), so only a fresh
process makes a run's paths depend on its seed alone; and a run stuck inside a C++ planner
can be killed at its deadline without taking the bench down. The seed drives the scene's
obstacles, the backend's IK restarts and planner, and random variable ordering.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from collections import Counter

from skelcsp.evaluation.grid import SKELETONS, RunSpec
from skelcsp.evaluation.report import format_duration

__all__ = ["GRACE", "Progress", "run_one", "run_plan"]

#: Seconds a worker may take beyond the search timeout (interpreter start, imports, scene
#: and robot loading) before it is killed and counted as timed out.
GRACE = 60.0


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
    proc = subprocess.Popen([sys.executable, "-m", "skelcsp.evaluation.runner"], stdin=subprocess.PIPE,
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
        text = (f"[{bar}] {self.done}/{self.total} {format_duration(elapsed)} elapsed, ~{format_duration(eta)} left  {tally}  "
                f"last: {rec['cell']} {rec['config']} seed {rec['seed']} {rec['status']}")
        if self.tty:
            self.stream.write("\r\x1b[K" + text)
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()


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



if __name__ == "__main__":
    sys.exit(_worker_main())
