"""The local engine: a pool of worker processes on this machine (pebble's ProcessPool).

Pebble gives what a plain ``concurrent.futures`` pool does not: a job past its deadline
has its worker stopped and replaced, and a worker that dies (a segfault in a simulator,
the out-of-memory killer) fails only the job it was running, not the pool. Workers are
spawned, not forked: the parent may hold threads (the progress bar) and never needs to
share a simulator.
"""

from __future__ import annotations

import multiprocessing
import signal
import socket
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures import as_completed
from typing import Callable, Iterator

from skelcsp.batch.jobs import Job
from skelcsp.batch.worker import Worker, deadline, error_result, one_blas_thread, overdue_result, prepare_process

__all__ = ["run_local"]

_worker: Worker | None = None


def _start(task) -> None:
    global _worker
    prepare_process()
    _worker = Worker(task)


def _run(job: Job) -> dict:
    return _worker.run(job)


def _died(exitcode: int | None) -> str:
    """Why a worker process ended, in words."""
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        why = {"SIGKILL": "killed from outside, as the out-of-memory killer does",
               "SIGSEGV": "a segmentation fault, in the simulator or a planner"}.get(name, "")
        return f"the worker died of {name}" + (f" ({why})" if why else "")
    return f"the worker exited with code {exitcode}"


def run_local(jobs: list[Job], workers: int, *, isolate: bool = False, grace: float = 60.0,
              task: Callable | None = None) -> Iterator[dict]:
    """Result lines of ``jobs`` as they finish, ``workers`` processes at a time; with
    ``isolate`` each job gets a fresh process. Stops every worker on leaving, however."""
    import pebble

    # The environment the spawned workers start with decides their BLAS threads.
    with one_blas_thread():
        pool = pebble.ProcessPool(max_workers=workers, max_tasks=1 if isolate else 0, initializer=_start,
                                  initargs=(task,), context=multiprocessing.get_context("spawn"))
        host = socket.gethostname()
        try:
            futures = {pool.schedule(_run, (job,), timeout=deadline(job, grace)): job for job in jobs}
            for fut in as_completed(futures):
                job = futures.pop(fut)
                try:
                    yield fut.result()
                except FutureTimeout:
                    yield overdue_result(job, grace, host)
                except pebble.ProcessExpired as exc:
                    yield error_result(job.id, f"{_died(exc.exitcode)} while running this job; it was replaced",
                                       "worker-died", f"{host}:{exc.pid}")
                except Exception as exc:   # the result could not come back (it would not pickle)
                    yield error_result(job.id, f"{type(exc).__name__}: {exc}", "exception", host)
        finally:
            pool.stop()
            pool.join()
