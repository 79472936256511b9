"""Backtracking search for skeleton CSPs (Lee & Kim 2021, sections 4.2-4.4).

:class:`FeasibilitySolver` is a python-constraint ``Solver``: hand it to
``constraint.Problem`` and call ``getSolution()``. One search does, in order:

1. **node consistency** (section 4.2): every unary pose constraint is checked on every
   value of its variable; failing values are dropped and recorded;
2. **backtracking** (Algorithm 1) with a dynamic variable ordering (section 4.3.1) and,
   when a value is bound, the constraints now fully bound checked pose-first, path-last
   (section 4.3.2);
3. **propagation** after each consistent binding (Algorithm 2): forward checking with
   pose constraints only, by default (section 4.4).

The ``skelcsp`` preset goes beyond the paper where the paper spends motion plans on
candidates the search later drops (see :class:`SolverOptions`): path constraints are
**deferred** until every variable has a value that the pose constraints accept, a failed
path constraint **backjumps** to the deepest variable of its scope (conflict-directed
backjumping, Prosser 1993, here on top of forward checking), and its failure is kept as a
**nogood** that forward checking uses to drop the same combination wherever it would
come back. Forward checking is **minimal** (Dent & Mercer 1994): it looks at a
neighbour's values only until one fits.

The solver is generic: it calls a constraint only as ``c(variables, domains,
assignments)`` with every variable of the constraint's scope bound (hypothetically during
propagation), and reads two optional attributes, ``kind`` (``"pose"`` or ``"path"``,
default ``"pose"``) and ``name``. It never uses a constraint's own ``forwardCheck``: all
pruning happens here, so it is the same for every constraint and every call is counted.

It never changes the ``Domain`` objects it is handed: each search works on its own copy
and refers to values by their position in it, so solving a Problem twice gives the same
answer, and values need not be hashable.

After each search ``solver.report`` (a :class:`SolveReport`) says what happened: verdict,
order, counts, which values preprocessing removed, and for an infeasible skeleton the
shallowest wipeout (:class:`Wipeout`) that explains it.
"""

from __future__ import annotations

import random
import time
from collections import Counter, deque
from collections.abc import Hashable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from constraint.solvers import Solver

__all__ = ["FeasibilitySolver", "SolverOptions", "SolveReport", "Wipeout", "PRESETS", "ORDERINGS", "PROPAGATIONS",
           "PATH_CHECKS", "options_from"]

#: The values of :attr:`SolverOptions.ordering`.
ORDERINGS = ("paper", "dependency", "action", "mrv", "degree", "random")
#: The values of :attr:`SolverOptions.path_checks`.
PATH_CHECKS = ("on-bind", "group", "pose-complete")
#: The values of :attr:`SolverOptions.propagation`.
PROPAGATIONS = ("pose-fc", "pose-mfc", "fc", "ac", "none")
KINDS = ("pose", "path")


