"""Check many skeletons: a batch of jobs on warm workers, locally or on Ray.

>>> from skelcsp import batch
>>> jobs = [{"id": i, "skeleton": "p1.yaml", "scene": f"scene{i}.yaml", "seed": i} for i in range(3)]
>>> for result in batch.run(jobs, workers=2):          # doctest: +SKIP
...     print(result["id"], result["status"])

A job is what ``skelcsp check`` does (see :class:`Job`); its result is what ``check
--json`` prints, plus the job's ``id``, the ``worker`` (``host:pid``) and ``seconds``.
Every job gets exactly one result: bad input, a crash or a hang make a result of status
``error`` whose ``reason`` says what happened (and ``error`` its kind).

Engines: ``local`` (worker processes on this machine) and ``ray`` (Ray actors, on a
local Ray or a cluster: ``pip install 'skelcsp[ray]'``). Workers keep what they loaded
across jobs (see :mod:`skelcsp.batch.worker`); ``isolate=True`` gives each job a fresh
process instead, for jobs that must not share a warm cache (timings of their own).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable, Iterable, Iterator

from skelcsp.batch.jobs import Job, as_jobs, read_jobs
from skelcsp.batch.progress import Progress
from skelcsp.batch.results import STATUSES, ResultsFile, content
from skelcsp.batch.worker import Worker, check_job

__all__ = ["run", "Job", "read_jobs", "as_jobs", "ENGINES", "GRACE", "STATUSES", "ResultsFile", "content", "Progress",
           "Worker", "check_job", "default_workers"]

ENGINES = ("local", "ray")
#: Seconds a job may run beyond its timeout before its worker is stopped.
GRACE = 60.0


def default_workers() -> int:
    """One worker per core of this machine."""
    return max(1, os.cpu_count() or 1)


def run(jobs: Iterable[Job | dict], *, engine: str = "local", workers: int | None = None,
        address: str | None = None, isolate: bool = False, grace: float = GRACE,
        task: Callable | None = None, base: str | Path = ".") -> Iterator[dict]:
    """Run ``jobs`` and yield each result as it finishes (not in job order).

    ``jobs``: :class:`Job` objects or dicts of the same fields (their paths relative to
    ``base``). ``workers``: processes or actors (default: the cores here; on a Ray
    cluster, its CPUs). ``address``: a Ray cluster (``--engine ray`` only). ``isolate``:
    a fresh process per job. ``grace``: seconds past a job's timeout before its worker is
    stopped. ``task(job, worker) -> dict``: what a job is (default :func:`check_job`; a
    module-level function, as workers import it). Leaving the loop early, or Ctrl-C,
    stops every worker.
    """
    if engine not in ENGINES:
        from skelcsp.schemas.errors import SkelcspError, did_you_mean

        raise SkelcspError(f"unknown engine {engine!r}: {did_you_mean(engine, ENGINES)}")
    if address is not None and engine != "ray":
        from skelcsp.schemas.errors import SkelcspError

        raise SkelcspError("an address is a Ray cluster's: use it with engine 'ray'")
    todo = as_jobs(jobs, base)
    if not todo:
        return iter(())
    if engine == "ray":
        try:
            import ray  # noqa: F401
        except ModuleNotFoundError:
            from skelcsp.schemas.errors import PluginError

            raise PluginError("the ray engine needs Ray: pip install 'skelcsp[ray]'") from None
        from skelcsp.batch._ray import run_ray

        return run_ray(todo, workers, address=address, isolate=isolate, grace=grace, task=task)
    from skelcsp.batch._local import run_local

    return run_local(todo, min(workers or default_workers(), len(todo)), isolate=isolate, grace=grace, task=task)
