"""Keeping C libraries' prints off stdout.

PyBullet prints its build time when imported and OMPL writes its log lines to fd 1, so a
command whose stdout must hold only JSON runs the simulator work inside
:func:`stdout_to_stderr`.
"""

from __future__ import annotations

import contextlib
import os
import sys

__all__ = ["stdout_to_stderr"]


@contextlib.contextmanager
def stdout_to_stderr(active: bool = True):
    """Send everything written to fd 1 (C libraries included) to stderr while active."""
    if not active:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
