"""The verdict on a skeleton, as the CLI, pictures and the TAMP loop read it."""

from __future__ import annotations

from dataclasses import dataclass, field

from skelcsp.compiler._compile import CSPModel
from skelcsp.compiler._constraints import resolve
from skelcsp.compiler._solver import SolveReport

__all__ = ["Result", "describe_bindings", "describe_failure", "describe_domains"]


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
    #: variable -> [{"candidate", "xyz", "quat", "status": chosen|kept|removed, "reason"}]:
    #: what preprocessing kept and removed (Figure 7), for pictures and debugging.
    domains: dict = field(default_factory=dict, repr=False)

    def to_dict(self, domains: bool = False) -> dict:
        out = {"status": self.status, "bindings": self.bindings, "order": self.order,
               "stats": self.stats, "reason": self.reason, "details": self.details,
               "failure": self.failure}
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
    constraints = []
    for c in wipeout.constraints:
        spec = getattr(c, "spec", None)
        if spec is None:
            continue
        step = model.steps[spec.step]
        constraints.append({"predicate": spec.predicate, "kind": spec.kind, "step": spec.step + 1,
                            "action": step.action,
                            "args": {k: v for k, (t, v) in spec.args.items() if t == "task"},
                            "variables": list(spec.own)})
    return {"variable": wipeout.variable, "type": model.variables[wipeout.variable].type,
            "stage": wipeout.stage, "constraints": constraints,
            "assignment": {k: v.note for k, v in (wipeout.assignment or {}).items()}}


def describe_domains(report: SolveReport, model: CSPModel, solution: dict) -> dict:
    """Every candidate of every variable and what became of it (:attr:`Result.domains`)."""
    out = {}
    for name, var in model.variables.items():
        removed = {id(v): c for v, c in report.removed.get(name, [])}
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
            rows.append(row)
        out[name] = rows
    return out
