"""FeasibilitySolver against brute force, and its ordering, propagation and report."""

from __future__ import annotations

import itertools
import random
import subprocess
import sys
import textwrap
import time

import constraint
import pytest
from constraint import Constraint, FunctionConstraint

from skelcsp.compiler._solver import (
    ORDERINGS,
    PRESETS,
    PROPAGATIONS,
    FeasibilitySolver,
    SolveReport,
    SolverOptions,
    Wipeout,
    options_from,
)


class Pred(Constraint):
    """A constraint as skelcsp's are: a kind, a name, no preProcess, every call logged."""

    def __init__(self, func, kind="pose", name=None, delay=0.0):
        self.func = func
        self.kind = kind
        self.name = name or getattr(func, "__name__", "pred")
        self.delay = delay
        self.calls: list[tuple] = []

    def __call__(self, variables, domains, assignments, forwardcheck=False):
        args = tuple(assignments[v] for v in variables)  # KeyError if a variable is unbound
        self.calls.append(args)
        if self.delay:
            time.sleep(self.delay)
        return self.func(*args)

    def preProcess(self, variables, domains, constraints, vconstraints):
        pass


# Every combination of the paper's switches with the paper's search, and every
# combination of the search switches (deferred path checks, backjumping, nogoods) with
# every ordering and propagation.
PAPER_SEARCH = {"propagation": "pose-fc", "path_checks": "on-bind", "backjumping": False, "nogoods": False}
ALL_OPTIONS = [
    SolverOptions(**{**PAPER_SEARCH, "ordering": o, "propagation": p, "preprocessing": pre,
                     "constraint_ordering": co, "seed": 3})
    for o in ORDERINGS
    for p in PROPAGATIONS
    for pre in (True, False)
    for co in (True, False)
] + [
    SolverOptions(ordering=o, propagation=p, path_checks=paths, backjumping=jump, nogoods=learn, seed=3)
    for o in ORDERINGS
    for p in PROPAGATIONS
    for paths in ("on-bind", "group", "pose-complete")
    for jump in (True, False)
    for learn in (True, False)
    if paths != "on-bind" or jump or learn
]


def random_csp(seed: int):
    """3-6 variables, domains of 2-5 ints, random unary/binary/ternary table constraints."""
    rng = random.Random(seed)
    n = rng.randint(3, 6)
    names = [f"v{i}" for i in range(n)]
    domains = {v: rng.sample(range(6), rng.randint(2, 5)) for v in names}
    constraints = []
    for k in range(rng.randint(1, 2 * n)):
        scope = rng.sample(names, rng.choice([1, 2, 2, 2, 3, 3]))
        density = rng.uniform(0.3, 0.95)
        allowed = {t for t in itertools.product(*(domains[v] for v in scope)) if rng.random() < density}
        func = lambda *args, allowed=allowed: args in allowed  # noqa: E731
        kind = "path" if rng.random() < 0.3 else "pose"
        if kind == "pose" and len(scope) == 2 and rng.random() < 0.3:
            c = FunctionConstraint(func)  # a plain python-constraint constraint, no kind
        else:
            c = Pred(func, kind=kind, name=f"c{k}")
        constraints.append((c, scope))
    priority = {v: (rng.randint(0, 2), rng.randint(0, 1)) for v in names if rng.random() < 0.8}
    action_index = {v: rng.randint(0, 3) for v in names}
    return domains, constraints, priority, action_index


def brute_force(domains, constraints):
    names = list(domains)
    solutions = []
    for values in itertools.product(*(domains[v] for v in names)):
        a = dict(zip(names, values))
        if all(c(scope, domains, a) for c, scope in constraints):
            solutions.append(a)
    return solutions


def make_problem(domains, constraints, options=None, **kwargs):
    p = constraint.Problem(FeasibilitySolver(options, **kwargs))
    for v, d in domains.items():
        p.addVariable(v, list(d))
    for c, scope in constraints:
        p.addConstraint(c, list(scope))
    return p


def logged(constraints):
    return [c for c, _ in constraints if isinstance(c, Pred)]


def clear(constraints):
    for c in logged(constraints):
        c.calls.clear()


# -- correctness against brute force ---------------------------------------------------


