"""The task planner: PDDL through unified-planning, solved by Fast Downward.

unified-planning and up-fast-downward are the optional extra ``skelcsp[planning]``;
they are imported only here and only when a task problem is read (importing
``unified_planning.shortcuts`` alone takes 1.7 s). :class:`Task` holds one parsed
domain + problem; :meth:`Task.solve` calls Fast Downward; :meth:`Task.add_fact` adds
what the motion layer learned to the initial state.
"""

from __future__ import annotations

import contextlib
import logging
import re
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from skelcsp.schemas.errors import InputError, PluginError, Diagnostic, SkelcspError, did_you_mean
from skelcsp.schemas.limits import MAX_ACTION_COST
from skelcsp.schemas.load import read_text
from skelcsp.tamp.mapping import PddlText

__all__ = ["Task", "PlanOutcome", "require_planning", "PLANNERS", "EXTRA_HINT"]

log = logging.getLogger(__name__)

EXTRA_HINT = "pip install 'skelcsp[planning]' (unified-planning and up-fast-downward)"
#: up-fast-downward's engines: cost-optimal A* with LM-cut, and LAMA's first iteration
#: (satisficing, faster on large problems, ignores action costs while searching).
PLANNERS = ("fast-downward-opt", "fast-downward")


def require_planning() -> None:
    """Check that the planning extra is installed, or raise PluginError saying which
    extra to install."""
    import importlib.util

    # Finding the packages is enough here; importing them costs seconds, paid only when
    # a task problem is read.
    missing = []
    for module in ("unified_planning", "up_fast_downward"):
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):  # a None entry in sys.modules: blocked
            found = False
        if not found:
            missing.append(module.replace("_", "-"))
    if missing:
        raise PluginError(f"`skelcsp plan` needs {' and '.join(missing)}: {EXTRA_HINT}")


@dataclass
class PlanOutcome:
    """One planner call: ``status`` is ``plan``, ``unsolvable`` or ``timeout``."""

    status: str
    actions: list[tuple[str, tuple[str, ...]]] = field(default_factory=list)
    seconds: float = 0.0
    planner_status: str = ""
    log: str = ""

    def texts(self) -> list[str]:
        """The plan as Fast Downward writes it: ``(action arg ...)`` per action."""
        return [f"({name} {' '.join(args)})" if args else f"({name})" for name, args in self.actions]


@contextlib.contextmanager
def _quiet_environment():
    """unified-planning's global environment, for the duration of one call: no credits
    on stdout (``--json`` keeps stdout for JSON) and objects may share a name with a type
    (a robot called ``robot`` of type ``robot`` is natural here). Its warnings (such as
    "cannot establish whether Fast Downward can solve this problem" for real-valued
    costs) go to the log."""
    from unified_planning.environment import get_environment

    env = get_environment()
    saved = (env.credits_stream, env.error_used_name)
    env.credits_stream, env.error_used_name = None, False
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield env
        for w in caught:
            log.info("unified-planning: %s", w.message)
    finally:
        env.credits_stream, env.error_used_name = saved


_UP_WHERE = re.compile(r"line:?\s*(\d+),\s*col(?:umn)?:?\s*(\d+)", re.IGNORECASE)


def _read_error(exc: Exception, text: PddlText, what: str) -> Diagnostic:
    """A unified-planning parse error as a Diagnostic with the file's line."""
    lineno = getattr(exc, "lineno", None)
    col = getattr(exc, "col", None)
    message = getattr(exc, "msg", None) or str(exc)
    if lineno is None:
        m = _UP_WHERE.search(str(exc))
        if m:
            lineno, col = int(m.group(1)), int(m.group(2))
    if isinstance(exc, KeyError):
        # The reader indexes its tables by name: a KeyError is an undeclared name.
        name = str(exc.args[0]) if exc.args else ""
        message = f"undeclared name {name!r}"
        lineno = text.line_of(rf"(?<![\w-]){re.escape(name)}(?![\w-])")
    message = " ".join(str(message).split())
    if isinstance(exc, RecursionError):
        cycle = _type_cycle(text.text)
        if cycle:
            return Diagnostic(text.file, text.line_of(r"\(:types"), None, what,
                              f"cannot read the PDDL {what}: its types form a cycle ({' - '.join(cycle)})",
                              "each type's parents must lead to object")
        message = "it nests too deep"
    # The location is in the Diagnostic already; the reader repeats it in its text.
    message = re.sub(r"\.?\s*(?:found at|Error in expression from|From|Error from)\s+line:.*$", "", message,
                     flags=re.IGNORECASE).strip()
    return Diagnostic(text.file, lineno, col, what, f"cannot read the PDDL {what}: {message}")


