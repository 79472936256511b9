"""A batch task with faults on demand, for the tests: what a job does depends on its id.

``crash*`` segfaults its worker, ``oom*`` gets it killed the way the out-of-memory killer
does (SIGKILL), ``hang*`` sleeps past any deadline, ``raise*`` raises, ``slow*`` takes a
second; ``threads*`` reports the worker's native threads and its Python threads; any other
id is a real check. Workers import this module by name.
"""

import os
import signal
import threading
import time

from skelcsp.batch import check_job


def task(job, worker):
    name = str(job.id)
    if name.startswith("crash"):
        os.kill(os.getpid(), signal.SIGSEGV)
    if name.startswith("oom"):
        os.kill(os.getpid(), signal.SIGKILL)
    if name.startswith("hang"):
        time.sleep(3600)
    if name.startswith("raise"):
        raise RuntimeError("a bug in the task")
    if name.startswith("threads"):
        native = len(os.listdir("/proc/self/task"))
        return {"status": "feasible", "stats": {"native": native, "python": threading.active_count()}}
    if name.startswith("slow"):
        time.sleep(1.0)
        return {"status": "feasible", "stats": {}}
    return check_job(job, worker)
