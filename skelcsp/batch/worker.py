"""A warm worker: what one process keeps across jobs, and how it turns a job into a result.

Loading is most of a fresh ``skelcsp check``'s cost (interpreter, imports, robot and scene
loading, the simulator's world), and it is the same for every job on the same scene. A
:class:`Worker` keeps, per file (keyed by path, modification time and size, so a file
rewritten between jobs is read again): the loaded domains, scenes and skeletons, the
compiled problems, and the backends, per (backend, scene, seed).

Why a backend is kept per seed and not reseeded: a backend derives its IK restarts and
its simulator's per-query random numbers from the seed it was built with, and memoizes
IK answers under that seed, so another seed needs another backend. For one seed a kept
backend answers every query as a new one would: the backend contract makes a verdict a
function of the query, the seed and the scene, not of what was asked before.

OMPL's random stream is process-wide, but each motion plan reseeds it from the backend
seed and the query (see ``skelcsp.backends._motion``), so a warm worker's results are
the ones a fresh ``skelcsp check`` gives; only the times differ. ``isolate=True`` (one
process per job) is for jobs that must not share anything, not even a warm cache: each
then pays its own loading, IK and collision work, as ``skelcsp bench`` needs for its
seconds.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import threading
import time
import traceback
from collections import OrderedDict
from typing import Callable

from skelcsp.batch.jobs import Job

__all__ = ["Worker", "check_job", "error_result", "overdue_result", "deadline", "worker_name", "input_message",
           "prepare_process", "one_blas_thread", "BLAS_THREAD_VARIABLES"]

#: Backends a worker keeps open (a simulator world each); the least recently used is closed.
MAX_BACKENDS = 4
#: Loaded files and compiled problems a worker keeps.
MAX_LOADED = 64


def worker_name() -> str:
    """``host:pid`` of this process: where a job ran."""
    return f"{socket.gethostname()}:{os.getpid()}"


def input_message(exc: Exception) -> str:
    """What ``skelcsp check`` prints for a user's mistake, without the ``skelcsp:`` prefix."""
    from skelcsp.schemas.errors import InputError

    if isinstance(exc, InputError):
        return "\n".join(exc.report())
    return str(exc)


def error_result(job_id, reason: str, kind: str, worker: str | None = None, seconds: float = 0.0) -> dict:
    """The result line of a job that has no verdict: status ``error``, the cause in ``reason``,
    and ``error``: ``input`` (bad files, as ``check`` exits 2), ``exception`` (a bug),
    ``worker-timeout`` (no result by the deadline) or ``worker-died`` (a crash)."""
    return {"id": job_id, "status": "error", "bindings": {}, "order": [], "stats": {}, "reason": reason,
            "details": [], "failure": None, "error": kind, "worker": worker, "seconds": round(seconds, 3)}


def deadline(job: Job, grace: float) -> float | None:
    """Seconds after which an engine stops a job's worker: its timeout plus ``grace``
    (loading, and a search that overruns its limit inside one long query); None without
    a timeout."""
    return None if job.timeout is None else job.timeout + grace


def overdue_result(job: Job, grace: float, worker: str | None) -> dict:
    """The result line of a job whose worker was stopped at its deadline."""
    limit = deadline(job, grace)
    return error_result(job.id, f"no result within {limit:g} s (timeout {job.timeout:g} s + grace {grace:g} s): "
                        "the worker was stopped and replaced", "worker-timeout", worker, limit)


class _LRU(OrderedDict):
    def __init__(self, size: int, on_evict: Callable | None = None):
        super().__init__()
        self.size, self.on_evict = size, on_evict

    def get_or_make(self, key, make: Callable):
        if key in self:
            self.move_to_end(key)
            return self[key]
        value = make()
        self[key] = value
        while len(self) > self.size:
            _, old = self.popitem(last=False)
            if self.on_evict:
                self.on_evict(old)
        return value


def _file_key(path: str | None):
    if path is None:
        return None
    try:
        st = os.stat(path)
    except OSError:
        return (path, None)
    return (path, st.st_mtime_ns, st.st_size)


def check_job(job: Job, worker: "Worker") -> dict:
    """What ``skelcsp check --json`` prints for the job, plus ``setup_seconds`` (loading,
    compiling and the backend, before the search). Raises what ``check`` would report."""
    from skelcsp.compiler import check, options_from

    start = time.perf_counter()
    compiled = worker.compiled(job)
    backend = worker.backend(job, compiled)
    setup = time.perf_counter() - start
    try:
        result = check(compiled, backend, options_from(job.preset, **job.solver_overrides()), trajectories=False)
    except BaseException:
        worker.drop_backend(job)   # a backend that failed mid-search is not trusted again
        raise
    return {**result.to_dict(), "setup_seconds": round(setup, 4)}


