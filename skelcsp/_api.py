"""The one-call forms of the public API: files (or a compiled problem) in, verdict out."""

from __future__ import annotations

import contextlib
from pathlib import Path

from skelcsp.compiler import CompiledProblem, Result, compile_skeleton, options_from
from skelcsp.compiler import check as _solve
from skelcsp.compiler import verify as _verify
from skelcsp.plugins import open_backend

__all__ = ["check", "verify"]


def _compiled(skeleton, scene, domain) -> CompiledProblem:
    if isinstance(skeleton, CompiledProblem):
        return skeleton
    return compile_skeleton(skeleton, scene=scene, domain=domain)


def check(skeleton: str | Path | CompiledProblem | None = None, *, scene: str | Path | None = None,
          domain: str | Path | None = None, backend: str = "pybullet", seed: int = 0,
          preset: str = "skelcsp", **options) -> Result:
    """Check a skeleton's motion feasibility on a backend plugin.

    ``skeleton`` is a skeleton file (YAML or Fast Downward plan text), a
    :class:`~skelcsp.compiler.CompiledProblem`, or None for the built-in example; ``scene``
    and ``domain`` default to the built-in ones. ``options`` replace fields of the solver
    preset (``ordering``, ``propagation``, ``timeout``, ...). Raises
    :class:`~skelcsp.schemas.errors.InputError` on bad input.

    >>> import skelcsp
    >>> skelcsp.check().status            # the built-in example (the paper's Table 2)  # doctest: +SKIP
    'feasible'
    """
    compiled = _compiled(skeleton, scene, domain)
    solver_options = options_from(preset, seed=seed, **options)
    with open_backend(backend, compiled.scene, compiled.model.robots, seed=seed) as instance:
        return _solve(compiled, instance, solver_options)


def verify(skeleton: str | Path | CompiledProblem | None = None, *, scene: str | Path | None = None,
           domain: str | Path | None = None, backend: str = "pybullet", against: str = "dart",
           seed: int = 0, preset: str = "skelcsp", **options):
    """Solve on ``backend``, then re-check every constraint of the solution on ``against``.

    Returns ``(result, checked, disagreements)``: the verdict on ``backend``, the number of
    constraints re-checked (0 when there is no solution) and the constraints on which the
    backends disagree, each with every backend's verdict and reason.
    """
    compiled = _compiled(skeleton, scene, domain)
    solver_options = options_from(preset, seed=seed, **options)
    with contextlib.ExitStack() as stack:
        backends = {name: stack.enter_context(open_backend(name, compiled.scene, compiled.model.robots,
                                                           seed=seed))
                    for name in dict.fromkeys((backend, against))}
        result = _solve(compiled, backends[backend], solver_options)
        if result.status != "feasible":
            return result, 0, []
        checked, disagreements = _verify(compiled, result.solution, backends)
        return result, checked, disagreements
