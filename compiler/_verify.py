"""A solution found on one backend, re-checked constraint by constraint on others."""

from __future__ import annotations

from dataclasses import dataclass

from skelcsp.compiler._constraints import PredicateConstraint
from skelcsp.compiler._memo import VerdictMemo
from skelcsp.compiler._problem import CompiledProblem

__all__ = ["Disagreement", "verify"]


@dataclass
class Disagreement:
    """A constraint the backends judge differently."""

    constraint: str
    verdicts: dict            # backend name -> {"holds", "reason"}


def verify(compiled: CompiledProblem, bindings: dict, backends: dict) -> tuple[int, list[Disagreement]]:
    """Re-check every constraint of a solution on each backend; list where they differ.

    ``bindings`` maps each variable to its PoseCandidate (a solution); ``backends`` maps a
    name to a backend instance. Returns the number of constraints checked and the
    disagreements, each with every backend's verdict and reason.
    """
    model = compiled.model
    memos = {name: VerdictMemo(b) for name, b in backends.items()}
    disagreements = []
    for spec in model.constraints:
        verdicts = {name: PredicateConstraint(spec, model, memo).evaluate(bindings)
                    for name, memo in memos.items()}
        if len({v.holds for v in verdicts.values()}) > 1:
            disagreements.append(Disagreement(spec.label, {n: {"holds": v.holds, "reason": v.reason}
                                                           for n, v in verdicts.items()}))
    return len(model.constraints), disagreements