@dataclass(frozen=True)
class SolverOptions:
    """How :class:`FeasibilitySolver` searches; the defaults are the ``skelcsp`` preset.

    * ``ordering``: which unbound variable to visit next.
      ``paper``: (priority from the compiler, smallest current domain, declaration order);
      ``dependency``: (priority from the compiler, declaration order), static: the
      paper's action order and intra-action dependency without its MRV tie-break;
      ``action``: (action index, declaration order), static;
      ``mrv``: (smallest current domain, most constraints with unbound variables, declaration);
      ``degree``: (most constraints with unbound variables, declaration order);
      ``random``: one static order shuffled with ``seed``.
    * ``propagation`` after a consistent binding:
      ``pose-fc``: forward checking with pose constraints (the paper);
      ``pose-mfc``: minimal forward checking with pose constraints (Dent & Mercer): the
      same wipeouts, found by checking a neighbour's values only up to the first one that
      fits; the rest are checked if and when they are bound. A pose check that needs IK
      costs milliseconds, and most of forward checking's are on values never bound;
      ``fc``: forward checking with every constraint;
      ``ac``: arc consistency maintained over pose constraints;
      ``none``: only check constraints once all their variables are bound.
    * ``preprocessing``: node consistency with unary constraints before search; off, they
      are checked in search like any other constraint. Like propagation, it prunes with
      pose constraints only, except with ``propagation="fc"``: a unary path constraint
      (``validBasePath(Binit, Breach)``) would otherwise plan a motion to every candidate
      instead of to the few that reach search.
    * ``constraint_ordering``: check pose constraints before path constraints.
    * ``path_checks``: when a path constraint is checked.
      ``on-bind``: as soon as its variables are bound (the paper);
      ``group``: once every variable of the priority group of its deepest variable (the
      compiler's action group) is bound as well: a motion is planned only once the
      action it belongs to has poses for all its references;
      ``pose-complete``: once every variable has a value (the pose constraints,
      propagated, accept the whole assignment): a motion is planned only for candidates
      that the rest of the skeleton can be completed with.
      Deferred checks run shallowest first (by the binding depth of the deepest variable
      of each scope), so that a failure never discards a path check that passed before
      it.
    * ``backjumping``: conflict-directed backjumping. A variable left without values
      returns to the deepest earlier variable that took part in ruling them out (a failed
      path constraint: the deepest variable of its scope), skipping the variables in
      between, whose values played no part.
    * ``nogoods``: a failed path constraint is remembered as a nogood, a combination of
      values never bound again: forward checking drops the values that would complete it
      (no backend call), instead of the search rediscovering it.
    * ``seed``: for ``ordering="random"``.
    * ``timeout``: wall-clock seconds for the whole solve, or ``None``.
    """

    ordering: str = "dependency"
    propagation: str = "pose-mfc"
    preprocessing: bool = True
    constraint_ordering: bool = True
    path_checks: str = "pose-complete"
    backjumping: bool = True
    nogoods: bool = True
    seed: int = 0
    timeout: float | None = None

    def __post_init__(self):
        if self.ordering not in ORDERINGS:
            raise ValueError(f"unknown ordering {self.ordering!r}; expected one of {', '.join(ORDERINGS)}")
        if self.propagation not in PROPAGATIONS:
            raise ValueError(
                f"unknown propagation {self.propagation!r}; expected one of {', '.join(PROPAGATIONS)}"
            )
        if self.path_checks not in PATH_CHECKS:
            raise ValueError(
                f"unknown path_checks {self.path_checks!r}; expected one of {', '.join(PATH_CHECKS)}"
            )
        if self.timeout is not None and not self.timeout >= 0:
            raise ValueError(f"timeout must be None or >= 0 seconds, got {self.timeout!r}")


# The paper's search checks a path constraint as soon as its variables are bound, with
# plain chronological backtracking.
_PAPER_SEARCH = {"propagation": "pose-fc", "path_checks": "on-bind", "backjumping": False, "nogoods": False}

# ``skelcsp`` is this library's method (the defaults); ``paper`` is Lee & Kim's, and section
# 5.2 compares it with the two reimplementations after it.
PRESETS: dict[str, SolverOptions] = {
    "skelcsp": SolverOptions(),
    "paper": SolverOptions(ordering="paper", **_PAPER_SEARCH),
    "lozano-perez": SolverOptions(**{**_PAPER_SEARCH, "ordering": "mrv", "propagation": "ac"}),
    "lagriffoul": SolverOptions(ordering="action", **_PAPER_SEARCH),
}


def options_from(preset: str = "skelcsp", **overrides: Any) -> SolverOptions:
    """The options of ``preset`` (a key of :data:`PRESETS`) with some fields replaced."""
    if preset not in PRESETS:
        raise ValueError(f"unknown solver preset {preset!r}; expected one of {', '.join(PRESETS)}")
    try:
        return replace(PRESETS[preset], **overrides)
    except TypeError as error:  # an unknown field name
        raise ValueError(f"bad solver option: {error}") from None


def _label(constraint) -> str:
    # Class name rather than repr: a default repr holds a memory address, which would make
    # messages differ between runs.
    return str(getattr(constraint, "name", None) or type(constraint).__name__)


@dataclass(frozen=True)
class Wipeout:
    """Why a search found no solution: a variable left without values.

    ``constraints`` are the constraints that removed or rejected the variable's values,
    most rejections first; ``assignment`` holds the values of their other variables at
    that moment (empty for preprocessing). ``depth`` is the position in the search path of
    the variable whose binding led there (0 for the first one, and for preprocessing).
    """

    variable: Hashable
    constraints: tuple
    stage: str  # "preprocessing" | "search"
    depth: int
    assignment: dict

    @property
    def constraint(self):
        """The constraint that rejected most values (None if none did)."""
        return self.constraints[0] if self.constraints else None

    def __str__(self) -> str:
        names = ", ".join(_label(c) for c in self.constraints) or "no constraint"
        where = f" given {self.assignment}" if self.assignment else ""
        return f"no value of {self.variable} satisfies {names}{where} ({self.stage}, depth {self.depth})"


