"""Fuzz campaign: thousands of hostile inputs through every command; figures, not assertions.

    python benchmarks/fuzz.py [--seed 0] [--cases 10000] [--jobs 2] [--subprocess 300]
                              [--keep DIR] [--json FILE]

Cases come from ``tests/fuzz/generate.py`` (the generator the fuzz tests draw from with
hypothesis), drawn in order from one ``random.Random(seed)``: case *i* is the same
whatever ``--jobs``. Each runs ``skelcsp.cli.main`` in a long-lived worker process (so
imports are paid once), with file descriptors 1 and 2 caught; a worker that overruns a
case's bound (its ``--timeout`` plus 5 s, or 60 s) is killed and replaced, and one that
dies is counted too. The last ``--subprocess`` cases run again as real command lines
from process start, to measure ``--timeout`` end to end.

Every case must end with exit code 0-3, no traceback, no internal error, within its
bound. Failures are printed (and with ``--keep``, written as replayable JSON); the
summary gives counts by file kind and exit code, time per command and how far past its
``--timeout`` a command ran. docs/robustness.md reports a run.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import queue
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter, defaultdict
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from skelcsp.batch.worker import one_blas_thread  # noqa: E402
from tests.fuzz.generate import WEIGHTS, Case, case  # noqa: E402
from tests.fuzz.run import bound_of, run_in_process, run_subprocess, verdict  # noqa: E402

RESTART_EVERY = 400   # cases per worker process, to bound what leaks between cases
STARTUP = 10.0        # allowed for interpreter start and imports on a loaded machine, s


def _encode(c: Case) -> dict:
    return {"argv": c.argv, "label": c.label, "timeout": c.timeout,
            "files": {k: (v if isinstance(v, str) else {"b64": base64.b64encode(v).decode()})
                      for k, v in c.files.items()}}


def _decode(d: dict) -> Case:
    files = {k: (v if isinstance(v, str) else base64.b64decode(v["b64"])) for k, v in d["files"].items()}
    return Case(d["argv"], files, d["label"], d["timeout"])


# -- the worker: one case per line on stdin, one result per line on a pipe of its own ----
# (its stdout and stderr are where the cases' C code prints).
def _worker(fd: int) -> int:
    answers = os.fdopen(fd, "w", buffering=1)
    for line in sys.stdin:
        job = json.loads(line)
        c = _decode(job["case"])
        with tempfile.TemporaryDirectory() as folder:
            o = run_in_process(c, Path(folder))
        answers.write(json.dumps({"index": job["index"], "code": o.code, "seconds": round(o.seconds, 3),
                                  "verdict": verdict(c, o), "err": o.err[-600:]}) + "\n")
    return 0


class _Worker:
    def __init__(self):
        read, write = os.pipe()
        with one_blas_thread():   # a worker per core, as the batch engine's: one BLAS thread each
            env = {**os.environ, "PYTHONPATH": str(ROOT)}
        self.proc = subprocess.Popen([sys.executable, __file__, "--worker", str(write)], stdin=subprocess.PIPE,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, text=True,
                                     pass_fds=(write,), env=env)
        os.close(write)
        self.answers = os.fdopen(read, "r")
        self.done = 0
        self.lines: queue.Queue = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.answers:
            self.lines.put(line)
        self.lines.put(None)

    def ask(self, index: int, c: Case) -> dict:
        self.proc.stdin.write(json.dumps({"index": index, "case": _encode(c)}) + "\n")
        self.proc.stdin.flush()
        self.done += 1
        try:
            line = self.lines.get(timeout=bound_of(c) + 15.0)
        except queue.Empty:
            self.kill()
            return {"index": index, "code": None, "seconds": bound_of(c) + 15.0,
                    "verdict": f"killed after {bound_of(c) + 15.0:.0f} s (worker overran)", "err": ""}
        if line is None:
            self.proc.wait()
            return {"index": index, "code": None, "seconds": 0.0,
                    "verdict": f"worker died (exit {self.proc.returncode})", "err": ""}
        return json.loads(line)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def kill(self):
        self.proc.kill()
        self.proc.wait()

    def close(self):
        if self.alive():
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.kill()


def _run_in_workers(cases: list[Case], jobs: int, progress) -> list[dict]:
    results: list[dict | None] = [None] * len(cases)
    todo: queue.Queue = queue.Queue()
    for i in range(len(cases)):
        todo.put(i)
    stop = threading.Event()
    live: dict[int, _Worker] = {}   # thread -> its worker, to stop on Ctrl-C or SIGTERM

    def serve(slot: int):
        live[slot] = _Worker()
        try:
            while not stop.is_set():
                try:
                    i = todo.get_nowait()
                except queue.Empty:
                    return
                if not live[slot].alive() or live[slot].done >= RESTART_EVERY:
                    live[slot].close()
                    live[slot] = _Worker()
                results[i] = live[slot].ask(i, cases[i])
                if not stop.is_set():
                    progress(results[i])
        finally:
            live[slot].close()

    threads = [threading.Thread(target=serve, args=(slot,)) for slot in range(jobs)]
    for t in threads:
        t.start()
    try:
        for t in threads:
            t.join()
    except KeyboardInterrupt:
        stop.set()
        for worker in list(live.values()):
            worker.kill()
        raise
    return results


def _command(c: Case) -> str:
    return c.argv[0] if c.argv else "?"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cases", type=int, default=10_000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--subprocess", type=int, default=300,
                        help="of the cases with --timeout, run this many again as real processes")
    parser.add_argument("--kinds", help="comma-separated kinds to draw from (default: all, by their weights): "
                        + ", ".join(WEIGHTS))
    parser.add_argument("--keep", metavar="DIR", help="write each failing case as JSON to DIR")
    parser.add_argument("--json", metavar="FILE", help="write the figures as JSON")
    parser.add_argument("--worker", type=int, metavar="FD", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker is not None:
        return _worker(args.worker)
    signal.signal(signal.SIGTERM, signal.default_int_handler)   # stop the workers as Ctrl-C does

    rng = random.Random(args.seed)
    kinds = args.kinds.split(",") if args.kinds else None
    cases = [case(rng, rng.choice(kinds) if kinds else None) for _ in range(args.cases)]
    start = time.monotonic()
    done = [0]
    lock = threading.Lock()

    def progress(result):
        with lock:
            done[0] += 1
            if result["verdict"]:
                c = cases[result["index"]]
                print(f"FAIL #{result['index']} {c.label}: {result['verdict']}\n    {c.argv}", flush=True)
                if args.keep:
                    Path(args.keep).mkdir(parents=True, exist_ok=True)
                    Path(args.keep, f"case-{args.seed}-{result['index']}.json").write_text(
                        json.dumps(_encode(c)))
            if done[0] % 500 == 0:
                print(f"{done[0]}/{len(cases)} cases, {time.monotonic() - start:.0f} s", file=sys.stderr,
                      flush=True)

    results = _run_in_workers(cases, args.jobs, progress)
    in_process_seconds = time.monotonic() - start

    # End to end: cases with --timeout, from process start.
    timed = [i for i, c in enumerate(cases) if c.timeout is not None][-args.subprocess:] if args.subprocess else []

    def end_to_end(i: int) -> dict:
        with tempfile.TemporaryDirectory() as folder:
            o = run_subprocess(cases[i], Path(folder))
        end = {"index": i, "code": o.code, "seconds": o.seconds, "timeout": cases[i].timeout,
               "verdict": verdict(cases[i], o, slack=STARTUP)}
        if end["verdict"]:
            print(f"FAIL (process) #{i} {cases[i].label}: {end['verdict']}", flush=True)
        return end

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        ends = list(pool.map(end_to_end, timed))

    report = _summary(cases, results, ends, args, in_process_seconds)
    _print(report)
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=1))
    return 1 if report["failures"] else 0


def _summary(cases, results, ends, args, seconds) -> dict:
    by_kind: dict = defaultdict(Counter)
    times: dict = defaultdict(list)
    over: list = []
    failures = Counter()
    for c, r in zip(cases, results):
        kind = c.label.split(":")[0]
        by_kind[kind][str(r["code"])] += 1
        times[_command(c)].append(r["seconds"])
        if c.timeout is not None and r["code"] is not None:
            over.append(r["seconds"] - c.timeout)
        if r["verdict"]:
            failures[r["verdict"].split(":")[0]] += 1
    process_over = [e["seconds"] - e["timeout"] for e in ends if e["code"] is not None]
    failures.update(e["verdict"].split(":")[0] + " (process)" for e in ends if e["verdict"])

    def spread(values):
        if not values:
            return {}
        values = sorted(values)
        return {"n": len(values), "median": round(statistics.median(values), 3),
                "p99": round(values[min(len(values) - 1, int(0.99 * len(values)))], 3),
                "max": round(values[-1], 3)}

    return {"seed": args.seed, "cases": len(cases), "jobs": args.jobs, "seconds": round(seconds, 1),
            "failures": dict(failures),
            "exit_codes": dict(Counter(str(r["code"]) for r in results)),
            "by_kind": {k: dict(v) for k, v in sorted(by_kind.items())},
            "seconds_by_command": {k: spread(v) for k, v in sorted(times.items())},
            "past_timeout_in_process": spread(over),
            "past_timeout_from_process_start": spread(process_over),
            "processes": len(ends)}


def _print(report: dict) -> None:
    print(f"\n{report['cases']} cases (seed {report['seed']}, {report['jobs']} workers, "
          f"{report['seconds']:.0f} s); failures: {report['failures'] or 'none'}")
    print(f"exit codes: {report['exit_codes']}")
    print("by kind (exit code: cases):")
    for kind, codes in report["by_kind"].items():
        print(f"  {kind:<24} {', '.join(f'{k}: {v}' for k, v in sorted(codes.items()))}")
    print("seconds by command (in process):")
    for command, s in report["seconds_by_command"].items():
        print(f"  {command:<12} n={s['n']:<5} median {s['median']:.3f}  p99 {s['p99']:.3f}  max {s['max']:.3f}")
    for key, what in (("past_timeout_in_process", "in process"),
                      ("past_timeout_from_process_start", "from process start")):
        s = report[key]
        if s:
            print(f"seconds past --timeout, {what}: n={s['n']} median {s['median']:+.3f}  p99 {s['p99']:+.3f}  "
                  f"max {s['max']:+.3f}")


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        print("fuzz: interrupted", file=sys.stderr)
        sys.exit(130)
