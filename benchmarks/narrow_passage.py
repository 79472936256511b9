"""Benchmark: how fast an infeasible base path is decided, on the narrow-passage example.

    python benchmarks/narrow_passage.py [--backend pybullet] [--runs 3]

``schemas/data/examples/narrow-passage.yaml``: a 0.50 m base behind a wall whose doorway is
0.40 m wide. Runs ``skelcsp check examples/table2.yaml`` and ``skelcsp plan`` (the PDDL
loop, on table2.pddl) on it in fresh processes and prints the median wall time from
process start, the verdict, the counts and the reason the base path gave. Figures, not
assertions: this is not a test.
"""

from __future__ import annotations

import argparse
import statistics
import sys

from determinism import skelcsp_json   # the benchmark next to this one


def main(argv: list[str] | None = None) -> int:
    from skelcsp.schemas.load import builtin

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", default="pybullet")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args(argv)
    scene = str(builtin("examples/narrow-passage.yaml"))
    check = ["check", str(builtin("examples/table2.yaml")), "--scene", scene, "--backend", args.backend]
    plan = ["plan", str(builtin("pddl/pick-place.pddl")), str(builtin("pddl/table2.pddl")), "--scene", scene,
            "--backend", args.backend]
    for name, cmd in (("check", check), ("plan", plan)):
        walls, out = [], {}
        for _ in range(args.runs):
            wall, out = skelcsp_json(cmd)
            walls.append(wall)
        print(f"skelcsp {name}: median {statistics.median(walls):.1f} s wall ({', '.join(f'{w:.1f}' for w in walls)})")
        if name == "check":
            stats = out["stats"]
            print(f"  {out['status']}, {stats['pose_checks']} pose checks, {stats['path_checks']} path checks")
            print("  " + next((d for d in out["details"] if "validBasePath" in d), "(no base path reason)"))
        else:
            print(f"  {out['status']}: {out['plans_checked']} plans checked, {out['planner_calls']} planner calls")
    return 0


if __name__ == "__main__":
    sys.exit(main())