@pytest.mark.parametrize("block", range(4))
def test_every_configuration_agrees_with_brute_force(block):
    satisfiable = unsatisfiable = 0
    for seed in range(block * 50, block * 50 + 50):
        domains, constraints, priority, action_index = random_csp(seed)
        expected = brute_force(domains, constraints)
        clear(constraints)
        satisfiable += bool(expected)
        unsatisfiable += not expected
        for options in ALL_OPTIONS:
            p = make_problem(domains, constraints, options, priority=priority, action_index=action_index)
            solution = p.getSolution()
            report = p.getSolver().report
            if expected:
                assert solution in expected, (seed, options)
                assert report.status == "feasible" and report.solution == solution
                assert sorted(report.order) == sorted(domains)
            else:
                assert solution is None, (seed, options)
                assert report.status == "infeasible" and report.failure is not None
            # What the report counts is what the constraints saw, and the search never
            # asks a constraint the same question twice.
            for kind in ("pose", "path"):
                made = sum(len(c.calls) for c in logged(constraints) if c.kind == kind)
                assert made <= report.calls[kind]
            for c in logged(constraints):
                assert len(c.calls) == len(set(c.calls)), (seed, options, c.name)
            clear(constraints)
    assert satisfiable > 20 and unsatisfiable > 5  # the instances exercise both verdicts


def test_report_counts_match_calls_exactly():
    # Only Pred constraints, so every call is visible.
    for seed in range(40):
        domains, constraints, priority, _ = random_csp(seed)
        constraints = [(c if isinstance(c, Pred) else Pred(c._func), s) for c, s in constraints]
        for propagation in PROPAGATIONS:
            clear(constraints)
            p = make_problem(domains, constraints, options_from(propagation=propagation), priority=priority)
            p.getSolution()
            report = p.getSolver().report
            for kind in ("pose", "path"):
                assert report.calls[kind] == sum(len(c.calls) for c in logged(constraints) if c.kind == kind)


@pytest.mark.parametrize("propagation", PROPAGATIONS)
def test_all_solutions_match_brute_force(propagation):
    # Enumeration is a stronger check of propagation: a value pruned wrongly shows up
    # as a missing solution even when another one exists.
    for seed in range(60):
        domains, constraints, priority, action_index = random_csp(seed)
        expected = brute_force(domains, constraints)
        for ordering in ("paper", "mrv", "random"):
            options = options_from(ordering=ordering, propagation=propagation)
            p = make_problem(domains, constraints, options, priority=priority, action_index=action_index)
            found = p.getSolutions()
            key = lambda s: tuple(s[v] for v in domains)  # noqa: E731
            assert sorted(map(key, found)) == sorted(map(key, expected)), (seed, ordering)


# -- determinism and immutability ------------------------------------------------------


def test_solving_twice_gives_the_same_answer_and_counts_and_keeps_domains():
    for seed in range(30):
        domains, constraints, priority, action_index = random_csp(seed)
        p = make_problem(domains, constraints, priority=priority, action_index=action_index)
        before = {v: list(d) for v, d in p._variables.items()}
        first = p.getSolution()
        r1 = p.getSolver().report
        second = p.getSolution()
        r2 = p.getSolver().report
        assert first == second
        for field in ("status", "order", "nodes", "backtracks", "calls", "removed", "rejections", "failure"):
            assert getattr(r1, field) == getattr(r2, field), (seed, field)
        assert {v: list(d) for v, d in p._variables.items()} == before


def test_results_do_not_depend_on_hash_randomization():
    script = textwrap.dedent(
        """
        import constraint
        from skelcsp.compiler._solver import FeasibilitySolver, options_from
        for ordering in ("paper", "mrv", "degree", "random"):
            p = constraint.Problem(FeasibilitySolver(options_from(ordering=ordering, propagation="ac")))
            names = ["alpha", "beta", "gamma", "delta", "eps"]
            for v in names:
                p.addVariable(v, ["x", "y", "z", "w"])
            for a, b in zip(names, names[1:]):
                p.addConstraint(lambda s, t: s != t and s + t not in ("xy", "zw"), [a, b])
            p.addConstraint(lambda s, t: s < t, ["alpha", "eps"])
            sol = p.getSolution()
            r = p.getSolver().report
            print(sol, r.order, r.nodes, r.calls)
        """
    )
    outputs = {
        subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, check=True,
            env={"PYTHONHASHSEED": str(hashseed), "PATH": ""},
        ).stdout
        for hashseed in (1, 2)
    }
    assert len(outputs) == 1


# -- propagation and constraint ordering -----------------------------------------------


