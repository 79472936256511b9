"""The verdict on a skeleton, as the CLI, pictures and the TAMP loop read it."""

from __future__ import annotations

from dataclasses import dataclass, field

from skelcsp.compiler._compile import CSPModel
from skelcsp.compiler._constraints import resolve
from skelcsp.compiler._solver import SolveReport

__all__ = ["Result", "describe_bindings", "describe_failure", "describe_empty", "describe_domains"]


@dataclass
class Result:
    """The verdict on a skeleton: bindings when feasible, a reason when not."""

    status: str                       # feasible | infeasible | timeout
    bindings: dict = field(default_factory=dict)
    order: list = field(default_factory=list)
    stats: dict = field(default_factory=dict)
    reason: str | None = None
    details: list = field(default_factory=list)
    solution: dict | None = field(default=None, repr=False)   # variable -> PoseCandidate
    #: For machines (replanning): the variable whose domain emptied, the stage, and the
    #: constraints that emptied it with their skeleton step and task-level arguments.
    failure: dict | None = None
    #: variable -> [{"candidate", "xyz", "quat", "status", "reason"}]: what became of every
    #: candidate (Figure 7), for pictures and debugging. ``status`` is ``chosen`` (the
    #: solution's value), ``removed`` (by preprocessing), ``rejected`` (a constraint the
    #: search asked failed with it; ``reason`` says which and why) or ``kept``.
    domains: dict = field(default_factory=dict, repr=False)
    #: Feasible: the motion of every path constraint, in skeleton order
    #: (:class:`~skelcsp.compiler.Trajectory`; docs/trajectories.md); empty when the
    #: check was asked not to build them (``check(..., trajectories=False)``).
    trajectories: list = field(default_factory=list, repr=False)
    #: What the result could not keep (a path constraint whose backend kept no path).
    notes: list = field(default_factory=list)

    def to_dict(self, domains: bool = False) -> dict:
        """The result as JSON-ready data (``skelcsp check --json``); ``domains`` adds
        every candidate. Trajectories are written by
        :func:`~skelcsp.compiler.trajectory_document`, with the scene they move in."""
        out = {"status": self.status, "bindings": self.bindings, "order": self.order,
               "stats": self.stats, "reason": self.reason, "details": self.details,
               "failure": self.failure}
        if self.notes:
            out["notes"] = self.notes
        if domains:
            out["domains"] = self.domains
        return out


def describe_bindings(solution: dict, model: CSPModel) -> dict:
    """Each variable's world pose and the candidate it is."""
    out = {}
    for name in model.variables:
        pose = resolve(name, solution, model)
        out[name] = {"type": model.variables[name].type, **pose.to_dict(), "candidate": solution[name].note}
    return out


def describe_failure(report: SolveReport, model: CSPModel) -> dict | None:
    """The wipeout of an infeasible search, in skeleton terms (:attr:`Result.failure`)."""
    wipeout = report.failure
    if wipeout is None:
        return None
    constraints = [_constraint(c.spec, model) for c in wipeout.constraints if getattr(c, "spec", None) is not None]
    return {"variable": wipeout.variable, "type": model.variables[wipeout.variable].type,
            "stage": wipeout.stage, "constraints": constraints,
            "assignment": {k: v.note for k, v in (wipeout.assignment or {}).items()}}


def describe_empty(model: CSPModel, var) -> dict:
    """:attr:`Result.failure` of a skeleton that ``var``, a variable sampling gave no
    candidate (the first of :meth:`CSPModel.empty`), makes infeasible before any check:
    stage ``sampling``, the constraint that samples it."""
    return {"variable": var.name, "type": var.type, "stage": "sampling",
            "constraints": [_constraint(model.constraints[var.defined_by], model)], "assignment": {}}


def _constraint(spec, model: CSPModel) -> dict:
    step = model.steps[spec.step]
    return {"predicate": spec.predicate, "kind": spec.kind, "step": spec.step + 1, "action": step.action,
            "args": {k: v for k, (t, v) in spec.args.items() if t == "task"}, "variables": list(spec.own)}


def _rejections(rejected, order: list) -> dict:
    """variable -> {id(candidate): reason} for the failing assignments a search asked
    about. A constraint is asked once all its scope is bound, so the candidate it
    rejected is the value of the scope variable bound last (in ``order``, then any
    never bound)."""
    rank = {v: i for i, v in enumerate(order)}
    out: dict = {}
    for spec, assignment, verdict in rejected or ():
        var = max(spec.scope, key=lambda v: (rank.get(v, len(rank)), spec.scope.index(v)))
        out.setdefault(var, {}).setdefault(id(assignment[var]), f"{spec.predicate}: {verdict.reason}")
    return out


def describe_domains(report: SolveReport | None, model: CSPModel, solution: dict, rejected=None) -> dict:
    """Every candidate of every variable and what became of it (:attr:`Result.domains`);
    ``rejected`` is the search's log of failing assignments
    (:class:`~skelcsp.compiler._constraints.PredicateConstraint`). Without a ``report``
    (no search ran) every candidate was kept."""
    out = {}
    in_search = _rejections(rejected, list(report.order) if report else [])
    for name, var in model.variables.items():
        removed = {id(v): c for v, c in (report.removed.get(name, []) if report else [])}
        failed = in_search.get(name, {})
        rows = []
        for cand in var.domain:
            row = {"candidate": cand.note, "status": "kept", "reason": ""}
            try:
                pose = resolve(name, {**solution, name: cand}, model)
                row.update(pose.to_dict())
            except KeyError:  # anchored on a variable that has no value
                row.update({"xyz": None, "quat": None, "anchor": cand.anchor})
            if id(cand) in removed:
                c = removed[id(cand)]
                row["status"] = "removed"
                row["reason"] = f"{c.spec.predicate}: {c.evaluate({name: cand}).reason}" if hasattr(c, "spec") else str(c)
            elif solution.get(name) is cand:
                row["status"] = "chosen"
            elif id(cand) in failed:
                row["status"] = "rejected"
                row["reason"] = failed[id(cand)]
            rows.append(row)
        out[name] = rows
    return out