def _type_cycle(text: str) -> list[str] | None:
    """A cycle of ``(:types child - parent ...)``, e.g. ``[site, item, site]``, or None."""
    m = re.search(r"\(:types\s([^()]*)\)", re.sub(r";[^\n]*", "", text), re.IGNORECASE)
    if m is None:
        return None
    parent: dict[str, str] = {}
    pending: list[str] = []
    tokens = m.group(1).lower().split()
    for i, token in enumerate(tokens):
        if token == "-" and i + 1 < len(tokens):
            parent.update({child: tokens[i + 1] for child in pending})
            pending = []
        elif i == 0 or tokens[i - 1] != "-":
            pending.append(token)
    for start in parent:
        path, t = [start], parent[start]
        while t in parent and t not in path:
            path.append(t)
            t = parent[t]
        if t in path:
            return path[path.index(t):] + [t]
    return None


#: ``(= (fluent ...) N)`` and ``(increase (total-cost) N)``: the numbers Fast Downward reads.
_NUMBER = re.compile(r"\(\s*(?:=\s*\([^()]*\)|increase\s*\(\s*total-cost\s*\))\s+([^\s()]+)\s*\)", re.IGNORECASE)


def _cost_problems(text: PddlText, what: str) -> list[Diagnostic]:
    """Numbers Fast Downward cannot take (it fails with an internal error on them): costs
    are whole numbers from 0 to :data:`~skelcsp.schemas.limits.MAX_ACTION_COST`."""
    plain = re.sub(r";[^\n]*", lambda m: " " * len(m.group(0)), text.text)
    problems = []
    for m in _NUMBER.finditer(plain):
        raw = m.group(1)
        try:
            ok = float(raw).is_integer() and 0 <= float(raw) <= MAX_ACTION_COST
        except ValueError:   # a fluent, as in (increase (total-cost) (travel-cost ?o))
            continue
        if not ok:
            line = plain.count("\n", 0, m.start(1)) + 1
            column = m.start(1) - (plain.rfind("\n", 0, m.start(1)) + 1) + 1
            problems.append(Diagnostic(text.file, line, column, what, f"cost {raw} cannot be planned with",
                                       f"Fast Downward takes whole-number costs from 0 to {MAX_ACTION_COST:,}"))
    return problems