def _path_probe():
    always = Pred(lambda x, y: True, kind="path", name="path")
    domains = {"x": [1], "y": [1, 2, 3]}
    return domains, [(always, ["x", "y"])], always


@pytest.mark.parametrize("propagation, path_calls", [("pose-fc", 1), ("ac", 1), ("none", 1), ("fc", 3)])
def test_only_fc_propagates_path_constraints(propagation, path_calls):
    # x is bound first; forward checking with path constraints would ask about all
    # three values of y, checking on assignment asks only about the one bound.
    domains, constraints, path = _path_probe()
    p = make_problem(domains, constraints, options_from("lagriffoul", propagation=propagation))
    assert p.getSolution() == {"x": 1, "y": 1}
    assert p.getSolver().report.calls == {"pose": 0, "path": path_calls}
    assert len(path.calls) == path_calls


def test_fc_prunes_with_pose_before_path():
    pose = Pred(lambda x, y: y >= 3, name="pose")
    path = Pred(lambda x, y: True, kind="path", name="path")
    domains = {"x": [1], "y": [1, 2, 3, 4, 5]}
    p = make_problem(domains, [(path, ["x", "y"]), (pose, ["x", "y"])], options_from("lagriffoul", propagation="fc"))
    assert p.getSolution() == {"x": 1, "y": 3}
    assert path.calls == [(1, 3), (1, 4), (1, 5)]  # never on values the pose constraint ruled out


@pytest.mark.parametrize("ordered, path_calls", [(True, [(3, 0)]), (False, [(1, 0), (2, 0), (3, 0)])])
def test_constraint_ordering_checks_pose_before_path(ordered, path_calls):
    path = Pred(lambda x, y: True, kind="path", name="path")
    pose = Pred(lambda x, y: x == 3, name="pose")
    domains = {"x": [1, 2, 3], "y": [0]}
    options = options_from("lagriffoul", propagation="none", constraint_ordering=ordered)
    # The path constraint is declared first: only constraint ordering puts it last.
    p = make_problem(domains, [(path, ["x", "y"]), (pose, ["x", "y"])], options, action_index={"y": 0, "x": 1})
    assert p.getSolution() == {"x": 3, "y": 0}
    assert path.calls == path_calls


def test_minimal_forward_checking_stops_at_the_first_supporting_value():
    # Binding x: forward checking asks about every value of y, minimal forward checking
    # only until one fits; the search then binds that one.
    c = Pred(lambda x, y: y >= 2)
    domains = {"x": [1], "y": [1, 2, 3, 4]}
    fc = make_problem(domains, [(c, ["x", "y"])], options_from("lagriffoul"), action_index={"y": 1})
    assert fc.getSolution() == {"x": 1, "y": 2}
    assert c.calls == [(1, 1), (1, 2), (1, 3), (1, 4)]
    c.calls.clear()
    mfc = make_problem(domains, [(c, ["x", "y"])], options_from("lagriffoul", propagation="pose-mfc"),
                       action_index={"y": 1})
    assert mfc.getSolution() == {"x": 1, "y": 2}
    assert c.calls == [(1, 1), (1, 2)]


def test_minimal_forward_checking_detects_the_wipeouts_of_forward_checking():
    # y's values each fail one of two constraints: no value supports x=1.
    a = Pred(lambda x, y: y != 1, name="a")
    b = Pred(lambda x, y: y != 2, name="b")
    for propagation in ("pose-fc", "pose-mfc"):
        p = make_problem({"x": [1], "y": [1, 2]}, [(a, ["x", "y"]), (b, ["x", "y"])],
                         options_from("lagriffoul", propagation=propagation))
        assert p.getSolution() is None
        failure = p.getSolver().report.failure
        assert failure.variable == "y" and set(failure.constraints) == {a, b} and p.getSolver().report.nodes == 1


def test_value_checked_by_forward_checking_is_not_checked_again():
    c = Pred(lambda x, y: x != y)
    p = make_problem({"x": [1, 2], "y": [1, 2, 3]}, [(c, ["x", "y"])], options_from("lagriffoul"))
    assert p.getSolution() == {"x": 1, "y": 2}
    assert c.calls == [(1, 1), (1, 2), (1, 3)]


