"""``skelcsp batch``: check every job of a JSON-lines file on warm workers, locally or on Ray."""

from __future__ import annotations

import sys
import time

from skelcsp.cli._common import EXIT_INFEASIBLE as EXIT_FAILED, EXIT_INPUT, EXIT_OK

__all__ = ["register"]

EXIT_INTERRUPTED = 130


def register(sub) -> None:
    """Add ``batch`` to the ``skelcsp`` parser."""
    from skelcsp.batch import ENGINES, GRACE

    p = sub.add_parser(
        "batch", help="check many skeletons: a JSON-lines file of jobs on warm workers",
        description="Run every job of JOBS (one JSON object a line: id, skeleton, scene, and optionally domain, "
        "backend, preset (default skelcsp), ordering, propagation, preprocessing, constraint_ordering, path_checks, "
        "backjumping, nogoods, seed, timeout, path_budget; "
        "paths "
        "relative to JOBS) and append one result line per job to --out as jobs finish: the id, what "
        "`skelcsp check --json` prints, the worker and the seconds. See docs/batch.md.")
    p.add_argument("jobs", metavar="JOBS", help="the jobs file (JSON lines)")
    p.add_argument("--out", required=True, metavar="RESULTS", help="the results file (JSON lines)")
    p.add_argument("--workers", type=int, metavar="N", help="worker processes or Ray actors (default: one per core; "
                   "on a Ray cluster, its CPUs)")
    p.add_argument("--engine", default="local", choices=ENGINES, help="where workers run (default: local)")
    p.add_argument("--address", metavar="ADDR", help="with --engine ray: the cluster's address (default: start a local Ray)")
    p.add_argument("--resume", action="store_true", help="skip the jobs whose ids RESULTS has already")
    p.add_argument("--isolate", action="store_true",
                   help="a fresh process per job (slower; each job then pays its own loading, IK and "
                        "collision work, as timings of its own need)")
    p.add_argument("--grace", type=float, default=GRACE, metavar="S",
                   help=f"seconds past a job's timeout before its worker is stopped (default {GRACE:g})")
    p.set_defaults(run=_batch)


def _batch(args) -> int:
    from skelcsp import batch

    if args.workers is not None and args.workers < 1:
        print(f"skelcsp batch: bad --workers {args.workers}: expected at least 1", file=sys.stderr)
        return EXIT_INPUT
    if not args.grace >= 0:
        print(f"skelcsp batch: bad --grace {args.grace}: expected seconds >= 0", file=sys.stderr)
        return EXIT_INPUT
    if args.address and args.engine != "ray":
        print("skelcsp batch: --address is a Ray cluster's: add --engine ray", file=sys.stderr)
        return EXIT_INPUT
    jobs = batch.read_jobs(args.jobs)           # InputError -> exit 2, every bad line listed
    with batch.ResultsFile(args.out, resume=args.resume) as out:
        todo = [j for j in jobs if j.id not in out.done]
        resumed = len(jobs) - len(todo)
        if resumed:
            print(f"skelcsp batch: {resumed} of {len(jobs)} jobs have results in {args.out} already", file=sys.stderr)
        start = time.perf_counter()
        counts: dict = {}
        interrupted = False
        with batch.Progress(len(todo)) as progress:
            results = batch.run(todo, engine=args.engine, workers=args.workers, address=args.address,
                                isolate=args.isolate, grace=args.grace)
            try:
                for result in results:
                    out.write(result)
                    progress.update(result)
                    counts[result["status"]] = counts.get(result["status"], 0) + 1
            except KeyboardInterrupt:
                interrupted = True
            finally:
                close = getattr(results, "close", None)
                if close:
                    close()                     # stops every worker
        wall = time.perf_counter() - start
    done = sum(counts.values())
    tally = ", ".join(f"{counts[s]} {s}" for s in batch.STATUSES if counts.get(s)) or "nothing run"
    rate = f", {done / wall:.2f} jobs/s" if wall > 0 and done else ""
    print(f"skelcsp batch: {done} of {len(todo)} jobs: {tally}; {wall:.1f} s{rate}, engine {args.engine}"
          + (f"; {resumed} done before" if resumed else "") + f"; results in {args.out}")
    if interrupted:
        print(f"skelcsp batch: interrupted; {len(todo) - done} jobs left: run again with --resume",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_FAILED if counts.get("error") else EXIT_OK
