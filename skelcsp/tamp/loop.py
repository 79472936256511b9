"""The TAMP loop (paper, section 1 and Figure 1): plan, check, learn, plan again.

1. Fast Downward solves the task problem (:class:`~skelcsp.tamp.planner.Task`).
2. :class:`SkeletonBuilder` turns the plan into a skeleton for the YAML domain: each PDDL
   action becomes its mapped action schema; task arguments come from the PDDL
   parameters; pose arguments are the pose the state holds now (``current``) or fresh
   pose references (``new Breach`` -> ``Breach``, ``Breach2``, ...), with the initial
   ones from the scene.
3. skelcsp checks the skeleton's motion feasibility.
4. If it is infeasible, :func:`blame` finds the step that breaks it and the predicate
   that fails there, and the step's ``learn`` rule gives a PDDL fact that is added to the
   task problem's initial state (``(blocked-placement object03 table02)``). Back to 1,
   up to a bound.

Which step breaks a skeleton is decided by checking prefixes: the solver's own failure
is the shallowest wipeout of its search, which can sit in an earlier step than the one
that makes the whole skeleton infeasible (every grasp fails *for the first base pose
tried*, while the real obstacle is that no base pose exists at the goal table). The
shortest infeasible prefix is found by bisection; its last step is the one to blame, and
among that step's constraints the one that rejected most candidates names the predicate.
A failure in node consistency (a variable whose every candidate fails a unary
constraint) needs no prefix checks: that step fails whatever came before.
"""

from __future__ import annotations

import re
import time
from collections import Counter
from dataclasses import dataclass, field

from skelcsp.compiler import Result, VerdictMemo, check, compile_skeleton
from skelcsp.schemas.errors import InputError, Diagnostic
from skelcsp.schemas.domain import Atom, matching
from skelcsp.schemas.scene import Scene
from skelcsp.schemas.skeleton import Skeleton, Step
from skelcsp.tamp.mapping import ANY_PREDICATE, CULPRIT, LoadedMapping
from skelcsp.tamp.planner import PlanOutcome, Task

__all__ = ["SkeletonBuilder", "skeleton_text", "Blame", "blame", "culprit", "learn", "Attempt", "LoopResult",
           "run_loop"]