def test_arc_consistency_detects_infeasibility_before_search():
    lt = lambda a, b: a < b  # noqa: E731
    domains = {"x": [1, 2], "y": [1, 2], "z": [1, 2]}
    constraints = [(Pred(lt, name="xy"), ["x", "y"]), (Pred(lt, name="yz"), ["y", "z"])]
    ac = make_problem(domains, constraints, PRESETS["lozano-perez"])
    assert ac.getSolution() is None
    assert ac.getSolver().report.nodes == 0
    fc = make_problem(domains, constraints, PRESETS["paper"])
    assert fc.getSolution() is None
    assert fc.getSolver().report.nodes > 0


def test_arc_consistency_is_maintained_during_search():
    # Binding a turns the ternary t into a binary constraint on b and c; only arc
    # consistency then sees, before going deeper, that a=1 leaves b without values.
    domains = {"a": [1, 2], "b": [1, 2, 3], "c": [1, 2, 3], "d": [1], "e": [1, 3]}
    constraints = [
        (Pred(lambda a, b, c: b == c + a, name="t"), ["a", "b", "c"]),
        (Pred(lambda c, d: d == c, name="cd"), ["c", "d"]),
        (Pred(lambda b, e: e == b, name="be"), ["b", "e"]),
    ]
    expected = {"a": 2, "b": 3, "c": 1, "d": 1, "e": 3}
    ac = make_problem(domains, constraints, options_from(ordering="action", propagation="ac"))
    assert ac.getSolution() == expected
    assert ac.getSolver().report.nodes == 6  # a=1, then a=2 and one value for each of the others
    fc = make_problem(domains, constraints, options_from(ordering="action", propagation="pose-fc"))
    assert fc.getSolution() == expected
    assert fc.getSolver().report.nodes > 6


def test_arc_consistency_runs_to_a_fixpoint():
    # Root AC prunes nothing. Binding a=1 prunes b and d by forward checking; only
    # revising b-c and then c-d (arcs a is not part of) shows that d is left empty.
    eq = lambda s, t: s == t  # noqa: E731
    domains = {v: [1, 2] for v in "abcd"}
    constraints = [
        (Pred(eq, name="ab"), ["a", "b"]),
        (Pred(eq, name="bc"), ["b", "c"]),
        (Pred(eq, name="cd"), ["c", "d"]),
        (Pred(lambda a, d: not (a == 1 and d == 1), name="ad"), ["a", "d"]),
    ]
    ac = make_problem(domains, constraints, options_from(ordering="action", propagation="ac"))
    assert ac.getSolution() == {v: 2 for v in "abcd"}
    assert ac.getSolver().report.nodes == 5  # a=1, then a=2 straight to the solution
    fc = make_problem(domains, constraints, options_from(ordering="action", propagation="pose-fc"))
    assert fc.getSolution() == {v: 2 for v in "abcd"}
    assert fc.getSolver().report.nodes == 7


# -- preprocessing and failure reports -------------------------------------------------


def test_node_consistency_removes_and_records():
    even = Pred(lambda x: x % 2 == 0, name="even")
    p = make_problem({"x": [1, 2, 3, 4], "y": [0, 1]}, [(even, ["x"])])
    assert p.getSolution() == {"x": 2, "y": 0}
    report = p.getSolver().report
    assert report.removed == {"x": [(1, even), (3, even)]}
    assert report.rejections == {"x": {even: 2}}
    assert even.calls == [(1,), (2,), (3,), (4,)]  # once each, never again in search


@pytest.mark.parametrize("propagation", PROPAGATIONS)
def test_unary_path_constraints_are_preprocessed_only_with_full_forward_checking(propagation):
    # validBasePath(Binit, Breach) is unary: planning to every candidate up front would
    # waste the path checks that pose-first pruning saves.
    even = Pred(lambda x: x % 2 == 0, kind="path", name="even")
    p = make_problem({"x": [1, 2, 3, 4]}, [(even, ["x"])], options_from(propagation=propagation))
    assert p.getSolution() == {"x": 2}
    removed = p.getSolver().report.removed
    if propagation == "fc":
        assert even.calls == [(1,), (2,), (3,), (4,)] and removed == {"x": [(1, even), (3, even)]}
    else:
        assert even.calls == [(1,), (2,)] and removed == {}


def test_without_preprocessing_unary_constraints_are_checked_in_search():
    even = Pred(lambda x: x % 2 == 0, name="even")
    p = make_problem({"x": [1, 2, 3, 4]}, [(even, ["x"])], options_from(preprocessing=False))
    assert p.getSolution() == {"x": 2}
    report = p.getSolver().report
    assert report.removed == {}
    assert even.calls == [(1,), (2,)]
    assert report.nodes == 2