@dataclass
class SolveReport:
    """What one search did; see :class:`FeasibilitySolver` for the meaning of each field.

    * ``status``: ``"feasible"``, ``"infeasible"`` or ``"timeout"``.
    * ``solution``: the first solution (in declaration order) or None.
    * ``order``: variables in the order they were bound on the way to the solution; without
      one, the static order (``action``, ``random``) or the order they were first visited.
    * ``nodes``: values tried; ``backtracks``: variables whose values were exhausted;
      ``backjumps``: variables left without trying their other values, because a failure
      below them did not depend on their value (``backjumping``).
    * ``calls``: constraint calls made, by kind (repeats are answered from memory, uncounted).
    * ``removed``: var -> [(value, constraint)] dropped by preprocessing.
    * ``rejections``: var -> {constraint: number of values of var it rejected}, all stages.
    * ``failure``: a :class:`Wipeout` when infeasible.
    * ``binding``: the variable the search is binding now; read while the search runs
      (progress displays), None before the first.
    """

    status: str = "infeasible"
    solution: dict | None = None
    order: list = field(default_factory=list)
    nodes: int = 0
    backtracks: int = 0
    backjumps: int = 0
    calls: dict = field(default_factory=lambda: {"pose": 0, "path": 0})
    seconds: float = 0.0
    removed: dict = field(default_factory=dict)
    rejections: dict = field(default_factory=dict)
    failure: Wipeout | None = None
    binding: Hashable | None = None


class FeasibilitySolver(Solver):
    """python-constraint solver for skeleton CSPs: ``Problem(FeasibilitySolver(options))``.

    ``options`` is a :class:`SolverOptions`, a preset name or None (``skelcsp``).
    ``priority`` maps a variable to its rank for ``ordering="paper"`` and ``"dependency"`` (the compiler gives
    (action group, intra-action dependency depth)); ``action_index`` maps a variable to the
    index of its action for ``ordering="action"``. Missing variables rank 0.

    ``getSolution`` returns the first solution or None; ``getSolutions`` and
    ``getSolutionIter`` enumerate all solutions with the same search (on timeout they stop
    with what was found). Each call replaces ``self.report``.

    Constraints must be hashable (the default identity hash is fine): they key
    ``report.rejections``. Note that ``Problem`` runs every constraint's ``preProcess``
    first and, if that empties a domain, returns None without calling the solver (the
    report then still describes the previous solve); skelcsp's own constraints make
    ``preProcess`` a no-op so that node consistency happens here, counted and explained.
    """

    def __init__(
        self,
        options: SolverOptions | str | None = None,
        *,
        priority: Mapping[Hashable, Any] | None = None,
        action_index: Mapping[Hashable, int] | None = None,
    ):
        if options is None:
            options = PRESETS["skelcsp"]
        elif isinstance(options, str):
            options = options_from(options)
        self.options: SolverOptions = options
        self.priority = dict(priority or {})
        self.action_index = dict(action_index or {})
        self.report: SolveReport | None = None

    def getSolutionIter(self, domains: dict, constraints: list, vconstraints: dict) -> Iterator[dict]:
        """Iterate over solutions; ``self.report`` is updated as the search goes."""
        search = _Search(self, domains, constraints, vconstraints)
        self.report = search.report
        return search.run()

    def getSolution(self, domains: dict, constraints: list, vconstraints: dict) -> dict | None:
        """The first solution, or None (then ``self.report.status`` says why)."""
        solutions = self.getSolutionIter(domains, constraints, vconstraints)
        solution = next(solutions, None)
        solutions.close()
        return solution

    def getSolutions(self, domains: dict, constraints: list, vconstraints: dict) -> list[dict]:
        """All solutions (those found before the timeout, if it struck)."""
        return list(self.getSolutionIter(domains, constraints, vconstraints))


# ---------------------------------------------------------------------------------------
# One search. Everything mutable lives here, so a solver object can be reused.


class _Timeout(Exception):
    pass


@dataclass(frozen=True)
class _Conflict:
    """Why a subtree holds no solution: the bound variables whose values caused it.

    ``entry`` is the deferred path constraint that failed at the leaf, until it reaches
    the variable it rejects (the deepest of its scope), which counts the rejection."""

    variables: frozenset
    entry: _Entry | None = None
    #: The dead end the failure comes from: with backjumping, the one that explains an
    #: infeasible skeleton is at the origin of the conflict that ends the search.
    cause: Wipeout | None = None


@dataclass(eq=False)
class _Entry:
    """A constraint with its scope, as the search sees it."""

    index: int
    constraint: Any
    variables: Sequence  # as given: passed back to the constraint unchanged
    scope: tuple  # distinct variables, in first-occurrence order
    kind: str