# -- plan -> skeleton ---------------------------------------------------------------------
class SkeletonBuilder:
    """Turns PDDL plans into skeletons of the mapping's YAML domain, for one scene."""

    def __init__(self, mapping: LoadedMapping, scene: Scene, robots: dict):
        self.mapping = mapping
        self.scene = scene
        self.robots = robots
        self.catalogue = mapping.domain.catalogue.predicates
        # Scene spelling of every task name: PDDL readers lowercase names.
        self.names = {n.lower(): n for n in [*scene.robots, *scene.objects, *scene.planes]}
        for desc in robots.values():
            self.names.update({h.lower(): h for h in desc.hands})

    def _initial_state(self) -> tuple[set[Atom], set[str]]:
        """The YAML domain's state facts in the scene's initial state, and the initial
        pose references (fresh names must not clash with them)."""
        state: set[Atom] = set()
        refs: set[str] = set()
        for rname, robot in self.scene.robots.items():
            state.add(Atom("robotAt", (rname, robot.pose_ref)))
            refs.add(robot.pose_ref.lower())
            for hand in self.robots[rname].hands:
                in_scene = robot.hands.get(hand)
                href = in_scene.pose_ref if in_scene else "Hinit"
                state |= {Atom("hasHand", (rname, hand)), Atom("handAt", (hand, href)), Atom("empty", (hand,))}
                refs.add(href.lower())
        for oname in self.scene.objects:
            ref = self.scene.object_pose_ref(oname)
            state.add(Atom("objectAt", (oname, ref)))
            refs.add(ref.lower())
        return state, refs

    def build(self, actions: list[tuple[str, tuple[str, ...]]], file: str) -> Skeleton:
        """The skeleton of one plan; ``file`` names the plan in error messages (its
        steps are its lines). Raises InputError where the PDDL plan does something the
        YAML domain's state does not allow (a mismatch of the two domains)."""
        state, taken = self._initial_state()
        counts: dict[str, int] = {}
        steps, problems = [], []

        def fresh(base: str) -> str:
            n = counts.get(base.lower(), 0)
            while True:
                n += 1
                name = base if n == 1 else f"{base}{n}"
                if name.lower() not in taken:
                    counts[base.lower()] = n
                    taken.add(name.lower())
                    return name

        for i, (pddl_name, args) in enumerate(actions):
            loaded = self.mapping.actions.get(pddl_name.lower())
            where = f"step {i + 1}"
            ground = f"({pddl_name} {' '.join(args)})"
            if loaded is None:
                problems.append(Diagnostic(file, i + 1, None, where, f"PDDL action {pddl_name!r} has no entry in "
                                        f"the mapping {self.mapping.file}"))
                continue
            schema = self.mapping.domain.domain.actions[loaded.schema]
            binding: dict[str, str] = {}
            for yname, src in loaded.sources.items():
                if src.kind == "param":
                    binding[yname] = self.names.get(args[src.index].lower(), args[src.index])
                elif src.kind == "new":
                    binding[yname] = fresh(src.name)
                elif src.kind == "initial":
                    # check_against_pddl made sure the object is one of the scene.
                    binding[yname] = self.scene.object_pose_ref(self.names[args[src.index].lower()])
            self._bind_from_state(schema, binding, state)
            unbound = [y for y, s in loaded.sources.items() if s.kind == "current" and y not in binding]
            if unbound:
                pres = [str(p.atom.ground(binding)) for p in schema.preconditions if set(unbound) & set(p.atom.args)]
                problems.append(Diagnostic(file, i + 1, None, where,
                                        f"{ground} as {loaded.schema}: no state fact says which pose is current "
                                        f"for {', '.join(unbound)} (needs {'; '.join(pres)})",
                                        "the PDDL domain allows a step the YAML domain's state does not"))
                continue
            for eff in schema.effect_atoms:
                if eff.negated:
                    state.difference_update(matching(state, eff, binding))
            for eff in schema.effect_atoms:
                grounded = eff.ground(binding)
                if not eff.negated and all(a in binding for a in eff.args):
                    state.add(Atom(grounded.predicate, grounded.args))
            steps.append(Step(loaded.schema, tuple(binding[p] for p in schema.parameters), file, i + 1))
        if problems:
            raise InputError(problems)
        return Skeleton(tuple(steps), file)

    def _bind_from_state(self, schema, binding: dict[str, str], state: set[Atom]) -> None:
        # Bind what the state determines (the current poses and the schema's extra
        # variables, as the compiler's symbolic run does), until nothing changes: a fact
        # matched later can bind a name an earlier precondition needed (PickUpGeneral's
        # robot comes from hasHand).
        pres = [p.atom for p in schema.preconditions
                if self.catalogue.get(p.atom.predicate) is not None
                and self.catalogue[p.atom.predicate].kind == "state" and not p.atom.negated]
        changed = True
        while changed:
            changed = False
            for atom in pres:
                if all(a in binding for a in atom.args):
                    continue
                matches = matching(state, atom, binding)
                if len(matches) == 1:
                    for a, v in zip(atom.args, matches[0].args):
                        binding.setdefault(a, v)
                    changed = True


def skeleton_text(skeleton: Skeleton) -> list[str]:
    """The skeleton as Fast Downward plan text lines (what ``skelcsp check`` reads)."""
    return [f"({s.action} {' '.join(s.args)})" for s in skeleton.steps]


# -- which step breaks a skeleton ---------------------------------------------------------
@dataclass
class Blame:
    """The step of a failed skeleton to learn from (1-based), the predicates failing
    there (most rejections first) with the backend's reasons, and how that was found."""

    step: int
    predicates: list[str]
    evidence: str
    reasons: list[str] = field(default_factory=list)
    prefix_checks: int = 0
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"step": self.step, "predicates": self.predicates, "evidence": self.evidence,
                "reasons": self.reasons, "prefix_checks": self.prefix_checks,
                "seconds": round(self.seconds, 4)}


def _solve(compiled, backend, options):
    """One search, for its report (status, which constraints rejected values) and the
    memo of the verdicts it was given."""
    problem, memo = compiled.csp(backend, options)
    problem.getSolution()
    return problem.getSolver().report, memo


def _step_predicates(report, step: int) -> list[str]:
    """Predicates of skeleton step ``step`` (1-based), most rejections first."""
    counts: dict[str, int] = {}
    for per_var in report.rejections.values():
        for c, n in per_var.items():
            spec = getattr(c, "spec", None)
            if spec is not None and spec.step + 1 == step:
                counts[spec.predicate] = counts.get(spec.predicate, 0) + n
    return sorted(counts, key=lambda p: -counts[p])