def test_failure_by_a_unary_constraint():
    big = Pred(lambda x: x > 10, name="big")
    p = make_problem({"x": [1, 2, 3], "y": [1, 2]}, [(big, ["x"])])
    assert p.getSolution() is None
    report = p.getSolver().report
    assert report.status == "infeasible" and report.nodes == 0
    assert report.failure == Wipeout("x", (big,), "preprocessing", 0, {})
    assert "big" in str(report.failure) and "x" in str(report.failure)


def test_failure_by_a_forward_checking_wipeout():
    lt = Pred(lambda x, y: x < y, name="lt")
    gt = Pred(lambda x, y: x > y, name="gt")
    p = make_problem({"x": [1, 2], "y": [1, 2]}, [(lt, ["x", "y"]), (gt, ["x", "y"])], PRESETS["lagriffoul"])
    assert p.getSolution() is None
    failure = p.getSolver().report.failure
    assert failure.variable == "y" and failure.stage == "search" and failure.depth == 0
    assert set(failure.constraints) == {lt, gt}
    assert failure.assignment == {"x": 1}


def test_failure_by_a_dead_end_names_the_rejecting_constraints_most_first():
    # Path constraints are not forward checked: y's values are rejected one by one.
    narrow = Pred(lambda x, y: y == 3, kind="path", name="narrow")
    never = Pred(lambda x, y: False, kind="path", name="never")
    domains = {"x": [1, 2], "y": [1, 2, 3]}
    p = make_problem(domains, [(narrow, ["x", "y"]), (never, ["x", "y"])], PRESETS["lagriffoul"])
    assert p.getSolution() is None
    report = p.getSolver().report
    assert report.failure == Wipeout("y", (narrow, never), "search", 1, {"x": 1})
    assert report.failure.constraint is narrow
    assert report.order == ["x", "y"]
    assert report.backtracks == 3  # y under x=1, y under x=2, then x


def test_failure_explanation_forgets_prunings_undone_by_backtracking():
    # Under x=1, c1 prunes y=3 and z fails at depth 2 (under y=1 and y=2); under x=2,
    # y=3 is back and every value of y is rejected by p2 alone. z's domain empties most
    # often, so z is the explanation, and the prunings of c1 undone on backtracking are
    # not counted against y.
    c1 = Pred(lambda x, y: not (x == 1 and y == 3), name="c1")
    p2 = Pred(lambda x, y: x != 2, kind="path", name="p2")
    p3 = Pred(lambda x, z: x != 1, kind="path", name="p3")
    domains = {"x": [1, 2], "y": [1, 2, 3], "z": [1]}
    p = make_problem(domains, [(c1, ["x", "y"]), (p2, ["x", "y"]), (p3, ["x", "z"])], PRESETS["lagriffoul"])
    assert p.getSolution() is None
    report = p.getSolver().report
    assert report.failure == Wipeout("z", (p3,), "search", 2, {"x": 1})
    assert report.rejections["y"][p2] == 3


def test_timeout():
    # Pigeonhole: 6 variables, 5 values, all different; each call takes 2 ms.
    names = [f"p{i}" for i in range(6)]
    constraints = [(Pred(lambda a, b: a != b, kind="path", delay=0.002), list(pair))
                   for pair in itertools.combinations(names, 2)]
    p = make_problem({v: range(5) for v in names}, constraints, options_from(timeout=0.05))
    start = time.monotonic()
    assert p.getSolution() is None
    assert time.monotonic() - start < 1.0
    report = p.getSolver().report
    assert report.status == "timeout" and report.failure is None and report.solution is None


# -- variable ordering -----------------------------------------------------------------


def test_paper_ordering_follows_priority_then_current_domain_size():
    # a first by priority; binding it leaves c with one value and b with two, so MRV
    # takes c before b although b is declared first; d has the lowest priority.
    domains = {"d": [1, 2, 3], "b": [1, 2, 3], "c": [1, 2, 3], "a": [1, 2]}
    constraints = [(Pred(lambda a, b: b != a, name="ab"), ["a", "b"]),
                   (Pred(lambda a, c: c == a + 1, name="ac"), ["a", "c"])]
    priority = {"a": (0, 0), "b": (1, 0), "c": (1, 0), "d": (2, 0)}
    p = make_problem(domains, constraints, PRESETS["paper"], priority=priority)
    assert p.getSolution() == {"d": 1, "b": 2, "c": 2, "a": 1}
    assert p.getSolver().report.order == ["a", "c", "b", "d"]
    # Without priorities, MRV alone picks a (two values) then c.
    p = make_problem(domains, constraints, PRESETS["paper"])
    p.getSolution()
    assert p.getSolver().report.order[:2] == ["a", "c"]


