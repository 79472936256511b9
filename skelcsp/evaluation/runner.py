"""Runs of the grid, through the batch engine (:mod:`skelcsp.batch`), each in a fresh process.

Every run is a batch job: the cell's generated scene written as YAML, its skeleton, the
configuration's options and the seed. The bench asks the engine for one process per job
(``isolate``): a warm worker keeps a backend's IK memo across jobs on the same scene and
seed, so a configuration run after another would find its IK already solved and its
seconds would not be its own. The engine also stops a run stuck inside a C++ planner at
its deadline without taking the bench down. The seed drives the scene's obstacles, the
backend's IK restarts and planner, and random variable ordering.
"""

from __future__ import annotations

import os
import tempfile

from skelcsp.evaluation.grid import OBSTACLES, SKELETONS, Cell, RunSpec

__all__ = ["GRACE", "run_plan", "write_scenes", "plan_jobs", "describe"]

#: Seconds a run may take beyond the search timeout (interpreter start, imports, scene
#: and robot loading) before it is stopped and counted as timed out.
GRACE = 60.0


def _scene_key(cell: Cell, seed: int) -> tuple:
    # An infeasible cell's scene is built, not drawn: one for every seed.
    return (cell.domain, cell.infeasible, None) if cell.infeasible else (cell.domain, cell.obstacles, seed)


def write_scenes(outdir: str, cells: list[Cell], seeds) -> dict[tuple, str]:
    """Each scene of the cells and seeds as YAML (what ``skelcsp check --scene`` reads):
    (domain set, obstacle level, seed) -> path, and (domain set, kind, None) -> path for
    the infeasible cells."""
    from skelcsp.evaluation.scenegen import generate_scene, infeasible_scene, save_scene

    os.makedirs(outdir, exist_ok=True)
    paths = {}
    for d, kind in sorted({(c.domain, c.infeasible) for c in cells if c.infeasible}):
        path = os.path.join(outdir, f"{d}-{kind}.yaml")
        save_scene(infeasible_scene(kind, domain=d), path, f"skelcsp bench scene: domain {d}, infeasible by "
                   f"construction ({kind})")
        paths[(d, kind, None)] = path
    for d, o in sorted({(c.domain, c.obstacles) for c in cells if not c.infeasible}):
        for seed in seeds:
            scene = generate_scene(OBSTACLES[o], seed=seed, domain=d)
            path = os.path.join(outdir, f"{d}-{o}-seed{seed}.yaml")
            save_scene(scene, path, f"skelcsp bench scene: domain {d}, obstacle level {o}, seed {seed}")
            paths[(d, o, seed)] = path
    return paths


def plan_jobs(plan: list[RunSpec], backend: str, timeout: float, scenes: dict) -> list:
    """The batch job of each run, in plan order (ids number the runs)."""
    from skelcsp.batch import Job
    from skelcsp.schemas.load import builtin

    return [Job(id=i, skeleton=str(builtin(SKELETONS[s.cell.skeleton])),
                scene=scenes[_scene_key(s.cell, s.seed)], backend=backend, preset=s.config.preset,
                seed=s.seed, timeout=timeout, **dict(s.config.overrides))
            for i, s in enumerate(plan)]


def _record(spec: RunSpec, result: dict, timeout: float) -> dict:
    """A run's record in the report: cell, configuration, seed, ``status`` (feasible,
    infeasible, timeout, error), the solver's ``stats``, ``setup_seconds`` and
    ``process_seconds`` (the job's seconds in its worker)."""
    rec = {"cell": spec.cell.name, "skeleton": spec.cell.skeleton, "domain": spec.cell.domain,
           "obstacles": spec.cell.obstacles, "infeasible": spec.cell.infeasible,
           "config": spec.config.name, "seed": spec.seed, "process_seconds": result["seconds"]}
    if result.get("error") == "worker-timeout":
        # Stopped at timeout + grace: a timeout whose counts are unknown.
        return {**rec, "status": "timeout", "killed": True, "stats": {"seconds": timeout}, "error": None}
    if result["status"] == "error":
        return {**rec, "status": "error", "stats": {}, "error": result["reason"]}
    return {**rec, "status": result["status"], "stats": result["stats"], "setup_seconds": result["setup_seconds"],
            "reason": result["reason"], "error": None}


def run_plan(plan: list[RunSpec], backend: str, timeout: float, jobs: int, progress=None) -> list[dict]:
    """Run every spec, ``jobs`` at a time, each in its own process; records in plan order.

    ``progress``: a :class:`skelcsp.batch.Progress` (or anything with ``update(record)``)."""
    from skelcsp import batch

    records: list[dict | None] = [None] * len(plan)
    with tempfile.TemporaryDirectory(prefix="skelcsp-bench-") as tmp:
        scenes = write_scenes(tmp, sorted({s.cell for s in plan}), sorted({s.seed for s in plan}))
        results = batch.run(plan_jobs(plan, backend, timeout, scenes), workers=jobs, isolate=True, grace=GRACE)
        try:
            for result in results:
                i = result["id"]
                records[i] = _record(plan[i], result, timeout)
                if progress is not None:
                    progress.update(records[i])
        finally:
            getattr(results, "close", lambda: None)()   # on Ctrl-C too: stop the workers
    return [r for r in records if r is not None]


def describe(record: dict) -> str:
    """A run as the progress bar names it."""
    return f"{record['cell']} {record['config']} seed {record['seed']}"
