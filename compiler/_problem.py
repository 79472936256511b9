"""A compiled skeleton, and the python-constraint Problem it becomes on a backend."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import constraint

from skelcsp.compiler._arrangement import check_scene
from skelcsp.compiler._compile import CSPModel, build_model
from skelcsp.compiler._constraints import PredicateConstraint
from skelcsp.compiler._contract import checked
from skelcsp.compiler._memo import VerdictMemo
from skelcsp.compiler._robots import load_robots
from skelcsp.compiler._solver import FeasibilitySolver, SolverOptions
from skelcsp.schemas.load import LoadedDomain, builtin, load_domain, load_scene
from skelcsp.schemas.scene import Scene
from skelcsp.schemas.skeleton import Skeleton, load_skeleton

__all__ = ["CompiledProblem", "compile_skeleton"]


@dataclass
class CompiledProblem:
    """A skeleton compiled against a domain and a scene; solvable on any backend."""

    model: CSPModel
    scene: Scene
    domain: LoadedDomain

    def csp(self, backend, options: SolverOptions = SolverOptions(), *,
            rejected: list | None = None) -> tuple[constraint.Problem, VerdictMemo]:
        """A python-constraint Problem whose solver is ours, and the memo its constraints ask through.

        ``backend`` is a backend instance, or a :class:`VerdictMemo` shared with other
        searches (the TAMP loop's), which then answers what it was asked before.
        ``rejected``, if given, collects every failing assignment the search asks about
        (:class:`~skelcsp.compiler._constraints.PredicateConstraint`).
        """
        memo = backend.child() if isinstance(backend, VerdictMemo) else VerdictMemo(backend)
        solver = FeasibilitySolver(options, priority=self.model.priority(),
                                   action_index=self.model.action_index())
        problem = constraint.Problem(solver)
        for name, var in self.model.variables.items():
            # A plain list keeps candidate identity (a Domain object would be deep-copied).
            problem.addVariable(name, list(var.domain))
        for spec in self.model.constraints:
            problem.addConstraint(PredicateConstraint(spec, self.model, memo, rejected), list(spec.scope))
        return problem, memo

    def describe(self) -> dict:
        """What ``skelcsp compile --json`` prints."""
        return {
            "variables": [{"name": v.name, "type": v.type, "domain_size": len(v.domain),
                           **({"why_empty": v.why_empty} if not v.domain else {})}
                          for v in self.model.variables.values()],
            "constraints": [{"predicate": c.predicate, "kind": c.kind, "variables": list(c.own),
                             "scope": list(c.scope), "step": c.step + 1}
                            for c in self.model.constraints],
            "order": self.model.static_order(),
        }


def compile_skeleton(skeleton: str | Path | Skeleton | None = None, *, scene: str | Path | Scene | None = None,
                     domain: str | Path | LoadedDomain | None = None) -> CompiledProblem:
    """Load (defaults: the built-in example) and compile. Raises InputError on bad input,
    a catalogue that breaks the backend contract and a scene that cannot exist
    (:func:`check_scene`) included."""
    loaded = checked(domain if isinstance(domain, LoadedDomain) else load_domain(domain))
    scene_model = scene if isinstance(scene, Scene) else load_scene(scene)
    skel = skeleton if isinstance(skeleton, Skeleton) else load_skeleton(skeleton or builtin("examples/table2.yaml"))
    robots = load_robots(scene_model)
    check_scene(scene_model, robots)
    return CompiledProblem(build_model(loaded, scene_model, skel, robots), scene_model, loaded)