def test_dependency_ordering_follows_priority_then_declaration():
    # The same problem: within priority 1, b (declared first) before c, whatever their
    # current domain sizes; the skelcsp preset orders so.
    domains = {"d": [1, 2, 3], "b": [1, 2, 3], "c": [1, 2, 3], "a": [1, 2]}
    constraints = [(Pred(lambda a, b: b != a, name="ab"), ["a", "b"]),
                   (Pred(lambda a, c: c == a + 1, name="ac"), ["a", "c"])]
    priority = {"a": (0, 0), "b": (1, 0), "c": (1, 0), "d": (2, 0)}
    for options in (options_from(ordering="dependency"), PRESETS["skelcsp"]):
        p = make_problem(domains, constraints, options, priority=priority)
        assert p.getSolution() == {"d": 1, "b": 2, "c": 2, "a": 1}
        assert p.getSolver().report.order == ["a", "b", "c", "d"]


def test_priority_may_mix_ints_tuples_and_missing_entries():
    p = make_problem({"x": [1], "y": [1], "z": [1]}, [], priority={"x": (1, 2), "y": 1})
    p.getSolution()
    assert p.getSolver().report.order == ["z", "y", "x"]  # z defaults to 0


def test_action_ordering_is_static():
    p = make_problem({"x": [1, 2, 3], "y": [1]}, [], options_from("lagriffoul"), action_index={"x": 0, "y": 1})
    p.getSolution()
    assert p.getSolver().report.order == ["x", "y"]


def test_mrv_and_degree_orderings():
    # hub is declared last, has the largest domain and the most constraints.
    domains = {"s1": [1, 2], "s2": [1, 2, 3], "s3": [1, 2, 3], "hub": [1, 2, 3, 4]}
    constraints = [(Pred(lambda a, b: a != b), [s, "hub"]) for s in ("s1", "s2", "s3")]
    p = make_problem(domains, constraints, options_from(ordering="degree", propagation="none"))
    p.getSolution()
    assert p.getSolver().report.order[0] == "hub"
    p = make_problem(domains, constraints, options_from(ordering="mrv", propagation="none"))
    p.getSolution()
    assert p.getSolver().report.order[0] == "s1"


def test_random_ordering_is_seed_deterministic():
    names = [f"v{i}" for i in range(8)]

    def order(seed):
        p = make_problem({v: [1] for v in names}, [], options_from(ordering="random", seed=seed))
        p.getSolution()
        return p.getSolver().report.order

    expected = list(names)
    random.Random(7).shuffle(expected)
    assert order(7) == order(7) == expected
    assert len({tuple(order(s)) for s in range(5)}) > 1


# -- options ---------------------------------------------------------------------------


def test_presets_and_options():
    assert PRESETS["skelcsp"] == SolverOptions() == options_from() == FeasibilitySolver().options
    assert PRESETS["paper"] == SolverOptions(ordering="paper", **PAPER_SEARCH)
    assert PRESETS["lozano-perez"] == SolverOptions(**{**PAPER_SEARCH, "ordering": "mrv", "propagation": "ac"})
    assert PRESETS["lagriffoul"] == SolverOptions(ordering="action", **PAPER_SEARCH)
    assert options_from("lagriffoul", seed=4) == SolverOptions(ordering="action", seed=4, **PAPER_SEARCH)
    assert PRESETS["skelcsp"].propagation == "pose-mfc" and PRESETS["skelcsp"].path_checks == "pose-complete"
    assert PRESETS["skelcsp"].ordering == "dependency"
    assert FeasibilitySolver("lozano-perez").options == PRESETS["lozano-perez"]
    with pytest.raises(ValueError, match="unknown solver preset"):
        options_from("nope")
    with pytest.raises(ValueError, match="bad solver option"):
        options_from(colour="red")
    with pytest.raises(ValueError, match="unknown ordering"):
        SolverOptions(ordering="alphabetic")
    with pytest.raises(ValueError, match="unknown propagation"):
        SolverOptions(propagation="gac")


