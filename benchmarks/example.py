"""Benchmark: the built-in example, wall time from process start, with its counts.

    python benchmarks/example.py [--runs 7] [--backend pybullet] [-- extra skelcsp check args]

Each run is a fresh ``skelcsp check --json`` process, so the figure includes interpreter
start, imports, scene loading and solving. Prints the median and spread of the wall
time and the (deterministic) predicate-call counts. Figures, not assertions: this is
not a test.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time


def run_once(backend: str, extra: list[str]) -> tuple[float, dict]:
    cmd = [sys.executable, "-m", "skelcsp", "check", "--json", "--backend", backend, *extra]
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if proc.returncode not in (0, 1, 3):
        sys.exit(f"skelcsp failed (exit {proc.returncode}):\n{proc.stderr}")
    return wall, json.loads(proc.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--backend", action="append", help="repeatable; default pybullet")
    parser.add_argument("extra", nargs="*", help="arguments passed to skelcsp check")
    args = parser.parse_args()
    backends = args.backend or ["pybullet"]
    medians = {}
    for backend in backends:
        walls, results = [], []
        # Interleaving would be fairer on a noisy machine, but each backend's runs are
        # independent processes; run them back to back and report the spread.
        for _ in range(args.runs):
            wall, result = run_once(backend, args.extra)
            walls.append(wall)
            results.append(result)
        counts = [(r["stats"]["pose_checks"], r["stats"]["path_checks"], r["stats"]["nodes"]) for r in results]
        s = results[0]["stats"]
        medians[backend] = statistics.median(walls)
        print(f"backend {backend}: {results[0]['status']}, {args.runs} runs")
        print(f"  wall from process start: median {statistics.median(walls):.3f} s "
              f"(min {min(walls):.3f}, max {max(walls):.3f})")
        print(f"  solve: median {statistics.median(r['stats']['seconds'] for r in results):.3f} s")
        print(f"  pose checks {s['pose_checks']}, path checks {s['path_checks']} "
              f"for {s['path_constraints']} path constraints "
              f"(ratio {s['path_checks'] / max(1, s['path_constraints']):.2f}), "
              f"cache hits {s['cache_hits']}, nodes {s['nodes']}, backtracks {s['backtracks']}")
        print(f"  seconds by kind (run 1): {s['seconds_by_kind']}")
        print(f"  counts identical across runs: {len(set(counts)) == 1}")
    if len(medians) > 1:
        base = backends[0]
        for b in backends[1:]:
            print(f"ratio {b}/{base}: {medians[b] / medians[base]:.2f}")


if __name__ == "__main__":
    main()
