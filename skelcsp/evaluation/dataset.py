"""A generated labelling dataset: scenes from :mod:`skelcsp.evaluation.scenegen` x skeletons.

What a learning-for-TAMP project labels with ``skelcsp batch``: many (scene, skeleton)
pairs, each feasible or not. :func:`write_dataset` writes the scenes as YAML, the
skeletons, and ``jobs.jsonl`` (one job per pair, paths relative to it) into a folder.

Scene ``i`` has the seed ``i`` and ``i % 7`` obstacles on each table, except every fourth
scene: that one is drawn without the generator's keep-clear zones and with ``8 + i % 5``
obstacles a table, which often block every grasp or placement. The skeletons are the paper's P1 and P2 and a P1 that moves
``object02`` instead, which no keep-clear zone protects: together they give feasible and
infeasible pairs.
"""

from __future__ import annotations

import json
import os
import shutil

__all__ = ["SKELETONS", "write_dataset"]

_OBJECT02 = """\
# P1 with object02, which the generated scenes do not keep clear: obstacles may block it.
skeleton:
  - MoveBaseForPickUp(robot, object02, Binit, Breach)
  - PickUpGeneral(gripper, object02, Hinit, Hpre, Hgrasp, Hpost)
  - MoveBaseForPutDown(robot, gripper, object02, table02, Breach, Bplace)
  - PutDownGeneral(gripper, object02, table02, Oplace, Hinit, Hlow, Hplace, Hret)
"""

#: name -> shipped example or YAML text.
SKELETONS = {"P1": "examples/table2.yaml", "P2": "examples/p2.yaml", "P1-object02": _OBJECT02}


def write_dataset(outdir: str, scenes: int, *, skeletons=tuple(SKELETONS), timeout: float | None = 5.0,
                  domain: str = "D1") -> str:
    """Write ``scenes`` scenes x ``skeletons`` as a batch into ``outdir``; returns the path
    of its ``jobs.jsonl``. Job ``i`` pairs scene ``i // len(skeletons)`` with skeleton
    ``i % len(skeletons)``, so consecutive jobs share a scene (and a warm backend)."""
    from skelcsp.evaluation.scenegen import generate_scene, save_scene
    from skelcsp.schemas.load import builtin

    os.makedirs(os.path.join(outdir, "scenes"), exist_ok=True)
    os.makedirs(os.path.join(outdir, "skeletons"), exist_ok=True)
    for name in skeletons:
        path = os.path.join(outdir, "skeletons", f"{name}.yaml")
        source = SKELETONS[name]
        if source.startswith("examples/"):
            shutil.copy(builtin(source), path)
        else:
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(source)
    jobs = os.path.join(outdir, "jobs.jsonl")
    with open(jobs, "w", encoding="utf-8") as out:
        for i in range(scenes):
            keep_clear = i % 4 != 3
            n = i % 7 if keep_clear else 8 + i % 5
            scene = generate_scene(n, seed=i, domain=domain, keep_clear=keep_clear)
            rel = f"scenes/s{i:04d}.yaml"
            save_scene(scene, os.path.join(outdir, rel),
                       f"generated: {n} obstacles per table, seed {i}, keep_clear {keep_clear}")
            for name in skeletons:
                job = {"id": f"s{i:04d}-{name}", "skeleton": f"skeletons/{name}.yaml", "scene": rel, "seed": i}
                if timeout is not None:
                    job["timeout"] = timeout
                out.write(json.dumps(job) + "\n")
    return jobs