def test_unknown_constraint_kind_is_rejected():
    odd = Pred(lambda x: True, kind="motion", name="odd")
    p = make_problem({"x": [1]}, [(odd, ["x"])])
    with pytest.raises(ValueError, match="kind 'motion'"):
        p.getSolution()


def test_report_is_a_fresh_dataclass_per_solve():
    p = make_problem({"x": [1, 2]}, [])
    p.getSolution()
    first = p.getSolver().report
    p.getSolution()
    assert isinstance(first, SolveReport) and p.getSolver().report is not first
    assert first.calls == {"pose": 0, "path": 0} and first.nodes == 1


# -- the skelcsp search: deferred path checks, backjumping, nogoods ----------------------


@pytest.mark.parametrize("paths", ["group", "pose-complete"])
def test_deferred_path_checks_wait_for_poses(paths):
    # x=1 leaves y (in x's priority group) without values; the paper plans x's path
    # first, skelcsp does not.
    path = Pred(lambda x: True, kind="path", name="path")
    pose = Pred(lambda x, y: y == x, name="pose")
    domains = {"x": [1, 2], "y": [2, 3]}
    constraints = [(path, ["x"]), (pose, ["x", "y"])]
    priority = {"x": (0, 0), "y": (0, 1)}
    p = make_problem(domains, constraints, PRESETS["paper"], priority=priority)
    assert p.getSolution() == {"x": 2, "y": 2}
    assert path.calls == [(1,), (2,)]
    path.calls.clear()
    p = make_problem(domains, constraints, options_from(path_checks=paths), priority=priority)
    assert p.getSolution() == {"x": 2, "y": 2}
    assert path.calls == [(2,)]


def test_deferred_checks_run_shallowest_first_widest_first_among_ties():
    order = []

    def path(name, result=True):
        return Pred(lambda *args: order.append(name) or result, kind="path", name=name)

    domains = {"a": [1], "b": [1], "c": [1]}
    constraints = [(path("bc"), ["b", "c"]), (path("c"), ["c"]), (path("abc"), ["a", "b", "c"]),
                   (path("ab"), ["a", "b"]), (path("a"), ["a"])]
    p = make_problem(domains, constraints, PRESETS["skelcsp"], priority={"a": (0, 0), "b": (0, 1), "c": (0, 2)})
    assert p.getSolution() == {"a": 1, "b": 1, "c": 1}
    assert order == ["a", "ab", "abc", "bc", "c"]


def test_group_deferral_checks_a_group_once_its_variables_are_bound():
    # a and b form group 0, c group 1: a's and (a, b)'s paths are planned after b is
    # bound, before c; c's after c.
    order = []

    def path(name):
        return Pred(lambda *args: order.append(name) or True, kind="path", name=name)

    def pose(name):
        return Pred(lambda *args: order.append(name) or True, name=name)

    domains = {"a": [1], "b": [1], "c": [1]}
    constraints = [(path("a"), ["a"]), (path("ab"), ["a", "b"]), (path("c"), ["c"]), (pose("bc"), ["b", "c"])]
    priority = {"a": (0, 0), "b": (0, 1), "c": (1, 0)}
    p = make_problem(domains, constraints, PRESETS["skelcsp"], priority=priority)
    assert p.getSolution() == {"a": 1, "b": 1, "c": 1}
    assert order == ["bc", "a", "ab", "c"]  # bc: forward checking after b
    order.clear()
    p = make_problem(domains, constraints, options_from(path_checks="pose-complete"), priority=priority)
    p.getSolution()
    assert order == ["bc", "a", "ab", "c"] and p.getSolver().report.nodes == 3


def test_failed_path_checks_go_first_next_time():
    # After (b=1, c=1) failed "bc", the next pose-complete assignment checks "bc" before
    # the shallower "a".
    order = []

    def path(name, func):
        return Pred(lambda *args: order.append((name, args)) or func(*args), kind="path", name=name)

    domains = {"a": [1], "b": [1], "c": [1, 2]}
    constraints = [(path("a", lambda a: True), ["a"]), (path("bc", lambda b, c: c == 2), ["b", "c"])]
    p = make_problem(domains, constraints, PRESETS["skelcsp"], priority={"a": 0, "b": 0, "c": 1})
    assert p.getSolution() == {"a": 1, "b": 1, "c": 2}
    assert order == [("a", (1,)), ("bc", (1, 1)), ("bc", (1, 2))]


