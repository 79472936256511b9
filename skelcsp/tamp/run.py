"""The TAMP loop from files: plan, check, learn from the failure, plan again."""

from __future__ import annotations

import os
from pathlib import Path

from skelcsp.schemas.errors import InputError, Diagnostic
from skelcsp.schemas.load import read_text

__all__ = ["plan_and_check"]


def plan_and_check(domain: str | Path, problem: str | Path, *, scene: str | Path | None = None,
                   mapping: str | Path | None = None, backend: str = "pybullet", seed: int = 0,
                   options=None, max_plans: int = 5, planner: str = "fast-downward-opt",
                   planner_timeout: float | None = None, backend_options: dict | None = None,
                   on_attempt=None):
    """The whole loop from files: PDDL domain and problem, scene (default: the built-in
    one), mapping (default: ``<domain>.mapping.yaml``); ``backend_options`` are keywords
    of the backend's constructor (``path_budget``). Returns a
    :class:`~skelcsp.tamp.loop.LoopResult`; raises InputError on bad input and
    PluginError without the ``planning`` extra or the backend."""
    from skelcsp.compiler import check_scene, load_robots, options_from
    from skelcsp.plugins import open_backend
    from skelcsp.schemas.load import load_scene
    from skelcsp.tamp.loop import run_loop
    from skelcsp.tamp.mapping import check_against_pddl, default_mapping_path, load_mapping
    from skelcsp.tamp.planner import Task, require_planning

    require_planning()
    problems = []
    for f in (domain, problem):   # both told at once, before the planner is imported
        try:
            read_text(f)
        except InputError as exc:
            problems += exc.problems
    if problems:
        raise InputError(problems)
    mapping_path = Path(mapping) if mapping else default_mapping_path(domain)
    # os.path.exists is False for a name too long to exist; Path.exists raises.
    if not mapping and not os.path.exists(mapping_path):
        raise InputError([Diagnostic(str(mapping_path), None, None, "", "no mapping file next to the PDDL domain",
                                  "write one (see schemas/data/pddl/pick-place.mapping.yaml) or pass --mapping")])
    loaded = load_mapping(mapping_path)
    scene_model = load_scene(scene)
    robots = load_robots(scene_model)
    check_scene(scene_model, robots)
    task = Task(domain, problem)
    names = {"robot": {r.lower() for r in scene_model.robots}, "object": {o.lower() for o in scene_model.objects},
             "plane": {p.lower() for p in scene_model.planes},
             "hand": {h.lower() for d in robots.values() for h in d.hands}}
    check_against_pddl(loaded, task, names)
    with open_backend(backend, scene_model, robots, seed=seed, **(backend_options or {})) as instance:
        return run_loop(task, loaded, scene_model, robots, instance,
                        options if options is not None else options_from("skelcsp", seed=seed),
                        max_plans=max_plans, planner=planner, planner_timeout=planner_timeout,
                        on_attempt=on_attempt)
