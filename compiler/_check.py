"""Solve a compiled skeleton on a backend: the verdict with its bindings or its reason."""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable
from dataclasses import dataclass, replace

from skelcsp.compiler._constraints import PredicateConstraint
from skelcsp.compiler._explain import explain, low_object_hint
from skelcsp.compiler._memo import VerdictMemo
from skelcsp.compiler._problem import CompiledProblem
from skelcsp.compiler._result import Result, describe_bindings, describe_domains, describe_empty, describe_failure
from skelcsp.compiler._solver import SolverOptions
from skelcsp.compiler._trajectory import build_trajectories, hand_configurations, path_notes
from skelcsp.schemas import deadline

__all__ = ["check", "Progress"]


@dataclass(frozen=True)
class Progress:
    """Where a running check is: what :func:`check` hands its ``progress`` callback."""

    seconds: float            # since the search started
    nodes: int                # values tried
    backtracks: int
    pose_checks: int          # questions asked of the backend so far, by kind
    path_checks: int
    binding: Hashable | None  # the variable being bound (None: preprocessing)
    asking: str               # the backend hook asked now


def check(compiled: CompiledProblem, backend, options: SolverOptions = SolverOptions(), *,
          progress: Callable[[Progress], None] | None = None, trajectories: bool = True) -> Result:
    """Solve a compiled skeleton on a backend instance (or a shared
    :class:`~skelcsp.compiler.VerdictMemo` over one). ``progress``, if given, is called
    with a :class:`Progress` before every question the search asks the backend; it must
    be quick (rate-limit any printing).

    A feasible result keeps what proved it: the trajectories of its path constraints
    (:attr:`Result.trajectories`) and, in each hand-pose binding, the arm configuration
    the IK chose (``bindings[var]["configuration"]``), both read from the verdicts the
    search was given. ``trajectories=False`` leaves :attr:`Result.trajectories` empty: a
    caller that will not read them saves building them (forward kinematics at every
    waypoint of a carrying motion, some 15 ms on the built-in example).

    Within a :func:`skelcsp.schemas.deadline.limit` (a command's ``--timeout``) the search
    gets at most what is left of it."""
    empty = compiled.model.empty()
    if empty:
        return _nothing_sampled(compiled.model, empty)
    left = deadline.remaining()
    if left is not None and (options.timeout is None or left < options.timeout):
        options = replace(options, timeout=left)
    rejected: list = []
    problem, memo = compiled.csp(backend, options, rejected=rejected)
    if not compiled.model.variables:
        # python-constraint returns None for a Problem without variables, never asking
        # the solver: such a skeleton holds if each of its constraints does.
        return _without_variables(compiled, memo, backend, trajectories)
    solver = problem.getSolver()
    start = time.perf_counter()
    if progress is not None:
        def listen(kind: str, hook: str) -> None:
            report = solver.report
            progress(Progress(time.perf_counter() - start, report.nodes if report else 0,
                              report.backtracks if report else 0, memo.calls["pose"], memo.calls["path"],
                              report.binding if report else None, hook))
        memo.listener = listen
    solution = problem.getSolution()
    report = solver.report
    seconds = time.perf_counter() - start
    model = compiled.model
    stats = _stats(memo, model, seconds, report)
    if solution is not None:
        result = Result("feasible", describe_bindings(solution, model), list(report.order), stats)
        result.solution = dict(solution)
        result.domains = describe_domains(report, model, solution, rejected)
        # What proved the verdict, read back from the memo: nothing is planned again.
        for var, configuration in hand_configurations(compiled, solution, memo).items():
            result.bindings[var]["configuration"] = configuration
        _keep_trajectories(result, compiled, solution, memo, backend, trajectories)
        return result
    if report.status == "timeout":
        result = Result("timeout", {}, list(report.order), stats, _timeout_reason(options.timeout, seconds), [])
    else:
        reason, details = explain(report, model)
        result = Result("infeasible", {}, list(report.order), stats, reason, details)
        result.failure = describe_failure(report, model)
        hint = low_object_hint(model, compiled.scene, result.failure, details)
        if hint:
            details.append(hint)
    result.domains = describe_domains(report, model, {}, rejected)
    return result


def _stats(memo, model, seconds: float, report) -> dict:
    return {
        "pose_checks": memo.calls["pose"], "path_checks": memo.calls["path"],
        "cache_hits": memo.hits, "backtracks": report.backtracks if report else 0,
        "backjumps": report.backjumps if report else 0, "nodes": report.nodes if report else 0,
        "seconds": round(seconds, 4),
        "seconds_by_kind": {k: round(v, 4) for k, v in sorted(memo.seconds.items())},
        "variables": len(model.variables), "constraints": len(model.constraints),
        "path_constraints": sum(c.kind == "path" for c in model.constraints),
    }


def _timeout_reason(timeout: float, seconds: float) -> str:
    if deadline.seconds() is None:
        return f"no answer within the {timeout} s timeout"
    return (f"no answer within the {deadline.seconds():g} s time limit ({seconds:.2f} s of search "
            f"after {deadline.elapsed() - seconds:.2f} s of reading, sampling and starting the backend)")


def _nothing_sampled(model, empty: list) -> Result:
    """The verdict on a skeleton whose pose references ``empty`` (:meth:`CSPModel.empty`)
    sampling gave no candidate: infeasible over the sampled domains, shown without asking
    the backend anything."""
    first = empty[0]
    stats = _stats(VerdictMemo(None), model, 0.0, None)   # nothing asked
    reason = f"sampling gives {first.name} no candidate: {first.why_empty}"
    # One line per cause: a grasp that fits no opening empties every hand pose derived from it.
    by_cause: dict[str, dict[int, list[str]]] = {}
    for v in empty:
        by_cause.setdefault(v.why_empty, {}).setdefault(v.first_step + 1, []).append(v.name)
    details = ["no candidate for " + "; ".join(f"{', '.join(names)} (step {step})" for step, names in steps.items())
               + f": {why}" for why, steps in by_cause.items()]
    result = Result("infeasible", {}, [], stats, reason, details)
    result.failure = describe_empty(model, first)
    result.domains = describe_domains(None, model, {})
    return result


def _without_variables(compiled: CompiledProblem, memo, backend, trajectories: bool) -> Result:
    """Each constraint checked once on the initial poses."""
    model = compiled.model
    start = time.perf_counter()
    for spec in model.constraints:
        constraint = PredicateConstraint(spec, model, memo)
        verdict = constraint.evaluate({})
        if not verdict.holds:
            stats = _stats(memo, model, time.perf_counter() - start, None)
            return Result("infeasible", {}, [], stats, f"{constraint.name} fails on the initial poses",
                          [f"{spec.predicate}: {verdict.reason}"])
    result = Result("feasible", {}, [], _stats(memo, model, time.perf_counter() - start, None))
    _keep_trajectories(result, compiled, {}, memo, backend, trajectories)
    return result


def _keep_trajectories(result: Result, compiled: CompiledProblem, solution: dict, memo, backend,
                       trajectories: bool) -> None:
    """A feasible result's trajectories (when asked for) and notes, from the verdicts."""
    if not trajectories:
        result.notes = path_notes(compiled, solution, memo)
        return
    result.trajectories, result.notes = build_trajectories(
        compiled, solution, memo, backend.backend if isinstance(backend, VerdictMemo) else backend)
