"""Benchmark: the same seed gives the same answer on an idle and on a saturated machine.

    python benchmarks/determinism.py [--hogs 4] [--backend pybullet] [EXAMPLE ...]

Each example (``skeleton:scene`` of built-in files; default: the built-in example,
table2-O2, table2-O3, P2 and the narrow passage) is checked twice in fresh
``skelcsp check --json`` processes: once as the machine is, once with ``--hogs``
busy-looping processes running beside it. Every field of the two outputs but the timing
ones must be equal; the script prints, per example, both wall times and whether the
answers are identical. Figures, not assertions: this is not a test.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

from skelcsp.batch import content

DEFAULT = ["examples/table2.yaml:examples/table2-scene.yaml", "examples/table2.yaml:examples/table2-O2.yaml",
           "examples/table2.yaml:examples/table2-O3.yaml", "examples/p2.yaml:examples/table2-scene.yaml",
           "examples/table2.yaml:examples/narrow-passage.yaml"]


def skelcsp_json(args: list[str]) -> tuple[float, dict]:
    """Run ``skelcsp ARGS --json`` in a fresh process: its wall time from process start and
    its output (exits 0 and 1 are verdicts; any other stops the benchmark)."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "skelcsp", *args, "--json"], capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode not in (0, 1):
        sys.exit(f"skelcsp {' '.join(args)} failed (exit {done.returncode}):\n{done.stderr}")
    return wall, json.loads(done.stdout)


def run(example: str, backend: str) -> tuple[float, dict]:
    from skelcsp.schemas.load import builtin

    skeleton, scene = example.split(":")
    return skelcsp_json(["check", str(builtin(skeleton)), "--scene", str(builtin(scene)),
                         "--backend", backend, "--quiet"])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("examples", nargs="*", default=DEFAULT, help="skeleton:scene pairs of built-in files")
    ap.add_argument("--hogs", type=int, default=4, help="busy processes for the loaded run (default 4)")
    ap.add_argument("--backend", default="pybullet")
    args = ap.parse_args(argv)
    print(f"{'example':<52} {'status':<11} {'as is':>8} {'loaded':>8}  identical")
    differ = 0
    for example in args.examples:
        quiet_wall, quiet = run(example, args.backend)
        hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(args.hogs)]
        try:
            loaded_wall, loaded = run(example, args.backend)
        finally:
            for hog in hogs:
                hog.kill()
                hog.wait()
        same = content(quiet) == content(loaded)
        differ += not same
        print(f"{example:<52} {quiet['status']:<11} {quiet_wall:>7.1f}s {loaded_wall:>7.1f}s  {'yes' if same else 'NO'}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
