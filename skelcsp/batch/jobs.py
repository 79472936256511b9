"""Jobs of a batch: one skeleton to check on one scene, read from a JSON-lines file.

A job line names ``id``, ``skeleton`` and ``scene``, and optionally ``domain``, ``backend``,
the solver options of ``skelcsp check`` (``preset``, default ``skelcsp``, ``ordering``,
``propagation``, ``preprocessing``, ``constraint_ordering``, ``path_checks``,
``backjumping``, ``nogoods``), ``seed``, ``timeout`` and the backend's ``path_budget``::

    {"id": "p1-s0", "skeleton": "plans/p1.yaml", "scene": "scenes/s0.yaml", "seed": 0, "timeout": 30}

Paths are relative to the jobs file. The structure of every line (JSON, known fields,
types, unique ids) is checked before anything runs, and all its problems are reported
together with file:line; what the files named hold is checked by the job itself, which
then ends with status ``error`` and the message ``skelcsp check`` would print.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from skelcsp.schemas.errors import Diagnostic, InputError, did_you_mean
from skelcsp.schemas.limits import MAX_JOBS_FILE_BYTES
from skelcsp.schemas.load import read_text

__all__ = ["Job", "read_jobs", "as_jobs"]


class Job(BaseModel):
    """One check: a skeleton on a scene, with the backend and solver options of ``check``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str | int
    skeleton: str
    scene: str
    domain: str | None = None
    backend: str = "pybullet"
    preset: str = "skelcsp"
    ordering: str | None = None
    propagation: str | None = None
    preprocessing: bool | None = None
    constraint_ordering: bool | None = None
    path_checks: str | None = None
    backjumping: bool | None = None
    nogoods: bool | None = None
    seed: int = Field(0, ge=0)
    timeout: float | None = Field(None, gt=0, allow_inf_nan=False)
    path_budget: int | None = Field(None, ge=1)

    @field_validator("preset", "ordering", "propagation", "path_checks")
    @classmethod
    def _known_choice(cls, value: str | None, info) -> str | None:
        from skelcsp import compiler

        choices = {"preset": compiler.PRESETS, "ordering": compiler.ORDERINGS,
                   "propagation": compiler.PROPAGATIONS, "path_checks": compiler.PATH_CHECKS}[info.field_name]
        if value is not None and value not in choices:
            raise ValueError(f"unknown {info.field_name} {value!r}: {did_you_mean(value, choices)}")
        return value

    def resolved(self, base: Path) -> "Job":
        """The job with its file paths made absolute against ``base``."""
        def absolute(p: str | None) -> str | None:
            return None if p is None else str((base / p).resolve()) if not Path(p).is_absolute() else p

        return self.model_copy(update={"skeleton": absolute(self.skeleton), "scene": absolute(self.scene),
                                       "domain": absolute(self.domain)})

    def backend_options(self) -> dict:
        """The backend constructor keywords the job asks for (those ``check`` takes)."""
        return {} if self.path_budget is None else {"path_budget": self.path_budget}

    def solver_overrides(self) -> dict:
        """The options that replace the preset's, as :func:`skelcsp.compiler.options_from` takes them."""
        fields = ("ordering", "propagation", "preprocessing", "constraint_ordering", "path_checks", "backjumping",
                  "nogoods")
        out = {f: getattr(self, f) for f in fields if getattr(self, f) is not None}
        return {**out, "seed": self.seed, "timeout": self.timeout}


_FIELDS = list(Job.model_fields)


def _problems(error: ValidationError, where: str, line: int) -> list[Diagnostic]:
    out = []
    for e in error.errors():
        field = ".".join(str(p) for p in e["loc"])
        hint = ""
        if e["type"] == "extra_forbidden":
            message, hint = "unknown field", did_you_mean(field, _FIELDS)
        elif e["type"] == "missing":
            message = "required field is missing"
        else:
            message = e["msg"]
        out.append(Diagnostic(where, line, None, field, message, hint))
    return out


def read_jobs(path: str | Path) -> list[Job]:
    """Every job of a JSON-lines file, paths resolved; InputError listing every bad line.

    Blank lines and lines starting with ``#`` are skipped."""
    path = Path(path)
    text = read_text(path, limit=MAX_JOBS_FILE_BYTES)   # bounded; special files refused
    base = path.resolve().parent
    jobs, problems, seen = [], [], {}
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            data = json.loads(line)
        except json.JSONDecodeError as exc:
            problems.append(Diagnostic(str(path), n, exc.colno, "", f"not JSON: {exc.msg}"))
            continue
        if not isinstance(data, dict):
            problems.append(Diagnostic(str(path), n, None, "", "a job is a JSON object",
                                       'such as {"id": "a", "skeleton": "p.yaml", "scene": "s.yaml"}'))
            continue
        try:
            job = Job.model_validate(data)
        except ValidationError as exc:
            problems += _problems(exc, str(path), n)
            continue
        if job.id in seen:
            problems.append(Diagnostic(str(path), n, None, "id", f"duplicate id {job.id!r}",
                                       f"first used on line {seen[job.id]}"))
            continue
        seen[job.id] = n
        jobs.append(job.resolved(base))
    if problems:
        raise InputError(problems)
    return jobs


def as_jobs(jobs: Iterable[Job | dict], base: str | Path = ".") -> list[Job]:
    """Jobs from Job objects or dicts (paths of dicts relative to ``base``); InputError on
    a bad dict or a duplicate id."""
    out, problems, seen = [], [], set()
    for i, j in enumerate(jobs):
        if not isinstance(j, Job):
            try:
                j = Job.model_validate(j).resolved(Path(base))
            except ValidationError as exc:
                problems += _problems(exc, "<jobs>", i + 1)
                continue
        if j.id in seen:
            problems.append(Diagnostic("<jobs>", i + 1, None, "id", f"duplicate id {j.id!r}"))
            continue
        seen.add(j.id)
        out.append(j)
    if problems:
        raise InputError(problems)
    return out