class Task:
    """A parsed PDDL domain and problem, with the facts learned so far."""

    def __init__(self, domain: str | Path, problem: str | Path):
        require_planning()
        from unified_planning.io import PDDLReader

        self.domain_text = _read(domain)
        self.problem_text = _read(problem)
        # The domain alone first, so an error is blamed on the right file.
        with _quiet_environment():
            try:
                PDDLReader().parse_problem_string(self.domain_text.text, None)
            except Exception as exc:  # the reader raises many kinds; all mean bad input
                raise InputError([_read_error(exc, self.domain_text, "domain")]) from None
            try:
                self.up = PDDLReader().parse_problem_string(self.domain_text.text, self.problem_text.text)
            except Exception as exc:
                raise InputError([_read_error(exc, self.problem_text, "problem")]) from None
        costs = _cost_problems(self.domain_text, "domain") + _cost_problems(self.problem_text, "problem")
        if costs:
            raise InputError(costs)
        self.learned: list[tuple[str, tuple[str, ...]]] = []

    # -- what the domain and problem declare ------------------------------------------
    def actions(self) -> dict[str, list[tuple[str, str]]]:
        """PDDL action name -> [(parameter, type)]."""
        return {a.name: [(p.name, p.type.name) for p in a.parameters] for a in self.up.actions}

    def fluents(self) -> dict[str, list[str]]:
        """Boolean PDDL predicates: name -> parameter types."""
        return {f.name: [p.type.name for p in f.signature] for f in self.up.fluents if f.type.is_bool_type()}

    def objects(self) -> list[tuple[str, str]]:
        """(name, type) of every object of the problem."""
        return [(o.name, o.type.name) for o in self.up.all_objects]

    def type_names(self) -> list[str]:
        return [t.name for t in self.up.user_types]

    def has_type(self, name: str) -> bool:
        return name in self.type_names()

    def ancestors(self, type_name: str) -> list[str]:
        """The type and its ancestors, nearest first."""
        by_name = {t.name: t for t in self.up.user_types}
        out, t = [], by_name.get(type_name)
        while t is not None:
            out.append(t.name)
            t = t.father
        return out

    def is_subtype(self, type_name: str, of: str) -> bool:
        return of in self.ancestors(type_name)

    def negated_in_preconditions(self) -> set[str]:
        """Predicates some action requires to be false."""
        found: set[str] = set()

        def walk(node, negated: bool) -> None:
            if node.is_not():
                walk(node.arg(0), not negated)
                return
            if node.is_fluent_exp():
                if negated:
                    found.add(node.fluent().name)
                return
            for arg in node.args:
                walk(arg, negated)

        for action in self.up.actions:
            for pre in action.preconditions:
                walk(pre, False)
        return found

    # -- learning and planning ---------------------------------------------------------
    def has_fact(self, predicate: str, args: tuple[str, ...]) -> bool:
        """Whether the fact holds in the initial state (given or learned)."""
        return self.up.initial_value(self._fact(predicate, args)).bool_constant_value()

    def add_fact(self, predicate: str, args: tuple[str, ...]) -> None:
        """Make the fact true in the initial state."""
        self.up.set_initial_value(self._fact(predicate, args), True)
        self.learned.append((predicate, tuple(args)))

    def _fact(self, predicate: str, args: tuple[str, ...]):
        try:
            fluent = self.up.fluent(predicate)
        except Exception:
            raise SkelcspError(f"the PDDL domain has no predicate {predicate!r}: "
                               f"{did_you_mean(predicate, self.fluents())}") from None
        return fluent(*(self.up.object(a) for a in args))

    def solve(self, planner: str = PLANNERS[0], timeout: float | None = None) -> PlanOutcome:
        """Call Fast Downward on the problem with everything learned so far."""
        from unified_planning.engines.results import PlanGenerationResultStatus as S

        start = time.perf_counter()
        with _quiet_environment() as env:
            try:
                engine = env.factory.OneshotPlanner(name=planner)
            except Exception as exc:
                raise PluginError(f"no planner {planner!r} ({exc}); expected one of "
                                  f"{', '.join(PLANNERS)}: {EXTRA_HINT}") from None
            with engine:
                try:
                    result = engine.solve(self.up, timeout=timeout)
                except BaseException:
                    # Fast Downward runs in a session of its own, out of reach of Ctrl-C
                    # and of a SIGTERM to this process: stop it before leaving.
                    process = getattr(engine, "_process", None)
                    if process is not None:
                        from unified_planning.engines.pddl_planner import terminate_process

                        terminate_process(process)
                    raise
        seconds = time.perf_counter() - start
        text = "\n".join(m.message for m in (result.log_messages or []))
        status = result.status
        if status in (S.SOLVED_SATISFICING, S.SOLVED_OPTIMALLY):
            actions = [(a.action.name, tuple(p.object().name for p in a.actual_parameters))
                       for a in result.plan.actions]
            return PlanOutcome("plan", actions, seconds, status.name, text)
        if status in (S.UNSOLVABLE_PROVEN, S.UNSOLVABLE_INCOMPLETELY):
            return PlanOutcome("unsolvable", [], seconds, status.name, text)
        if status == S.TIMEOUT:
            return PlanOutcome("timeout", [], seconds, status.name, text)
        tail = "; ".join(line for line in text.splitlines()[-5:] if line.strip())
        raise SkelcspError(f"{planner} failed ({status.name}): {tail or 'no log'}")


def _read(path: str | Path) -> PddlText:
    return PddlText(str(path), read_text(path))
