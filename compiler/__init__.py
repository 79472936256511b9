"""Compiles a task plan skeleton into a constraint satisfaction problem and solves it.

>>> from skelcsp.compiler import compile_skeleton
>>> compiled = compile_skeleton()          # the built-in example: Table 2 on its scene
>>> [v["domain_size"] for v in compiled.describe()["variables"]]
[16, 24, 8, 24, 16, 10, 24, 8, 24]

The compiler never imports a simulator: :func:`check` takes any backend instance.
"""

from skelcsp.compiler._check import CompiledProblem, Result, check, compile_skeleton, load_robots, verify
from skelcsp.compiler._sampling import PoseCandidate, placement_grid
from skelcsp.compiler._solver import PRESETS, SolverOptions, options_from

__all__ = ["compile_skeleton", "check", "CompiledProblem", "Result", "PoseCandidate",
           "SolverOptions", "PRESETS", "options_from", "load_robots", "verify", "placement_grid"]