def _step_reasons(memo: VerdictMemo, compiled, step: int, predicate: str) -> list[str]:
    """What the backend said when the step's ``predicate`` failed during one search.

    Verdicts are keyed by hook and arguments, not by step: a hook the step shares with
    another step on the same task arguments (validBasePath of two moves) mixes both."""
    specs = [c for c in compiled.model.constraints if c.step + 1 == step and c.predicate == predicate]
    if not specs:
        return []
    wanted = [{k: v for k, (t, v) in c.args.items() if t == "task"} for c in specs]
    reasons: Counter = Counter()
    for given, verdict in memo.failures(specs[0].hook):
        if any(all(given.get(k) == v for k, v in w.items()) for w in wanted):
            reasons[f"{predicate}: {verdict.reason}"] += 1
    return [f"{n}x {r}" for r, n in reasons.most_common()]


def blame(skeleton: Skeleton, result: Result, scene: Scene, domain, backend, options) -> Blame | None:
    """Find the step that makes an infeasible skeleton infeasible; None if a prefix
    check timed out before a step could be blamed."""
    start = time.perf_counter()
    failure = result.failure or {}
    if failure.get("stage") == "preprocessing" and failure.get("constraints"):
        # Every candidate of a variable fails a constraint of its own step: that step is
        # impossible whatever the steps before it chose.
        step = failure["constraints"][0]["step"]
        preds = list(dict.fromkeys(c["predicate"] for c in failure["constraints"] if c["step"] == step))
        return Blame(step, preds, f"every candidate of {failure['variable']} fails "
                     f"{', '.join(preds)} (node consistency)", list(result.details), 0,
                     time.perf_counter() - start)
    if failure.get("stage") == "sampling" and failure.get("constraints"):
        # The step samples a pose reference no candidate of which exists: whatever came
        # before it, that step cannot be done.
        spec = failure["constraints"][0]
        return Blame(spec["step"], [spec["predicate"]], f"sampling gives {failure['variable']} no candidate",
                     list(result.details), 0, time.perf_counter() - start)
    n = len(skeleton.steps)
    lo, hi, checks, searched = 1, n, 0, {}
    while lo < hi:
        mid = (lo + hi) // 2
        compiled = compile_skeleton(Skeleton(skeleton.steps[:mid], skeleton.file), scene=scene, domain=domain)
        report, memo = _solve(compiled, backend, options)
        checks += 1
        if report.status == "timeout":
            return None
        if report.status == "infeasible":
            hi, searched[mid] = mid, (report, memo, compiled)
        else:
            lo = mid + 1
    if hi not in searched:
        # The whole skeleton is the shortest infeasible prefix: its own search says
        # which of the last step's constraints rejected most.
        compiled = compile_skeleton(skeleton, scene=scene, domain=domain)
        report, memo = _solve(compiled, backend, options)
        checks += 1
        searched[hi] = (report, memo, compiled)
    report, memo, compiled = searched[hi]
    preds = _step_predicates(report, hi)
    reasons = _step_reasons(memo, compiled, hi, preds[0]) if preds else []
    evidence = (f"steps 1-{hi - 1} are motion-feasible together, steps 1-{hi} are not" if hi > 1
                else "step 1 alone is motion-infeasible")
    return Blame(hi, preds, evidence, reasons, checks, time.perf_counter() - start)


# -- the loop -------------------------------------------------------------------------------
@dataclass
class Attempt:
    """One plan of the loop and what became of it."""

    number: int
    plan: list[str]                  # the PDDL plan, Fast Downward's text
    skeleton: list[str]              # the skeleton it became
    planner_seconds: float
    check_seconds: float = 0.0
    status: str = ""                 # feasible | infeasible | timeout
    reason: str | None = None
    details: list = field(default_factory=list)
    failure: dict | None = None
    blame: Blame | None = None
    learned: list[str] = field(default_factory=list)
    note: str = ""                   # why nothing was learned, when nothing was
    result: Result | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        return {"plan_number": self.number, "plan": self.plan, "skeleton": self.skeleton,
                "planner_seconds": round(self.planner_seconds, 4), "check_seconds": round(self.check_seconds, 4),
                "status": self.status, "reason": self.reason, "details": self.details, "failure": self.failure,
                "blame": self.blame.to_dict() if self.blame else None, "learned": self.learned,
                "note": self.note or None, "stats": self.result.stats if self.result else None}


