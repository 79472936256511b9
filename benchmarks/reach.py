"""Benchmark: the kinematic reach pre-filter never rejects a hand pose that IK reaches.

    python benchmarks/reach.py [--poses 2000] [--backend pybullet] [--robots mobile-panda pr2 tiago]

For every shipped robot and hand, two sets of targets are asked of the backend's IK (the
configuration the checks use, ``arm_ik``, with the base at the origin):

* the forward kinematics of joint configurations drawn uniformly within the limits, and
* random hand poses in a shell around the reach origin, from 0.7 to 1.05 times the bound,
  where the bound is tight if anywhere.

Every target IK reaches is put to the pre-filter (its distance from the reach origin
against :meth:`ArmIK.reach`). Prints, per hand, how many targets IK reached, the farthest
of them, the bound, and the rejections, which must be 0. Figures, not assertions: this
is not a test. A robot whose URDF is not installed (pip install 'skelcsp[robots]') is
skipped.
"""

from __future__ import annotations

import argparse
import math
import random
import sys
import time

import numpy as np


def _random_rotation(rng: random.Random):
    from skelcsp.schemas.geometry import Pose

    # A uniform quaternion (Shoemake).
    u1, u2, u3 = rng.random(), rng.random(), rng.random()
    q = (math.sqrt(1 - u1) * math.sin(2 * math.pi * u2), math.sqrt(1 - u1) * math.cos(2 * math.pi * u2),
         math.sqrt(u1) * math.sin(2 * math.pi * u3), math.sqrt(u1) * math.cos(2 * math.pi * u3))
    return Pose((0.0, 0.0, 0.0), q)


def run_robot(plugin: str, backend: str, poses: int) -> list[dict]:
    from skelcsp.backends._reach import mount_point
    from skelcsp.backends.robot_files import package_installed
    from skelcsp.plugins import load_backend, load_robot
    from skelcsp.schemas.geometry import Pose
    from skelcsp.schemas.scene import Scene

    desc = load_robot(plugin)
    if desc.urdf.package and not package_installed(desc.urdf.package):
        print(f"{plugin}: skipped ({desc.urdf.package} is not installed)")
        return []
    scene = Scene.model_validate({"robots": {"r": {"plugin": plugin}}})
    b = load_backend(backend)(scene, {"r": desc}, seed=0)
    rows = []
    try:
        origin = mount_point(desc, Pose())
        for hand in desc.hands:
            bound = b._ik.reach("r", hand)
            limits = b.sim.arm_limits("r", hand)
            rng = random.Random(f"reach-benchmark {plugin} {hand}")
            targets = []
            for _ in range(poses // 2):
                q = [rng.uniform(lo, hi) for lo, hi in limits]
                targets.append(b.hand_pose_at("r", hand, Pose(), q))
            while len(targets) < poses:
                d = np.array([rng.gauss(0, 1) for _ in range(3)])
                d /= np.linalg.norm(d)
                p = origin + d * bound * rng.uniform(0.7, 1.05)
                targets.append(Pose(tuple(p)) * _random_rotation(rng))
            reached = rejected = 0
            farthest = 0.0
            start = time.perf_counter()
            for target in targets:
                if b.arm_ik("r", hand, Pose(), target) is None:
                    continue
                reached += 1
                dist = float(np.linalg.norm(np.asarray(target.xyz) - origin))
                farthest = max(farthest, dist)
                rejected += dist > bound
            rows.append({"robot": plugin, "hand": hand, "targets": len(targets), "reached": reached,
                         "farthest": farthest, "bound": bound, "rejected": rejected,
                         "seconds": time.perf_counter() - start})
    finally:
        b.close()
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=2000, help="targets per hand (default 2000)")
    ap.add_argument("--backend", default="pybullet")
    ap.add_argument("--robots", nargs="+", default=["mobile-panda", "pr2", "tiago"])
    args = ap.parse_args(argv)
    print(f"{'robot':<14} {'hand':<10} {'targets':>7} {'IK reached':>10} {'farthest':>9} {'bound':>7} "
          f"{'rejected':>8} {'s':>6}")
    total = 0
    for plugin in args.robots:
        for row in run_robot(plugin, args.backend, args.poses):
            total += row["rejected"]
            print(f"{row['robot']:<14} {row['hand']:<10} {row['targets']:>7} {row['reached']:>10} "
                  f"{row['farthest']:>8.3f}m {row['bound']:>6.3f}m {row['rejected']:>8} {row['seconds']:>6.1f}")
    print(f"pre-filter rejections of IK-reached hand poses: {total}")
    return 0 if total == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
