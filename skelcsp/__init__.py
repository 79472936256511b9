"""skelcsp: motion feasibility checking of task plan skeletons as constraint satisfaction.

The public API, loaded lazily so that ``import skelcsp`` imports no simulator::

    import skelcsp

    result = skelcsp.check("plan.yaml", scene="scene.yaml")      # a Result
    print(result.status, result.reason)
    compiled = skelcsp.compile_skeleton("plan.yaml", scene="scene.yaml")
    print(compiled.describe()["order"])

Layers, lowest first (each imports only those below it): :mod:`skelcsp.schemas` (input
models), :mod:`skelcsp.backends` (the geometry contract and its simulators),
:mod:`skelcsp.plugins` (the entry-point registry), :mod:`skelcsp.compiler` (skeleton to
CSP to verdict), then the applications :mod:`skelcsp.tamp`, :mod:`skelcsp.evaluation`,
:mod:`skelcsp.batch`, :mod:`skelcsp.pictures`, :mod:`skelcsp.robot_check`, and last the
command line.
"""

from __future__ import annotations

from skelcsp.schemas.lazy import lazy_exports

__version__ = "0.1.0"

#: public name -> module that defines it
_EXPORTS = {
    "check": "skelcsp._api",
    "verify": "skelcsp._api",
    "compile_skeleton": "skelcsp.compiler",
    "CompiledProblem": "skelcsp.compiler",
    "Result": "skelcsp.compiler",
    "Trajectory": "skelcsp.compiler",
    "SolverOptions": "skelcsp.compiler",
    "PRESETS": "skelcsp.compiler",
    "options_from": "skelcsp.compiler",
    "load_backend": "skelcsp.plugins",
    "load_robot": "skelcsp.plugins",
    "open_backend": "skelcsp.plugins",
    "plan_and_check": "skelcsp.tamp",
    "check_robot": "skelcsp.robot_check",
    "Pose": "skelcsp.schemas.geometry",
    "Scene": "skelcsp.schemas",
    "RobotDescription": "skelcsp.schemas",
    "SkelcspError": "skelcsp.schemas.errors",
    "InputError": "skelcsp.schemas.errors",
    "PluginError": "skelcsp.schemas.errors",
    "Diagnostic": "skelcsp.schemas.errors",
}

__all__ = ["__version__", *_EXPORTS]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