class Worker:
    """The caches of one worker process and the job loop's body, :meth:`run`.

    ``task(job, worker) -> dict`` is what a job is (default :func:`check_job`); it must be
    a module-level function, so that another process can import it.
    """

    def __init__(self, task: Callable[[Job, "Worker"], dict] | None = None):
        self.task = task or check_job
        self.name = worker_name()
        self._domains = _LRU(MAX_LOADED)
        self._scenes = _LRU(MAX_LOADED)
        self._skeletons = _LRU(MAX_LOADED)
        self._compiled = _LRU(MAX_LOADED)
        self._backends = _LRU(MAX_BACKENDS, on_evict=lambda b: b.close())

    # -- the caches -----------------------------------------------------------------------
    def compiled(self, job: Job):
        """The job's compiled problem; files are read in ``check``'s order (domain, scene,
        skeleton), so the first bad one is the one ``check`` reports."""
        from skelcsp.compiler import compile_skeleton, load_domain
        from skelcsp.schemas.load import load_scene
        from skelcsp.schemas.skeleton import load_skeleton

        dkey, skey, kkey = _file_key(job.domain), _file_key(job.scene), _file_key(job.skeleton)
        domain = self._domains.get_or_make(dkey, lambda: load_domain(job.domain))
        scene = self._scenes.get_or_make(skey, lambda: load_scene(job.scene))
        skeleton = self._skeletons.get_or_make(kkey, lambda: load_skeleton(job.skeleton))
        return self._compiled.get_or_make((dkey, skey, kkey),
                                          lambda: compile_skeleton(skeleton, scene=scene, domain=domain))

    def _backend_key(self, job: Job) -> tuple:
        return (job.backend, _file_key(job.domain), _file_key(job.scene), job.seed, job.path_budget)

    def backend(self, job: Job, compiled):
        """A backend on the job's scene, seed and backend options, kept for the next job
        that has the same."""
        from skelcsp.plugins import load_backend

        return self._backends.get_or_make(
            self._backend_key(job),
            lambda: load_backend(job.backend)(compiled.scene, compiled.model.robots, seed=job.seed,
                                              **job.backend_options()))

    def drop_backend(self, job: Job) -> None:
        """Close and forget the backend of ``job``'s scene and seed."""
        backend = self._backends.pop(self._backend_key(job), None)
        if backend is not None:
            try:
                backend.close()
            except Exception:   # closing a broken simulator must not hide the job's error
                pass

    # -- a job ----------------------------------------------------------------------------
    def run(self, job: Job) -> dict:
        """The job's result line: its id, what the task returned (or an error), the worker
        and the seconds the job took here. Never raises for the job's own failures."""
        from skelcsp.schemas.errors import SkelcspError

        start = time.perf_counter()
        try:
            out = self.task(job, self)
        except SkelcspError as exc:            # InputError, PluginError: exit 2 in `check`
            return error_result(job.id, input_message(exc), "input", self.name, time.perf_counter() - start)
        except Exception as exc:
            tb = traceback.format_exception(exc)
            return {**error_result(job.id, f"{type(exc).__name__}: {exc}", "exception", self.name,
                                   time.perf_counter() - start), "details": [line.rstrip() for line in tb[-6:]]}
        return {"id": job.id, **out, "worker": self.name, "seconds": round(time.perf_counter() - start, 3)}

    def close(self) -> None:
        """Close every kept backend."""
        while self._backends:
            _, backend = self._backends.popitem()
            backend.close()


#: What the BLAS numpy links reads, once, when numpy is imported: how many threads to
#: start (OpenBLAS in numpy's wheels, also OpenBLAS built with OpenMP, MKL). A worker
#: wants one: the engine runs one worker per core, and OpenBLAS's idle threads, one per
#: further core, spin for some 0.1 s of CPU after the import, taking it from the other
#: workers, though a check's matrices (6x6 IK steps) never use them.
BLAS_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")

# Blocks of one_blas_thread running in this process, and whether the first one set them.
_blas_lock = threading.Lock()
_blas_blocks = 0
_blas_added = False


@contextlib.contextmanager
def one_blas_thread():
    """:data:`BLAS_THREAD_VARIABLES` at 1 while the block runs, unless any of them is set
    (a user's choice of threads is theirs); afterwards as they were. For an engine while
    it starts worker processes: a spawned worker imports numpy (unpickling its task
    imports skelcsp) before any code of its own runs, so the environment it starts with
    is what decides its BLAS threads. Blocks may overlap (two runs at once): the
    variables go when the last one ends, and only those still at 1."""
    global _blas_blocks, _blas_added
    with _blas_lock:
        if _blas_blocks == 0:
            _blas_added = not any(var in os.environ for var in BLAS_THREAD_VARIABLES)
            if _blas_added:
                os.environ.update(dict.fromkeys(BLAS_THREAD_VARIABLES, "1"))
        _blas_blocks += 1
    try:
        yield
    finally:
        with _blas_lock:
            _blas_blocks -= 1
            if _blas_blocks == 0 and _blas_added:
                for var in BLAS_THREAD_VARIABLES:
                    if os.environ.get(var) == "1":
                        del os.environ[var]


def prepare_process() -> None:
    """Make this process a quiet worker: C-level prints to stderr (PyBullet and OMPL write
    to fd 1, which may carry the results), and Ctrl-C left to the engine, which stops its
    workers itself. Its BLAS threads were decided by the environment it started with
    (:data:`BLAS_THREAD_VARIABLES`): one, unless the user set them."""
    os.dup2(2, 1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