class _Search:
    def __init__(self, solver: FeasibilitySolver, domains: dict, constraints: list, vconstraints: dict):
        self.options = options = solver.options
        self.domains = domains  # only ever passed to constraint calls
        self.variables = list(domains)
        self.declared = {v: i for i, v in enumerate(self.variables)}
        # Values are referred to by their index in these private copies.
        self.values = {v: list(domains[v]) for v in self.variables}
        self.alive = {v: [True] * len(self.values[v]) for v in self.variables}
        self.size = {v: len(self.values[v]) for v in self.variables}
        # Which constraint removed each value: the material of failure explanations.
        self.pruned_by: dict[Hashable, list[_Entry | None]] = {v: [None] * self.size[v] for v in self.variables}
        # ... and the bound variables whose values it was given (backjumping's conflicts).
        self.pruned_given: dict[Hashable, list[frozenset]] = {v: [_NONE] * self.size[v] for v in self.variables}
        self.wiped: Wipeout | None = None  # the wipeout of the last failed propagation
        self.trail: list[tuple[Hashable, int]] = []  # pruned (var, index), undone on backtrack
        self.assigned: dict[Hashable, int] = {}  # var -> value index, in binding order
        self.current: dict[Hashable, Any] = {}  # var -> value, what constraints are called with
        # (entry index, value indices of its scope) -> verdict: a constraint's answer
        # depends only on its scope, so it is never asked twice the same question.
        self.known: dict[tuple, bool] = {}
        self.rejected: dict[Hashable, dict[int, int]] = {}  # var -> entry index -> count
        self.visited: dict[Hashable, None] = {}  # first-visit order (an ordered set)
        self.failure: Wipeout | None = None
        self.wipeouts: dict[Hashable, int] = {}  # var -> how often its domain emptied
        self.first_wipeout: dict[Hashable, Wipeout] = {}  # var -> its shallowest wipeout
        self.report = SolveReport()
        self.deadline: float | None = None

        self.priority = {v: _as_tuple(solver.priority.get(v, 0)) for v in self.variables}
        self.action_index = {v: solver.action_index.get(v, 0) for v in self.variables}
        self.static_order: list | None = None
        if options.ordering == "action":
            self.static_order = sorted(self.variables, key=lambda v: (self.action_index[v], self.declared[v]))
        elif options.ordering == "dependency":
            self.static_order = sorted(self.variables, key=lambda v: (self.priority[v], self.declared[v]))
        elif options.ordering == "random":
            self.static_order = list(self.variables)
            random.Random(options.seed).shuffle(self.static_order)

        self._build_tables(constraints, vconstraints)

    # -- tables ------------------------------------------------------------------------
    def _build_tables(self, constraints: list, vconstraints: dict) -> None:
        self.entries: list[_Entry] = []
        by_key: dict[tuple, _Entry] = {}

        def entry_for(constraint, variables) -> _Entry:
            key = (id(constraint), tuple(variables))
            if key not in by_key:
                scope = tuple(dict.fromkeys(variables))
                for v in scope:
                    if v not in self.declared:
                        raise ValueError(f"constraint {_label(constraint)} names unknown variable {v!r}")
                kind = getattr(constraint, "kind", "pose")
                if kind not in KINDS:
                    raise ValueError(
                        f"constraint {_label(constraint)} has kind {kind!r}; expected 'pose' or 'path'"
                    )
                by_key[key] = _Entry(len(self.entries), constraint, variables, scope, kind)
                self.entries.append(by_key[key])
            return by_key[key]

        for constraint, variables in constraints:
            entry_for(constraint, variables)
        # Per variable, vconstraints order first (that is what "constraint ordering off"
        # means), then anything it missed.
        per_var: dict[Hashable, dict[int, _Entry]] = {v: {} for v in self.variables}
        for v in self.variables:
            for constraint, variables in vconstraints.get(v, ()):
                e = entry_for(constraint, variables)
                per_var[v].setdefault(e.index, e)
        for e in self.entries:
            for v in e.scope:
                per_var[v].setdefault(e.index, e)

        pose_first = self.options.constraint_ordering
        # The constraints that may prune values not yet bound: pose constraints (section
        # 4.4), or every constraint when the user asks for full forward checking.
        pruning = KINDS if self.options.propagation == "fc" else ("pose",)
        self.unary = []
        if self.options.preprocessing:
            self.unary = [e for e in self.entries if len(e.scope) == 1 and e.kind in pruning]
        if pose_first:
            self.unary.sort(key=_kind_rank)  # stable: keeps order within a kind
        # What search checks and propagates. Preprocessed constraints are never looked at
        # again.
        preprocessed = {e.index for e in self.unary}
        self.checks: dict[Hashable, list[_Entry]] = {}
        for v in self.variables:
            entries = [e for e in per_var[v].values() if e.index not in preprocessed]
            if pose_first:
                entries.sort(key=_kind_rank)
            self.checks[v] = entries
        # Deferred path constraints are checked at the leaves instead; forward checking
        # with every constraint checks them anyway, so there is nothing to defer.
        self.defer = self.options.path_checks != "on-bind" and self.options.propagation != "fc"
        self.deferred = [e for e in self.entries if e.kind == "path" and e.index not in preprocessed] \
            if self.defer else []
        # With path_checks="group": the variables of each priority group, whose binding
        # completes it.
        self.group_of = {v: self.priority[v][0] for v in self.variables}
        self.group_members: dict = {}
        for v in self.variables:
            self.group_members.setdefault(self.group_of[v], []).append(v)
        # entry index -> failed combinations (value indices of its scope): the nogoods.
        self.nogoods: dict[int, list[tuple]] = {}
        self.path_failures: Counter = Counter()  # entry index -> failed checks

    # -- the run -----------------------------------------------------------------------
    def run(self) -> Iterator[dict]:
        start = time.monotonic()
        if self.options.timeout is not None:
            self.deadline = start + self.options.timeout
        found = 0
        try:
            if not self._preprocess():
                self._finish("infeasible", start)
                return
            if self.options.propagation == "ac" and not self._initial_arc_consistency():
                self._finish("infeasible", start)
                return
            for solution in self._root():
                found += 1
                self._finish("feasible", start, solution)
                yield solution
            self._finish("feasible" if found else "infeasible", start)
        except _Timeout:
            self._finish("timeout", start)

    def _root(self) -> Iterator[dict]:
        final = yield from self._search(0)
        if final is not None and final.cause is not None and self.options.backjumping:
            # Backjumping leaves few dead ends behind, so how often a variable emptied
            # says little; the conflict that ended the search points at the cause.
            self.failure = final.cause

    def _finish(self, status: str, start: float, solution: dict | None = None) -> None:
        r = self.report
        r.status = status
        if r.solution is None and solution is not None:  # keep the first one
            r.solution = dict(solution)
            r.order = list(self.assigned)
        if r.solution is None:
            r.order = list(self.static_order) if self.static_order is not None else list(self.visited)
        r.failure = self.failure if status == "infeasible" else None
        r.seconds = time.monotonic() - start
        r.rejections = {}
        for v in self.variables:
            if v in self.rejected:
                counts: dict = {}
                for index, n in self.rejected[v].items():
                    c = self.entries[index].constraint
                    counts[c] = counts.get(c, 0) + n
                r.rejections[v] = counts

    def _preprocess(self) -> bool:
        """Node consistency (section 4.2): False if a domain becomes empty."""
        for e in self.unary:
            (v,) = e.scope
            for i in self._alive(v):
                if not self._holds(e, {v: i}):
                    self._prune(v, i, e, undoable=False)
                    self.report.removed.setdefault(v, []).append((self.values[v][i], e.constraint))
            if self.size[v] == 0:
                self.failure = Wipeout(v, self._culprits(v), "preprocessing", 0, {})
                return False
        return True

    def _initial_arc_consistency(self) -> bool:
        # Maintaining arc consistency starts from an arc-consistent network.
        arcs = [(v, e) for e in self.entries if e.kind == "pose" and len(e.scope) == 2 for v in e.scope]
        return self._revise_all(arcs, 0)

    def _search(self, depth: int, last=None):
        """Algorithm 1 (BWP), as a generator so that it can also enumerate; ``last`` is
        the variable bound just before.

        Returns (as the generator's value) None if the subtree yielded a solution, else a
        :class:`_Conflict`: the bound variables that the failure depends on.
        """
        complete = len(self.assigned) == len(self.variables)
        if self.deferred and (complete or self._group_done(last)):
            failed = self._check_deferred()
            if failed is not None:
                return _Conflict(frozenset(failed.scope), failed)
        if complete:
            yield {v: self.values[v][self.assigned[v]] for v in self.variables}
            return None
        var = self._select()
        self.visited.setdefault(var, None)
        self.report.binding = var
        rejected_here: dict[int, int] = {}
        went_deeper = found = False
        conflict: set = set()
        # Without backjumping, a deferred path check that fails below var without
        # involving it fails again for each value of var that gets that far: unless some
        # other failure happened below, var passes it on.
        through: set = set()
        deeper = False
        cause: Wipeout | None = None  # of the last value's failure; None: var's own checks
        for i in self._alive(var):
            self.report.nodes += 1
            self._check_time()
            self.assigned[var] = i
            self.current[var] = self.values[var][i]
            rejected = self._first_violation(var)
            if rejected is None:
                mark = len(self.trail)
                if not self._propagate(var, depth):
                    conflict |= self._emptied_by(self.wiped.variable)
                    cause = self.wiped
                else:
                    below = yield from self._search(depth + 1, var)
                    if below is None:
                        found = went_deeper = True
                    elif var not in below.variables and self.options.backjumping:
                        # Nothing var could take changes what failed below: return to the
                        # deepest variable that can.
                        self._undo(mark)
                        del self.assigned[var]
                        del self.current[var]
                        self.report.backjumps += 1
                        return below
                    elif below.entry is not None and var in below.entry.scope:
                        rejected = below.entry  # a deferred path check failed on var's value
                    else:
                        went_deeper = True
                        deeper |= below.entry is None
                        if below.entry is not None:
                            through.add(below.entry)
                        cause = below.cause
                    if below is not None:
                        conflict |= below.variables
                self._undo(mark)
            if rejected is not None:
                rejected_here[rejected.index] = rejected_here.get(rejected.index, 0) + 1
                self._count_rejection(var, rejected)
                conflict.update(rejected.scope)
                cause = None
            del self.assigned[var]
            del self.current[var]
        self.report.backtracks += 1
        if found:
            return None
        # The values forward checking removed before var was chosen failed too.
        conflict |= self._emptied_by(var)
        conflict.discard(var)
        if len(through) == 1 and not deeper:
            return _Conflict(frozenset(conflict), through.pop())
        own = Wipeout(var, self._culprits(var, rejected_here), "search", depth, self._context(var, rejected_here))
        if not went_deeper:  # a dead end: every value of var failed its checks or propagation
            self._record(own)
        return _Conflict(frozenset(conflict), cause=cause or own)

    def _group_done(self, last) -> bool:
        """Whether binding ``last`` completed its group (with ``path_checks="group"``)."""
        if last is None or self.options.path_checks != "group":
            return False
        return all(v in self.assigned for v in self.group_members[self.group_of[last]])

    def _check_deferred(self) -> _Entry | None:
        """At a pose-complete assignment (or group), the first deferred path constraint,
        among those whose variables are bound, that fails.

        A pass followed by a failure that changes one of its variables was spent for
        nothing, so the likeliest failures go first: the constraints that failed before
        in this search (most failures first), then shallowest first (by the deepest
        variable of each scope: a failure backjumps to the deepest variable of its scope,
        so every check before it, which involves only shallower variables, stays valid),
        and among checks on the same deepest variable the widest scope, the most
        constrained motion (from one sampled pose to another rather than to a fixed
        one)."""
        if not self.deferred:
            return None
        depth = {v: k for k, v in enumerate(self.assigned)}
        ready = [e for e in self.deferred if all(v in depth for v in e.scope)]
        failed = self.path_failures
        for e in sorted(ready, key=lambda e: (-failed[e.index], max(depth[v] for v in e.scope), -len(e.scope))):
            if not self._holds(e, {}):
                return e
        return None

    # -- choosing a variable -----------------------------------------------------------
    def _select(self) -> Hashable:
        if self.static_order is not None:
            return next(v for v in self.static_order if v not in self.assigned)
        free = [v for v in self.variables if v not in self.assigned]
        ordering = self.options.ordering
        if ordering == "paper":
            return min(free, key=lambda v: (self.priority[v], self.size[v], self.declared[v]))
        if ordering == "mrv":
            return min(free, key=lambda v: (self.size[v], -self._degree(v), self.declared[v]))
        return min(free, key=lambda v: (-self._degree(v), self.declared[v]))  # degree

    def _degree(self, var) -> int:
        """Constraints var shares with at least one other unbound variable."""
        return sum(1 for e in self.checks[var] if any(u != var and u not in self.assigned for u in e.scope))

    # -- checking and propagating ------------------------------------------------------
    def _first_violation(self, var) -> _Entry | None:
        """The first constraint on var, now fully bound, that fails (pose before path).

        A deferred path constraint is not asked now; with nogoods its remembered
        failures reject the value (they are answered from memory, no backend call)."""
        for e in self.checks[var]:
            if not all(u in self.assigned for u in e.scope):
                continue
            if self.defer and e.kind == "path":
                if self.options.nogoods and self._known(e, {}) is False:
                    return e
            elif not self._holds(e, {}):
                return e
        return None

    def _propagate(self, var, depth: int) -> bool:
        """Algorithm 2 (LFC) after binding var: False if some domain is wiped out (then
        ``self.wiped`` says which)."""
        mode = self.options.propagation
        single, double, learned = [], [], []
        for e in self.checks[var]:
            free = self._free(e)
            if e.kind == "path" and mode != "fc":
                if len(free) == 1 and e.index in self.nogoods:
                    learned.append((free[0], e))
                continue
            if mode == "none":
                continue
            if len(free) == 1:
                single.append((free[0], e))
            elif len(free) == 2 and mode == "ac":
                double += [(free[0], e), (free[1], e)]
        if mode == "pose-mfc":
            for u in dict.fromkeys(u for u, _ in single):
                if not self._support(u, depth):
                    return False
        # Forward-checking arcs first: they are cheaper and shrink the domains the
        # two-variable arcs then search for supports.
        elif not self._revise_all(single + double, depth):
            return False
        for u, e in learned:
            if self._drop_nogoods(u, e) and self.size[u] == 0:
                self._wipe(u, depth)
                return False
        return True

    def _support(self, u, depth: int) -> bool:
        """Minimal forward checking: remove u's values, in order, until one satisfies
        every pose constraint on u whose other variables are bound; False if none does.

        It removes what forward checking would remove up to the first supporting value
        and detects the same wipeouts, without checking the values after it: those are
        checked if and when the search binds them."""
        entries = [e for e in self.checks[u]
                   if e.kind == "pose" and all(w == u or w in self.assigned for w in e.scope)]
        for i in self._alive(u):
            failed = next((e for e in entries if not self._holds(e, {u: i})), None)
            if failed is None:
                return True
            self._prune(u, i, failed)
        self._wipe(u, depth)
        return False

    def _wipe(self, u, depth: int) -> None:
        self.wiped = Wipeout(u, self._culprits(u), "search", depth, self._context(u))
        self._record(self.wiped)

    def _drop_nogoods(self, u, e: _Entry) -> bool:
        """Remove the values of u that complete a remembered failure of e; True if any."""
        where = e.scope.index(u)
        bound = [(k, self.assigned[w]) for k, w in enumerate(e.scope) if w != u]
        changed = False
        for failed in self.nogoods[e.index]:
            i = failed[where]
            if self.alive[u][i] and all(failed[k] == j for k, j in bound):
                self._prune(u, i, e)
                changed = True
        return changed

    def _revise_all(self, arcs: list, depth: int) -> bool:
        """Revise arcs (variable, constraint); with ``ac``, to a fixpoint (AC-3)."""
        queue = deque(arcs)
        queued = {(u, e.index) for u, e in arcs}  # membership only: order comes from the deque
        maintain = self.options.propagation == "ac"
        while queue:
            u, e = queue.popleft()
            queued.discard((u, e.index))
            if not self._revise(u, e):
                continue
            if self.size[u] == 0:
                self._wipe(u, depth)
                return False
            if maintain:
                # u lost values: arcs pointing at u may have lost their support. The arc
                # just revised cannot have (a removed value of u had no support at all).
                for e2 in self.checks[u]:
                    if e2 is e or e2.kind != "pose":
                        continue
                    free = self._free(e2)
                    if len(free) == 2:
                        w = free[1] if free[0] == u else free[0]
                        if (w, e2.index) not in queued:
                            queue.append((w, e2))
                            queued.add((w, e2.index))
        return True

    def _revise(self, u, e: _Entry) -> bool:
        """Remove the values of u that e rules out; True if any was removed.

        With u the only unbound variable of e this is forward checking; with one other
        unbound variable w, a value of u stays if some value of w supports it.
        """
        others = [w for w in e.scope if w != u and w not in self.assigned]
        if len(others) > 1:
            return False
        changed = False
        for i in self._alive(u):
            if others:
                w = others[0]
                ok = any(self._holds(e, {u: i, w: j}) for j in self._alive(w))
            else:
                ok = self._holds(e, {u: i})
            if not ok:
                # Without support the value also depends on what removed w's values:
                # blame every bound variable (sound, if coarse).
                self._prune(u, i, e, given=frozenset(self.assigned) if others else None)
                changed = True
        return changed

    def _key(self, e: _Entry, hypothetical: dict[Hashable, int]) -> tuple:
        return (e.index, tuple(hypothetical[v] if v in hypothetical else self.assigned[v] for v in e.scope))

    def _known(self, e: _Entry, hypothetical: dict[Hashable, int]) -> bool | None:
        """What e answered before under this binding, or None if it was never asked."""
        return self.known.get(self._key(e, hypothetical))

    def _holds(self, e: _Entry, hypothetical: dict[Hashable, int]) -> bool:
        """Ask e, with the current binding plus ``hypothetical`` (var -> value index)."""
        key = self._key(e, hypothetical)
        verdict = self.known.get(key)
        if verdict is None:
            self._check_time()
            assignments = dict(self.current)
            for v, i in hypothetical.items():
                assignments[v] = self.values[v][i]
            self.report.calls[e.kind] += 1
            verdict = self.known[key] = bool(e.constraint(e.variables, self.domains, assignments))
            if not verdict and e.kind == "path":
                self.path_failures[e.index] += 1
                if self.options.nogoods:
                    self.nogoods.setdefault(e.index, []).append(key[1])
        return verdict

    # -- domains -----------------------------------------------------------------------
    def _alive(self, var) -> list[int]:
        return [i for i, a in enumerate(self.alive[var]) if a]

    def _free(self, e: _Entry) -> list:
        return [v for v in e.scope if v not in self.assigned]

    def _prune(self, var, i: int, e: _Entry, undoable: bool = True, given: frozenset | None = None) -> None:
        self.alive[var][i] = False
        self.size[var] -= 1
        self.pruned_by[var][i] = e
        if undoable:
            # The values e was given: the rest of its scope, all bound.
            self.pruned_given[var][i] = given if given is not None else frozenset(e.scope) - {var}
        self._count_rejection(var, e)
        if undoable:
            self.trail.append((var, i))

    def _emptied_by(self, var) -> set:
        """The bound variables whose values removed var's values (its conflict set)."""
        out: set = set()
        for i, a in enumerate(self.alive[var]):
            if not a:
                out |= self.pruned_given[var][i]
        return out

    def _undo(self, mark: int) -> None:
        while len(self.trail) > mark:
            var, i = self.trail.pop()
            self.alive[var][i] = True
            self.size[var] += 1
            self.pruned_by[var][i] = None
            self.pruned_given[var][i] = _NONE

    def _count_rejection(self, var, e: _Entry) -> None:
        counts = self.rejected.setdefault(var, {})
        counts[e.index] = counts.get(e.index, 0) + 1

    def _check_time(self) -> None:
        if self.deadline is not None and time.monotonic() > self.deadline:
            raise _Timeout

    # -- explaining failure ------------------------------------------------------------
    def _record(self, wipeout: Wipeout) -> None:
        # The variable whose domain empties most often is the bottleneck every branch runs
        # into (a base pose no grasp fits, a table with no free placement); the shallowest
        # single dead end can be an accident of the first value tried. Ties go to the
        # shallowest wipeout, then to the first found.
        var = wipeout.variable
        self.wipeouts[var] = self.wipeouts.get(var, 0) + 1
        if var not in self.first_wipeout or wipeout.depth < self.first_wipeout[var].depth:
            self.first_wipeout[var] = wipeout
        best = max(self.first_wipeout, key=lambda v: (self.wipeouts[v], -self.first_wipeout[v].depth))
        self.failure = self.first_wipeout[best]

    def _culprit_counts(self, var, rejected_here: dict[int, int] | None = None) -> dict[int, int]:
        counts: dict[int, int] = {}
        for e in self.pruned_by[var]:
            if e is not None:
                counts[e.index] = counts.get(e.index, 0) + 1
        for index, n in (rejected_here or {}).items():
            counts[index] = counts.get(index, 0) + n
        return counts

    def _culprits(self, var, rejected_here: dict[int, int] | None = None) -> tuple:
        """Constraints that removed or rejected var's values, most first (stable)."""
        counts = self._culprit_counts(var, rejected_here)
        ranked = sorted(counts, key=lambda index: -counts[index])
        return tuple(self.entries[index].constraint for index in ranked)

    def _context(self, var, rejected_here: dict[int, int] | None = None) -> dict:
        """Current values of the other variables of the constraints that emptied var."""
        context = {}
        for index in self._culprit_counts(var, rejected_here):
            for u in self.entries[index].scope:
                if u != var and u in self.current:
                    context[u] = self.current[u]
        return context


_NONE: frozenset = frozenset()


def _as_tuple(priority) -> tuple:
    # Priorities are compared with each other: make ints and tuples comparable.
    return tuple(priority) if isinstance(priority, tuple) else (priority,)


def _kind_rank(e: _Entry) -> int:
    return 0 if e.kind == "pose" else 1
