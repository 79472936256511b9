"""Why a skeleton is infeasible: which constraint emptied which variable's domain."""

from __future__ import annotations

import re
from collections import Counter

from skelcsp.compiler._compile import CSPModel
from skelcsp.compiler._solver import SolveReport

__all__ = ["explain"]

_MORE = re.compile(r" \(\+\d+ more\)$")


def _reason(c, assignment: dict) -> str:
    """'predicate: reason', without a backend's '(+N more)' so like reasons count together."""
    return f"{c.spec.predicate}: {_MORE.sub('', c.evaluate(assignment).reason)}"


def explain(report: SolveReport, model: CSPModel) -> tuple[str, list[str]]:
    """Say which constraint emptied which variable's domain, with the backend's reasons.

    Returns a one-line reason and details, each ``"<count>x <predicate>: <reason>"``."""
    failure = report.failure
    if failure is None:
        return "no consistent assignment exists over the sampled domains", []
    var = failure.variable
    constraints = list(failure.constraints) if isinstance(failure.constraints, (list, tuple)) else [failure.constraints]
    size = len(model.variables[var].domain)
    reasons: Counter = Counter()
    if failure.stage == "preprocessing":
        for value, c in report.removed.get(var, []):
            if hasattr(c, "evaluate"):
                reasons[_reason(c, {var: value})] += 1
        names = sorted({c.spec.predicate for _, c in report.removed.get(var, []) if hasattr(c, "spec")})
        head = f"all {size} candidates of {var} fail {', '.join(names) or 'a unary constraint'}"
    else:
        context = dict(failure.assignment or {})
        for value in model.variables[var].domain:
            for c in constraints:
                if not hasattr(c, "evaluate") or any(v not in {**context, var: value} for v in c.spec.scope):
                    continue
                if not c.evaluate({**context, var: value}).holds:
                    reasons[_reason(c, {**context, var: value})] += 1
                    break
        bound = ", ".join(f"{k}={v.note or v}" for k, v in sorted(context.items()))
        labels = ", ".join(getattr(c, "name", str(c)) for c in constraints)
        head = f"no candidate of {var} satisfies {labels}" + (f" given {bound}" if bound else "")
    details = [f"{n}x {r}" for r, n in reasons.most_common()]
    if failure.stage != "preprocessing":
        # What node consistency had already removed is part of the story.
        for name, removed in report.removed.items():
            kept = len(model.variables[name].domain) - len(removed)
            why = Counter(_reason(c, {name: v}) for v, c in removed if hasattr(c, "spec"))
            top = "; ".join(f"{n}x {r}" for r, n in why.most_common(2))
            details.append(f"preprocessing kept {kept} of {len(model.variables[name].domain)} "
                           f"candidates of {name} ({top})")
    return head, details