@dataclass
class LoopResult:
    """The loop's verdict: the first motion-feasible plan, or every plan tried and why."""

    status: str                      # feasible | infeasible | timeout
    reason: str
    attempts: list[Attempt]
    planner_calls: int
    seconds: float
    learned: list[str]
    memo_hits: int = 0
    planner_seconds: float = 0.0     # all planner calls, the last one included

    def seconds_by_part(self) -> dict[str, float]:
        """Where the time went: planner calls (the last one, which may find no plan,
        included), motion checks, blame (prefix checks), and the rest (compiling,
        mapping)."""
        planner = self.planner_seconds
        checks = sum(a.check_seconds for a in self.attempts)
        blame = sum(a.blame.seconds for a in self.attempts if a.blame)
        return {"planner": planner, "check": checks, "blame": blame,
                "other": max(0.0, self.seconds - planner - checks - blame)}

    @property
    def feasible(self) -> Attempt | None:
        """The attempt whose plan is motion-feasible, if any."""
        return next((a for a in self.attempts if a.status == "feasible"), None)

    def to_dict(self) -> dict:
        ok = self.feasible
        return {"status": self.status, "reason": self.reason, "planner_calls": self.planner_calls,
                "plans_checked": len(self.attempts), "seconds": round(self.seconds, 4),
                "seconds_by_part": {k: round(v, 4) for k, v in self.seconds_by_part().items()},
                "learned": self.learned, "plan": ok.plan if ok else None,
                "skeleton": ok.skeleton if ok else None,
                "bindings": ok.result.bindings if ok and ok.result else None,
                "attempts": [a.to_dict() for a in self.attempts], "memo_hits": self.memo_hits}


def _fact_text(predicate: str, args: tuple[str, ...]) -> str:
    return f"({predicate} {' '.join(args)})"


_COUNTED = re.compile(r"^(\d+)x (.*)$")


def culprit(found: Blame, scene: Scene, mapping: LoadedMapping,
            actions: list[tuple[str, tuple[str, ...]]]) -> str | None:
    """The movable object the blamed step's reasons name most often: what stands in the
    way. Not counted: the blamed step's own arguments, and every object an earlier step
    moved (its YAML action deletes the object's ``objectAt``: it no longer stands at its
    start). Reasons are counted as the blame lists them (``"12x placeableHandPose:
    robot/panda_hand collides with board"``). The name is lowercased, as PDDL's are; None
    when no other movable object is named."""
    own = {a.lower() for a in actions[found.step - 1][1]}
    for name, args in actions[:found.step - 1]:
        loaded = mapping.actions[name.lower()]
        schema = mapping.domain.domain.actions[loaded.schema]
        for eff in schema.effect_atoms:
            if eff.negated and eff.predicate == "objectAt":
                src = loaded.sources.get(eff.args[0])
                if src is not None and src.kind == "param":
                    own.add(args[src.index].lower())
    words = {o.lower() for o in scene.objects} - own
    counts: Counter = Counter()
    for line in found.reasons:
        m = _COUNTED.match(line)
        n, text = (int(m.group(1)), m.group(2)) if m else (1, line)
        for word in set(re.findall(r"[\w-]+", text.lower())):
            if word in words:
                counts[word] += n
    return counts.most_common(1)[0][0] if counts else None


def learn(task: Task, mapping: LoadedMapping, outcome: PlanOutcome, found: Blame,
          scene: Scene | None = None) -> tuple[list, str]:
    """The new facts the blamed step's ``learn`` rule gives, and a note if there are none.
    A rule naming ``?culprit`` applies when the reasons name one (:func:`culprit`, which
    needs the ``scene``)."""
    name, args = outcome.actions[found.step - 1]
    loaded = mapping.actions[name.lower()]
    blamed = culprit(found, scene, mapping, outcome.actions) if scene is not None else None
    tried = []
    # The most-rejecting predicate first; one without a rule of its own takes `*`.
    for pred in [*found.predicates, ANY_PREDICATE]:
        for group in loaded.learn.get(pred) or loaded.learn.get(ANY_PREDICATE) or ():
            facts = [t.ground(args, blamed) for t in group]
            text = " ".join(_fact_text(*f) for f in facts if f is not None)
            if None in facts or text in tried:
                continue
            if not all(task.has_fact(*f) for f in facts):
                return facts, ""
            tried.append(text)
    step = f"step {found.step} ({name} {' '.join(args)})"
    if tried:
        return [], f"{step} fails, but what its rule teaches is known already: {', '.join(tried)}"
    if any(t.needs_culprit for alts in loaded.learn.values() for group in alts for t in group):
        return [], (f"{step} fails {', '.join(found.predicates) or 'its checks'}, and its reasons name no "
                    f"movable object for ?{CULPRIT}")
    return [], (f"{step} fails {', '.join(found.predicates) or 'its checks'}, and the mapping's `learn` for "
                f"{mapping.key_of(name.lower())} has no rule for that (nor `*`)")


