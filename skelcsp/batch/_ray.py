"""The Ray engine: the same warm workers as Ray actors, on a local Ray or a cluster.

One actor per worker (one CPU each) holds a :class:`~skelcsp.batch.worker.Worker` and
runs one job at a time; the driver keeps every actor busy and watches the deadlines. An
actor past its job's deadline is killed and replaced, and so is one that died (Ray then
raises ``RayActorError`` with the cause). With ``isolate`` an actor runs one job only.
"""

from __future__ import annotations

import logging
import time
from collections import deque
from typing import Callable, Iterator

from skelcsp.batch.jobs import Job
from skelcsp.batch.worker import (Worker, deadline, error_result, one_blas_thread, overdue_result,
                                  prepare_process)

__all__ = ["run_ray"]


class _Actor:
    """The body of a Ray actor: a warm worker."""

    def __init__(self, task):
        prepare_process()
        self.worker = Worker(task)

    def name(self) -> str:
        return self.worker.name

    def run(self, job: Job) -> dict:
        return self.worker.run(job)


def run_ray(jobs: list[Job], workers: int | None, *, address: str | None = None, isolate: bool = False,
            grace: float = 60.0, task: Callable | None = None) -> Iterator[dict]:
    """Result lines of ``jobs`` as they finish, on Ray actors.

    Uses the Ray this process is connected to, else connects to ``address`` (a cluster),
    else starts a local Ray with ``workers`` CPUs for the run and stops it afterwards.
    ``workers`` defaults to, and is at most, the CPUs the cluster has."""
    import ray
    from ray.exceptions import GetTimeoutError, RayActorError

    started_here = not ray.is_initialized()
    if started_here:
        # A local Ray's workers start with the environment of its raylet, which starts
        # with ours: one BLAS thread each (one_blas_thread). A cluster's are its own.
        with one_blas_thread():
            ray.init(address=address, num_cpus=workers if address is None else None, include_dashboard=False,
                     log_to_driver=False, logging_level=logging.WARNING)
    # No more actors than CPUs: an actor that cannot be placed would hold its job past the
    # deadline without ever starting it.
    cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
    n = min(workers or cpus, cpus)
    actor_class = ray.remote(num_cpus=1, max_restarts=0)(_Actor)
    names: dict = {}

    def new_actor():
        actor = actor_class.remote(task)
        names[actor] = actor.name.remote()
        return actor

    def name_of(actor) -> str:
        try:
            return ray.get(names[actor], timeout=0)
        except (GetTimeoutError, RayActorError, KeyError):
            return "ray"

    def retire(actor) -> None:
        ray.kill(actor, no_restart=True)
        names.pop(actor, None)

    pending = deque(jobs)
    idle = [new_actor() for _ in range(min(n, len(pending)))]
    inflight: dict = {}   # object ref -> (actor, job, submitted at)
    try:
        while pending or inflight:
            while idle and pending:
                actor, job = idle.pop(), pending.popleft()
                inflight[actor.run.remote(job)] = (actor, job, time.monotonic())
            now = time.monotonic()
            limits = [started + d - now for _, job, started in inflight.values()
                      if (d := deadline(job, grace)) is not None]
            ready, _ = ray.wait(list(inflight), num_returns=1, timeout=max(0.0, min(limits)) if limits else None)
            for ref in ready:
                actor, job, started = inflight.pop(ref)
                try:
                    yield ray.get(ref)
                except RayActorError as exc:
                    yield error_result(job.id, f"the worker died while running this job ({exc}); it was replaced",
                                       "worker-died", name_of(actor), time.monotonic() - started)
                    retire(actor)
                    actor = new_actor()
                except Exception as exc:   # the task itself failed in a way Worker.run does not catch
                    yield error_result(job.id, f"{type(exc).__name__}: {exc}", "exception", name_of(actor))
                if isolate:
                    retire(actor)
                    actor = new_actor()
                idle.append(actor)
            now = time.monotonic()
            for ref, (actor, job, started) in list(inflight.items()):
                limit = deadline(job, grace)
                if limit is not None and now - started > limit:
                    del inflight[ref]
                    yield overdue_result(job, grace, name_of(actor))
                    retire(actor)
                    idle.append(new_actor())
    finally:
        for actor in list(names):
            ray.kill(actor, no_restart=True)
        if started_here:
            ray.shutdown()
