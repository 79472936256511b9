"""FeasibilitySolver on generic CSPs, against python-constraint's own BacktrackingSolver.

The problems are the kinds python-constraint's solver tests use (products and sums,
string constraints, mixed value types, negative values) and classics (n-queens, a magic
square, AllDifferent and set constraints). Every preset must find exactly the solutions
python-constraint finds, also with some constraints marked as path constraints, which the
``skelcsp`` preset defers and learns nogoods from.
"""

from __future__ import annotations

import itertools

import pytest
from constraint import (
    AllDifferentConstraint,
    AllEqualConstraint,
    BacktrackingSolver,
    ExactSumConstraint,
    FunctionConstraint,
    InSetConstraint,
    MaxProdConstraint,
    MaxSumConstraint,
    MinProdConstraint,
    MinSumConstraint,
    NotInSetConstraint,
    Problem,
    SomeInSetConstraint,
)

from skelcsp.compiler._solver import PRESETS, FeasibilitySolver


def _products(problem):
    problem.addVariable("x", [-1, 0, 1, 2])
    problem.addVariable(100, [1, 2])  # a variable need not be a string
    problem.addConstraint(MaxProdConstraint(2), ["x", 100])
    problem.addConstraint(MinProdConstraint(1), ["x", 100])
    problem.addConstraint(MinSumConstraint(0), ["x"])


def _strings(problem):
    problem.addVariables(["B", "E", "M"], range(10, 40))
    problem.addConstraint("B == E+M")
    problem.addConstraint("M*E >= B")


def _mixed_types(problem):
    for var, domain in {"x": ["a", "b", "c"], "y": [True, False], "z": [0, 1], "delta": ["a", True, 0.2]}.items():
        problem.addVariable(var, domain)
    problem.addConstraint(["x != 'a' or y < z", "y or x != 'b'", "delta == 0.2"])


def _negative_values(problem):
    problem.addVariable("x", [-2, -1, 1])
    problem.addVariable("y", [-2, -1, 0])
    problem.addConstraint("x + y >= -1")


def _queens(n, path_diagonals=False):
    def build(problem):
        cols = range(n)
        problem.addVariables(cols, range(n))
        problem.addConstraint(AllDifferentConstraint(), list(cols))
        for a, b in itertools.combinations(cols, 2):
            c = FunctionConstraint(lambda ra, rb, d=b - a: abs(ra - rb) != d)
            if path_diagonals:
                c.kind = "path"
            problem.addConstraint(c, [a, b])
    return build


def _magic_square(problem):
    cells = list(range(9))
    problem.addVariables(cells, range(1, 10))
    for pair in itertools.combinations(cells, 2):
        problem.addConstraint(lambda a, b: a != b, list(pair))
    lines = [[0, 1, 2], [3, 4, 5], [6, 7, 8], [0, 3, 6], [1, 4, 7], [2, 5, 8], [0, 4, 8], [2, 4, 6]]
    for k, line in enumerate(lines):
        c = ExactSumConstraint(15)
        if k % 2:
            c.kind = "path"
        problem.addConstraint(c, line)


def _sets(problem):
    problem.addVariables("abcde", range(6))
    problem.addConstraint(InSetConstraint({1, 2, 3, 4}), ["a", "b"])
    problem.addConstraint(NotInSetConstraint({0}), ["c", "d", "e"])
    problem.addConstraint(SomeInSetConstraint({5}, n=1, exact=True), list("cde"))
    path = AllEqualConstraint()
    path.kind = "path"
    problem.addConstraint(path, ["a", "e"])
    problem.addConstraint(MaxSumConstraint(9), list("abcde"))
    sum_path = FunctionConstraint(lambda b, c, d: (b + c + d) % 3 != 0)
    sum_path.kind = "path"
    problem.addConstraint(sum_path, ["b", "c", "d"])


PROBLEMS = {
    "products": _products,
    "strings": _strings,
    "mixed types": _mixed_types,
    "negative values": _negative_values,
    "6 queens": _queens(6),
    "6 queens, diagonals as path constraints": _queens(6, path_diagonals=True),
    "magic square": _magic_square,
    "sets": _sets,
}


def _solutions(build, solver):
    problem = Problem(solver)
    build(problem)
    return problem, problem.getSolutions()


def _key(solution):
    return tuple(sorted((repr(k), repr(v)) for k, v in solution.items()))


@pytest.mark.parametrize("preset", list(PRESETS))
@pytest.mark.parametrize("name", list(PROBLEMS))
def test_same_solutions_as_python_constraint(name, preset):
    build = PROBLEMS[name]
    _, expected = _solutions(build, BacktrackingSolver())
    problem, found = _solutions(build, FeasibilitySolver(preset))
    assert sorted(map(_key, found)) == sorted(map(_key, expected))
    assert expected  # every problem here has solutions
    first = problem.getSolution()
    assert _key(first) in set(map(_key, expected))
    assert problem.getSolver().report.status == "feasible"


@pytest.mark.parametrize("preset", list(PRESETS))
def test_seven_queens_has_40_solutions(preset):
    _, found = _solutions(_queens(7, path_diagonals=True), FeasibilitySolver(preset))
    assert len({_key(s) for s in found}) == len(found) == 40


@pytest.mark.parametrize("preset", list(PRESETS))
def test_pigeonhole_is_infeasible(preset):
    # 5 pigeons, 4 holes: every pair different, half of them as path constraints.
    problem = Problem(FeasibilitySolver(preset))
    problem.addVariables(range(5), range(4))
    for k, pair in enumerate(itertools.combinations(range(5), 2)):
        c = FunctionConstraint(lambda a, b: a != b)
        if k % 2:
            c.kind = "path"
        problem.addConstraint(c, list(pair))
    assert problem.getSolution() is None
    report = problem.getSolver().report
    assert report.status == "infeasible" and report.failure is not None
