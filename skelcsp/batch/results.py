"""The results file: one JSON line per job, appended as jobs finish, resumable."""

from __future__ import annotations

import json
import os
from collections import Counter
from pathlib import Path

from skelcsp.schemas.errors import Diagnostic, InputError

__all__ = ["ResultsFile", "STATUSES", "content"]

#: Every status a result line can have: ``check``'s three and ``error``.
STATUSES = ("feasible", "infeasible", "timeout", "error")


def content(result: dict) -> dict:
    """A result line without what depends on the machine and the moment: the worker, the
    job's seconds and setup seconds, and the search's seconds. Two runs of the same job
    that made the same search have equal contents."""
    out = {k: v for k, v in result.items() if k not in ("worker", "seconds", "setup_seconds")}
    out["stats"] = {k: v for k, v in out.get("stats", {}).items() if k not in ("seconds", "seconds_by_kind")}
    return out


class ResultsFile:
    """Appends result lines to ``path``, one whole line per write, flushed at once, so an
    interrupted run leaves only complete lines (a torn last line, if the machine stopped
    mid-write, is cut off on resume).

    Without ``resume`` the file must not exist or be empty, so that a second run does not
    silently mix with or overwrite the first. With it, :attr:`done` holds the ids already
    there and their statuses."""

    def __init__(self, path: str | Path, resume: bool = False):
        self.path = Path(path)
        self.done: dict = {}
        # os.path: False rather than OSError for a name too long; a FIFO would block the open.
        if os.path.exists(self.path) and not os.path.isfile(self.path):
            raise InputError([Diagnostic(str(self.path), None, None, "--out", "is not a regular file",
                                         "give a file to write the results to")])
        exists = os.path.isfile(self.path) and self.path.stat().st_size > 0
        if exists and not resume:
            raise InputError([Diagnostic(str(self.path), None, None, "--out", "the results file exists already",
                                         "pass --resume to continue that run, or choose another --out")])
        if exists:
            self._read()
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._fh = open(self.path, "a", encoding="utf-8")
        except OSError as exc:
            raise InputError([Diagnostic(str(self.path), None, None, "--out",
                                         f"cannot write: {(exc.strerror or str(exc)).lower()}")]) from None

    def _read(self) -> None:
        data = self.path.read_bytes()
        good = data.rfind(b"\n") + 1          # everything after the last newline is torn
        if good < len(data):
            with open(self.path, "r+b") as fh:
                fh.truncate(good)
        for line in data[:good].decode("utf-8").splitlines():
            if line.strip():
                try:
                    rec = json.loads(line)
                    self.done[rec["id"]] = rec.get("status")
                except (ValueError, KeyError, TypeError):
                    continue                  # not ours; the job runs again

    def write(self, result: dict) -> None:
        """Append one result line and flush it to the operating system."""
        self._fh.write(json.dumps(result) + "\n")
        self._fh.flush()

    def counts(self) -> Counter:
        """Statuses of the lines that were there when the file was opened."""
        return Counter(self.done.values())

    def close(self) -> None:
        self._fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