def run_loop(task: Task, mapping: LoadedMapping, scene: Scene, robots: dict, backend, options, *,
             max_plans: int = 5, planner: str = "fast-downward-opt", planner_timeout: float | None = None,
             on_attempt=None) -> LoopResult:
    """Plan, check, learn, until a plan is motion-feasible, the planner finds none, a
    failure teaches nothing, or ``max_plans`` plans have been checked.

    ``backend`` is a backend instance for ``scene``; ``on_attempt(attempt)`` is called as
    each plan is decided (for progress output). Raises InputError when a plan does not map
    onto the YAML domain.
    """
    start = time.perf_counter()
    # One memo for every check of the loop: prefixes of a failed skeleton, and later plans
    # that share its first steps, ask the backend only what no earlier check asked.
    memo = VerdictMemo(backend)
    builder = SkeletonBuilder(mapping, scene, robots)
    attempts: list[Attempt] = []
    calls, planner_seconds = 0, 0.0
    seen: dict[tuple, int] = {}

    def finish(status: str, reason: str) -> LoopResult:
        return LoopResult(status, reason, attempts, calls, time.perf_counter() - start,
                          [_fact_text(*f) for f in task.learned], memo.hits, planner_seconds)

    while True:
        if len(attempts) >= max_plans:
            return finish("infeasible", f"no motion-feasible plan among the first {max_plans} "
                          "(--max-plans); more may exist")
        outcome = task.solve(planner, planner_timeout)
        calls += 1
        planner_seconds += outcome.seconds
        if outcome.status == "unsolvable":
            if not task.learned:
                return finish("infeasible", "the task planner finds no plan for the problem")
            return finish("infeasible", f"no plan is motion-feasible: after learning "
                          f"{len(task.learned)} fact{'s' if len(task.learned) != 1 else ''} from "
                          f"{len(attempts)} failed plan{'s' if len(attempts) != 1 else ''}, "
                          f"the task planner finds no plan")
        if outcome.status == "timeout":
            return finish("timeout", f"the task planner found no plan within {planner_timeout} s")
        key = tuple(outcome.actions)
        if key in seen:
            return finish("infeasible", f"the task planner returned plan {seen[key]} again, although "
                          "what it failed on was learned; the PDDL domain does not use that fact")
        seen[key] = len(attempts) + 1
        number = len(attempts) + 1
        attempt = Attempt(number, outcome.texts(), [], outcome.seconds)
        attempts.append(attempt)
        if not outcome.actions:
            attempt.status, attempt.reason = "feasible", "the goal holds already: the empty plan"
            _report(on_attempt, attempt)
            return finish("feasible", "the goal holds in the initial state")
        skeleton = builder.build(outcome.actions, f"<plan {number} of {task.problem_text.file}>")
        attempt.skeleton = skeleton_text(skeleton)
        compiled = compile_skeleton(skeleton, scene=scene, domain=mapping.domain)
        t = time.perf_counter()
        result = check(compiled, memo, options)
        attempt.check_seconds = time.perf_counter() - t
        attempt.status, attempt.reason, attempt.details = result.status, result.reason, list(result.details)
        attempt.failure, attempt.result = result.failure, result
        if result.status == "feasible":
            _report(on_attempt, attempt)
            return finish("feasible", f"plan {number} is motion-feasible")
        if result.status == "timeout":
            _report(on_attempt, attempt)
            return finish("timeout", f"the motion check of plan {number} timed out; nothing to learn from")
        found = blame(skeleton, result, scene, mapping.domain, memo, options)
        attempt.blame = found
        if found is None:
            attempt.note = "a prefix check timed out: no step could be blamed"
            _report(on_attempt, attempt)
            return finish("timeout", f"plan {number} is infeasible, but finding the step to blame timed out")
        facts, attempt.note = learn(task, mapping, outcome, found, scene)
        for fact in facts:
            task.add_fact(*fact)
        attempt.learned = [_fact_text(*f) for f in facts]
        _report(on_attempt, attempt)
        if not facts:
            return finish("infeasible", f"plan {number} is motion-infeasible and teaches the planner nothing "
                          f"new: {attempt.note}")


def _report(on_attempt, attempt: Attempt) -> None:
    if on_attempt is not None:
        on_attempt(attempt)
