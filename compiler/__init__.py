"""Compiles a task plan skeleton into a constraint satisfaction problem and solves it.

>>> from skelcsp.compiler import compile_skeleton
>>> compiled = compile_skeleton()          # the built-in example: Table 2 on its scene
>>> [v["domain_size"] for v in compiled.describe()["variables"]]
[16, 24, 8, 24, 16, 10, 24, 8, 24]

The compiler never imports a simulator: :func:`check` takes any backend instance.
"""

from skelcsp.compiler._arrangement import check_scene, scene_problems
from skelcsp.compiler._check import Progress, check
from skelcsp.compiler._constraints import PredicateConstraint, resolve
from skelcsp.compiler._contract import load_catalogue, load_domain
from skelcsp.compiler._memo import VerdictMemo
from skelcsp.compiler._problem import CompiledProblem, compile_skeleton
from skelcsp.compiler._replay import ReplayReport, replay
from skelcsp.compiler._result import Result
from skelcsp.compiler._robots import load_robots
from skelcsp.compiler._sampling import PoseCandidate, placement_grid
from skelcsp.compiler._solver import ORDERINGS, PATH_CHECKS, PRESETS, PROPAGATIONS, SolverOptions, options_from
from skelcsp.compiler._trajectory import (TRAJECTORY_SCHEMA, Trajectory, read_trajectories, timestamps,
                                          trajectory_document)
from skelcsp.compiler._verify import Disagreement, verify

__all__ = ["compile_skeleton", "check", "Progress", "verify", "CompiledProblem", "Result", "Disagreement",
           "PoseCandidate", "placement_grid", "SolverOptions", "PRESETS", "ORDERINGS", "PROPAGATIONS",
           "PATH_CHECKS", "options_from", "load_robots", "load_domain", "load_catalogue", "VerdictMemo",
           "check_scene", "scene_problems", "PredicateConstraint", "resolve", "Trajectory", "trajectory_document",
           "read_trajectories", "timestamps", "replay", "ReplayReport", "TRAJECTORY_SCHEMA"]
