"""From files to verdict: load, compile, build the Problem, solve, explain."""

from __future__ import annotations

import re
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import constraint

from skelcsp.compiler._compile import CSPModel, build_model
from skelcsp.compiler._constraints import PredicateCache, PredicateConstraint, resolve
from skelcsp.compiler._solver import FeasibilitySolver, SolverOptions
from skelcsp.schemas.errors import InputError, PluginError, did_you_mean
from skelcsp.schemas.load import LoadedDomain, builtin, load_domain, load_scene
from skelcsp.schemas.scene import Scene
from skelcsp.schemas.skeleton import Skeleton, load_skeleton

__all__ = ["CompiledProblem", "Result", "compile_skeleton", "check", "verify", "load_robots"]


def load_robots(scene: Scene) -> dict:
    """The robot description of every scene robot, errors pointing into the scene."""
    from skelcsp.plugins import load_robot

    located = scene._source
    problems, robots = [], {}
    for rname, robot in scene.robots.items():
        loc = ("robots", rname, "plugin")
        try:
            robots[rname] = load_robot(robot.plugin)
        except PluginError as exc:
            msg = str(exc)
            if located is None:
                raise
            problems.append(located.problem(loc, msg))
            continue
        for hand in robot.hands:
            if hand not in robots[rname].hands:
                problems.append(located.problem(("robots", rname, "hands", hand),
                                                f"robot plugin {robot.plugin!r} has no hand {hand!r}",
                                                did_you_mean(hand, robots[rname].hands)))
    if problems:
        raise InputError(problems)
    return robots


@dataclass
class CompiledProblem:
    """A skeleton compiled against a domain and a scene; solvable on any backend."""

    model: CSPModel
    scene: Scene
    domain: LoadedDomain

    def problem(self, backend, options: SolverOptions = SolverOptions()) -> tuple[constraint.Problem, PredicateCache]:
        """A python-constraint Problem whose solver is ours, and the memo it asks through."""
        cache = PredicateCache(backend)
        solver = FeasibilitySolver(options, priority=self.model.priority(),
                                   action_index=self.model.action_index())
        problem = constraint.Problem(solver)
        for name, var in self.model.variables.items():
            # A plain list keeps candidate identity (a Domain object would be deep-copied).
            problem.addVariable(name, list(var.domain))
        for spec in self.model.constraints:
            problem.addConstraint(PredicateConstraint(spec, self.model, cache), list(spec.scope))
        return problem, cache

    def describe(self) -> dict:
        """What ``skelcsp compile --json`` prints."""
        return {
            "variables": [{"name": v.name, "type": v.type, "domain_size": len(v.domain)}
                          for v in self.model.variables.values()],
            "constraints": [{"predicate": c.predicate, "kind": c.kind, "variables": list(c.own),
                             "scope": list(c.scope), "step": c.step + 1}
                            for c in self.model.constraints],
            "order": self.model.static_order(),
        }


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


def compile_skeleton(skeleton: str | Path | Skeleton | None = None, *, scene: str | Path | Scene | None = None,
                     domain: str | Path | LoadedDomain | None = None) -> CompiledProblem:
    """Load (defaults: the built-in example) and compile. Raises InputError on bad input."""
    loaded = domain if isinstance(domain, LoadedDomain) else load_domain(domain)
    scene_model = scene if isinstance(scene, Scene) else load_scene(scene)
    skel = skeleton if isinstance(skeleton, Skeleton) else load_skeleton(skeleton or builtin("examples/table2.yaml"))
    robots = load_robots(scene_model)
    return CompiledProblem(build_model(loaded, scene_model, skel, robots), scene_model, loaded)


def check(compiled: CompiledProblem, backend, options: SolverOptions = SolverOptions()) -> Result:
    """Solve a compiled skeleton on a backend instance."""
    problem, cache = compiled.problem(backend, options)
    solver = problem.getSolver()
    start = time.perf_counter()
    solution = problem.getSolution()
    report = solver.report
    seconds = time.perf_counter() - start
    model = compiled.model
    stats = {
        "pose_checks": cache.calls["pose"], "path_checks": cache.calls["path"],
        "cache_hits": cache.hits, "backtracks": report.backtracks, "nodes": report.nodes,
        "seconds": round(seconds, 4),
        "seconds_by_kind": {k: round(v, 4) for k, v in sorted(cache.seconds.items())},
        "variables": len(model.variables), "constraints": len(model.constraints),
        "path_constraints": sum(c.kind == "path" for c in model.constraints),
    }
    if solution is not None:
        bindings = {}
        for name in model.variables:
            pose = resolve(name, solution, model)
            bindings[name] = {"type": model.variables[name].type, **pose.to_dict(),
                              "candidate": solution[name].note}
        result = Result("feasible", bindings, list(report.order), stats)
        result.solution = dict(solution)
        result.domains = _domains(report, model, solution)
        return result
    status = "timeout" if report.status == "timeout" else "infeasible"
    reason, details = explain(report, problem, model) if status == "infeasible" else (
        f"no answer within the {options.timeout} s timeout", [])
    result = Result(status, {}, list(report.order), stats, reason, details)
    result.failure = _failure(report, model) if status == "infeasible" else None
    result.domains = _domains(report, model, {})
    return result


def _failure(report, model: CSPModel) -> dict | None:
    failure = report.failure
    if failure is None:
        return None
    constraints = []
    for c in failure.constraints:
        spec = getattr(c, "spec", None)
        if spec is None:
            continue
        step = model.steps[spec.step]
        constraints.append({"predicate": spec.predicate, "kind": spec.kind, "step": spec.step + 1,
                            "action": step.action,
                            "args": {k: v for k, (t, v) in spec.args.items() if t == "task"},
                            "variables": list(spec.own)})
    return {"variable": failure.variable, "type": model.variables[failure.variable].type,
            "stage": failure.stage, "constraints": constraints,
            "assignment": {k: v.note for k, v in (failure.assignment or {}).items()}}


def _domains(report, model: CSPModel, solution: dict) -> dict:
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


_MORE = re.compile(r" \(\+\d+ more\)$")


def _reason(c, assignment: dict) -> str:
    """'predicate: reason', without a backend's '(+N more)' so like reasons count together."""
    return f"{c.spec.predicate}: {_MORE.sub('', c.evaluate(assignment).reason)}"


def explain(report, problem, model: CSPModel) -> tuple[str, list[str]]:
    """Say which constraint emptied which variable's domain, with the backend's reasons."""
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


@dataclass
class Disagreement:
    constraint: str
    verdicts: dict            # backend name -> {"holds", "reason"}


def verify(compiled: CompiledProblem, bindings: dict, backends: dict) -> tuple[int, list[Disagreement]]:
    """Re-check every constraint of a solution on each backend; list where they differ.

    ``bindings`` maps each variable to its PoseCandidate (a solution); ``backends`` maps a
    name to a backend instance. Returns the number of constraints checked and the
    disagreements, each with every backend's verdict and reason.
    """
    model = compiled.model
    caches = {name: PredicateCache(b) for name, b in backends.items()}
    disagreements = []
    for spec in model.constraints:
        verdicts = {name: PredicateConstraint(spec, model, cache).evaluate(bindings)
                    for name, cache in caches.items()}
        if len({v.holds for v in verdicts.values()}) > 1:
            disagreements.append(Disagreement(spec.label, {n: {"holds": v.holds, "reason": v.reason}
                                                           for n, v in verdicts.items()}))
    return len(model.constraints), disagreements