def _jump_probe():
    # a's first value fails a path constraint that only a's value decides; b and c have
    # nothing to do with it.
    fail = Pred(lambda a: a == 2, kind="path", name="fail")
    domains = {"a": [1, 2], "b": [1, 2, 3], "c": [1, 2, 3]}
    return domains, [(fail, ["a"])], fail, {"a": (0, 0), "b": (0, 1), "c": (0, 2)}


def test_a_failed_path_check_backjumps_to_the_deepest_variable_of_its_scope():
    domains, constraints, fail, priority = _jump_probe()
    p = make_problem(domains, constraints, PRESETS["skelcsp"], priority=priority)
    assert p.getSolution() == {"a": 2, "b": 1, "c": 1}
    report = p.getSolver().report
    assert fail.calls == [(1,), (2,)]
    assert report.backjumps == 2  # c and b, left without trying their other values
    assert report.nodes == 6      # a, b, c twice
    chronological = make_problem(domains, constraints, options_from(backjumping=False), priority=priority)
    assert chronological.getSolution() == {"a": 2, "b": 1, "c": 1}
    assert chronological.getSolver().report.nodes > report.nodes


def test_without_backjumping_a_failure_is_passed_up_to_the_variable_it_rejects():
    domains, constraints, fail, priority = _jump_probe()
    domains["a"] = [1]
    p = make_problem(domains, constraints, options_from(backjumping=False), priority=priority)
    assert p.getSolution() is None
    report = p.getSolver().report
    assert report.failure == Wipeout("a", (fail,), "search", 0, {})
    assert report.rejections == {"a": {fail: 1}}


def test_backjumping_over_a_wipeout_returns_to_its_cause():
    # Binding c=1 leaves d without values because of a; b plays no part, so the search
    # goes back to a, not to b.
    ad = Pred(lambda a, c, d: a == 2 or c != 1 or d == 9, name="acd")
    domains = {"a": [1, 2], "b": [1, 2, 3], "c": [1], "d": [1, 2]}
    priority = {"a": (0, 0), "b": (0, 1), "c": (0, 2), "d": (0, 3)}
    p = make_problem(domains, [(ad, ["a", "c", "d"])], PRESETS["skelcsp"], priority=priority)
    assert p.getSolution() == {"a": 2, "b": 1, "c": 1, "d": 1}
    assert p.getSolver().report.backjumps == 1
    assert p.getSolver().report.nodes == 7  # a, b, c, then a again and the solution
    chronological = make_problem(domains, [(ad, ["a", "c", "d"])], options_from(backjumping=False),
                                 priority=priority)
    chronological.getSolution()
    assert chronological.getSolver().report.nodes == 11  # c under each value of b first


def test_a_learned_nogood_is_never_bound_again():
    # (b=1, c=1) fails its path check. Later d fails for a=1 and the search goes back to
    # a; under a=2 forward checking drops c=1 for b=1 (the nogood), so the search never
    # binds b=1, c=1 again, and with it never reaches d under b=1.
    bc = Pred(lambda b, c: b != 1, kind="path", name="bc")
    ad = Pred(lambda a, d: a != 1, kind="path", name="ad")
    domains = {"a": [1, 2], "b": [1, 2], "c": [1], "d": [1]}
    priority = {"a": (0, 0), "b": (0, 1), "c": (0, 2), "d": (0, 3)}
    constraints = [(bc, ["b", "c"]), (ad, ["a", "d"])]
    learned = make_problem(domains, constraints, PRESETS["skelcsp"], priority=priority)
    forgetful = make_problem(domains, constraints, options_from(nogoods=False), priority=priority)
    for p in (learned, forgetful):
        clear(constraints)
        assert p.getSolution() == {"a": 2, "b": 2, "c": 1, "d": 1}
        assert bc.calls == [(1, 1), (2, 1)] and ad.calls == [(1, 1), (2, 1)]  # each asked once
    # a=1: b=1 c=1 d=1, b=2 c=1 d=1; a=2: b=1 (c=1 dropped), b=2 c=1 d=1.
    assert learned.getSolver().report.nodes == 12
    assert forgetful.getSolver().report.nodes == 14  # binds b=1, c=1 and d again under a=2


def test_backjumping_enumerates_every_solution():
    # A solution below a variable forbids jumping over it, whatever fails later.
    domains, constraints, fail, priority = _jump_probe()
    p = make_problem(domains, constraints, PRESETS["skelcsp"], priority=priority)
    assert len(p.getSolutions()) == 9
