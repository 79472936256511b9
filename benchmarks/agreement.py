"""Benchmark: where the PyBullet and DART backends agree, and what each costs.

    python benchmarks/agreement.py [--seed 0] [--queries 300] [--path-queries 50] [--runs 5]
                                   [--skip-timing] [--skip-examples] [--skip-queries] [--skip-probes]

Four parts, each printed as it finishes (timing first, on the quietest machine state):

1. **Examples.** Every shipped example (the built-in one, the obstacle levels, the
   infeasible scenes, the two-cycle skeleton P2) is checked on each backend with the same
   seed, in fresh ``skelcsp check --json`` processes; verdicts, failing variables,
   reasons and bindings are compared. Each feasible example is then ``skelcsp verify``-ed
   in both directions (solve on one backend, re-check every constraint on the other).
2. **Random queries.** A seeded query set per predicate hook, drawn from the candidate
   domains of compiled examples (``compile_skeleton`` and the constraint layer of
   ``compiler/_constraints.py`` resolve candidates to world poses and build the World of
   each check), with base poses perturbed: half are domain candidates, a quarter are
   candidates jittered by up to 15 cm and 20 degrees, a quarter are uniform in the scene
   bounds; placements are jittered by up to 5 cm a quarter of the time; a hand pose that
   depends on another (pre-grasp on grasp, place on the held grasp) takes the same
   approach angle 80 % of the time, so most queries get past the pure pose relations to
   IK and collision checks. Both backends answer every query (the order alternates which
   asks first); each call is timed with the backend's IK memo cleared, so a figure is
   the full cost of one query. Afterwards a sample of pose queries is asked again in
   reverse order on fresh memos: the determinism rule of ``backends/protocol.py`` says
   the verdicts must not change.
3. **Timing.** The built-in example's wall time from process start, the two backends'
   runs interleaved (``benchmarks/example.py``'s ``run_once``), with the predicate-call
   counts. Its first run per backend doubles as that example's ``check`` in part 1.
4. **Probes.** The two collision models side by side on the simulator primitives: a
   small cube inside each arm link (hull against hollow mesh) and a box resting on a
   table at gaps around zero, with and without the 1 cm planning margin.

The query set depends only on ``--seed`` and the shipped files, not on the machine.
Figures, not assertions: this is not a test (see ``tests/backends/test_cross_backend.py``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import re
import statistics
import subprocess
import sys
import time
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from example import run_once  # noqa: E402  (benchmarks/example.py)

from skelcsp.compiler import PoseCandidate, PredicateConstraint, compile_skeleton, resolve  # noqa: E402
from skelcsp.backends.protocol import Verdict  # noqa: E402
from skelcsp.backends.scene_model import scene_bounds  # noqa: E402
from skelcsp.schemas.geometry import Pose, wrap_angle  # noqa: E402
from skelcsp.plugins import load_backend  # noqa: E402
from skelcsp.schemas.load import builtin  # noqa: E402

BACKENDS = ("pybullet", "dart")
EX = "examples/"

#: (label, skeleton, scene); None = the built-in default (table2.yaml on table2-scene).
EXAMPLES = [
    ("built-in (table2.yaml, table2-scene)", None, None),
    ("table2 on table2-O2", None, "table2-O2.yaml"),
    ("table2 on table2-O3", None, "table2-O3.yaml"),
    ("p2 on table2-scene", "p2.yaml", None),
    ("table2 on table2-blocked", None, "table2-blocked.yaml"),
    ("table2 on table3-blocked", None, "table3-blocked.yaml"),
    ("table2 on table3-infeasible", None, "table3-infeasible.yaml"),
]

#: Compiled examples the random queries are drawn from: free, cluttered, blocked, and
#: the two-cycle skeleton (a placed object in the world of the second cycle).
QUERY_SOURCES = [
    ("table2-scene", None, None),
    ("table2-O3", None, "table2-O3.yaml"),
    ("table2-blocked", None, "table2-blocked.yaml"),
    ("p2/table2-O2", "p2.yaml", "table2-O2.yaml"),
]

POSE_HOOKS = ["reachable_base_pose", "placeable_base_pose", "graspable_hand_pose",
              "pregraspable_hand_pose", "postgraspable_hand_pose", "placeable_object_pose",
              "placeable_hand_pose", "lowerable_hand_pose", "retractable_hand_pose"]
PATH_HOOKS = ["valid_base_path", "valid_hand_path"]


def _path(name: str | None) -> str | None:
    return None if name is None else str(builtin(EX + name))


def _cli_args(skeleton, scene) -> list[str]:
    out = []
    if skeleton is not None:
        out.append(_path(skeleton))
    if scene is not None:
        out += ["--scene", _path(scene)]
    return out


def _run_cli(args: list[str]) -> tuple[int, dict, float]:
    cmd = [sys.executable, "-m", "skelcsp", *args]
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if proc.returncode not in (0, 1, 3):
        sys.exit(f"{' '.join(cmd)} failed (exit {proc.returncode}):\n{proc.stderr}")
    return proc.returncode, json.loads(proc.stdout), wall


def _norm(reason: str) -> str:
    """A reason with its numbers masked, so like reasons count together."""
    reason = re.sub(r" \(\+\d+ more\)$", "", reason or "")
    return re.sub(r"[-+]?\d+(\.\d+)?", "#", reason)


# -- part 3: timing, interleaved ---------------------------------------------------------
def timing(runs: int, seed: int) -> dict:
    extra = ["--seed", str(seed)]
    walls: dict[str, list[float]] = {b: [] for b in BACKENDS}
    results: dict[str, list[dict]] = {b: [] for b in BACKENDS}
    for i in range(runs):
        order = BACKENDS if i % 2 == 0 else BACKENDS[::-1]
        for b in order:
            wall, result = run_once(b, extra)
            walls[b].append(wall)
            results[b].append(result)
    print(f"\n== built-in example, wall time from process start ({runs} interleaved runs each)")
    print(f"  {'backend':<9} {'median s':>8} {'min':>6} {'max':>6} {'solve s':>8} "
          f"{'pose':>5} {'path':>5} {'nodes':>5} {'backtr':>6}  counts identical")
    for b in BACKENDS:
        s = results[b][0]["stats"]
        counts = {(r["stats"]["pose_checks"], r["stats"]["path_checks"], r["stats"]["nodes"]) for r in results[b]}
        solve = statistics.median(r["stats"]["seconds"] for r in results[b])
        print(f"  {b:<9} {statistics.median(walls[b]):8.3f} {min(walls[b]):6.2f} {max(walls[b]):6.2f} "
              f"{solve:8.3f} {s['pose_checks']:5d} {s['path_checks']:5d} {s['nodes']:5d} "
              f"{s['backtracks']:6d}  {len(counts) == 1}")
        print(f"    seconds by kind (run 1): {s['seconds_by_kind']}")
    ratio = statistics.median(walls["dart"]) / statistics.median(walls["pybullet"])
    sratio = (statistics.median(r["stats"]["seconds"] for r in results["dart"])
              / statistics.median(r["stats"]["seconds"] for r in results["pybullet"]))
    print(f"  ratio dart/pybullet: wall {ratio:.2f}, solve {sratio:.2f}")
    return {b: results[b][0] for b in BACKENDS}


# -- part 1: the shipped examples --------------------------------------------------------
def examples(seed: int, builtin_results: dict | None) -> None:
    print("\n== shipped examples: `check` on each backend (seed %d)" % seed)
    same_verdict = same_bindings = 0
    feasible = []
    for label, skel, scene in EXAMPLES:
        res = {}
        for b in BACKENDS:
            if skel is None and scene is None and builtin_results:
                res[b] = builtin_results[b]
            else:
                _, res[b], _ = _run_cli(["check", "--json", "--backend", b, "--seed", str(seed),
                                         *_cli_args(skel, scene)])
        pb, dt = res["pybullet"], res["dart"]
        agree = pb["status"] == dt["status"]
        detail = ""
        if pb["status"] == "feasible" and dt["status"] == "feasible":
            same = pb["bindings"] == dt["bindings"]
            same_bindings += same
            differ = sorted(k for k in pb["bindings"] if pb["bindings"][k] != dt["bindings"].get(k))
            detail = "same bindings" if same else f"bindings differ in {', '.join(differ)}"
        elif pb["status"] == "infeasible" and dt["status"] == "infeasible":
            fv = [(r["failure"] or {}).get("variable") for r in (pb, dt)]
            same_reason = pb["reason"] == dt["reason"]
            detail = (f"failing variable {fv[0]}" + ("" if fv[0] == fv[1] else f" / {fv[1]}")
                      + ("; same reason" if same_reason else f"; reasons: {pb['reason']!r} / {dt['reason']!r}"))
            agree = agree and fv[0] == fv[1]
        same_verdict += agree
        counts = " ".join(f"{b}: {r['stats']['pose_checks']}+{r['stats']['path_checks']}" for b, r in res.items())
        print(f"  {label:<36} {pb['status']:>10} / {dt['status']:<10} {'agree' if agree else 'DIFFER'}  "
              f"{detail}  [pose+path calls {counts}]")
        if pb["status"] == "feasible" or dt["status"] == "feasible":
            feasible.append((label, skel, scene, res))
    print(f"  verdicts agree on {same_verdict} of {len(EXAMPLES)} examples "
          f"(infeasible ones: same failing variable); identical bindings on {same_bindings}")

    print("\n== `skelcsp verify` both directions on the feasible examples")
    total_c = total_d = 0
    causes: Counter = Counter()
    for label, skel, scene, res in feasible:
        for solve, against in (BACKENDS, BACKENDS[::-1]):
            rc, out, wall = _run_cli(["verify", "--json", "--backend", solve, "--against", against,
                                      "--seed", str(seed), *_cli_args(skel, scene)])
            n, d = out["constraints"], len(out["disagreements"])
            total_c += n
            total_d += d
            print(f"  {label:<36} solve {solve:<8} re-check {against:<8} {out['status']:<10} "
                  f"{n:3d} constraints, {d} disagree, exit {rc} ({wall:.1f} s)")
            if not out["disagreements"]:
                continue
            found = _verify_causes(skel, scene, res[solve]["bindings"], out["disagreements"], seed)
            for dis, cause in zip(out["disagreements"], found):
                causes[cause] += 1
                print(f"      ({cause}) {dis['constraint']}: " + "; ".join(
                    f"{k} {'holds' if v['holds'] else 'fails: ' + v['reason']}" for k, v in dis["verdicts"].items()))
    print(f"  re-checked {total_c} constraints in all, {total_d} disagreements"
          + (": " + ", ".join(f"{c} {n}" for c, n in causes.most_common()) if causes else ""))


def _verify_causes(skel, scene, bindings: dict, disagreements: list, seed: int) -> list[str]:
    """The cause (see :func:`_cause`) of each disagreement ``skelcsp verify`` reported,
    re-asked in this process on the solution ``bindings`` (a check's, same backend and
    seed: the solve inside verify is the same deterministic search)."""
    compiled = compile_skeleton(_path(skel), scene=_path(scene))
    model = compiled.model
    solution = {}
    for name, var in model.variables.items():
        matches = [c for c in var.domain if c.note == bindings[name]["candidate"]]
        if len(matches) != 1:
            return ["?"] * len(disagreements)
        solution[name] = matches[0]
    by_label = {spec.label: i for i, spec in enumerate(model.constraints)}
    pair = {b: load_backend(b)(compiled.scene, model.robots, seed=seed) for b in BACKENDS}
    out = []
    try:
        for dis in disagreements:
            ci = by_label[dis["constraint"]]
            spec = model.constraints[ci]
            q = Query(0, ci, tuple(sorted((v, solution[v]) for v in spec.scope)))
            got = {b: Verdict(v["holds"], v["reason"]) for b, v in dis["verdicts"].items()}
            out.append(_cause(pair, compiled, q, got, seed))
    finally:
        for b in pair.values():
            b.close()
    return out


# -- part 2: random queries ---------------------------------------------------------------
@dataclass(frozen=True)
class Query:
    source: int        # index into QUERY_SOURCES
    spec: int          # index into the compiled model's constraints
    assignment: tuple  # ((variable, PoseCandidate), ...)


def _grasp(note: str) -> str | None:
    """The grasp a hand-pose candidate derives from: its note's face or angle and roll."""
    m = re.match(r"(?:side|top) \S+(?: rolled)?", note)
    return m.group(0) if m else None


class Drawer:
    """Draws seeded queries for one compiled example."""

    def __init__(self, compiled, rng: random.Random):
        self.compiled, self.rng = compiled, rng
        self.model = compiled.model
        scene = compiled.scene
        x0, x1, y0, y1 = scene_bounds(scene, [rs.base[:2] for rs in scene.robots.values()])
        self.bounds = (x0 - 0.5, x1 + 0.5, y0 - 0.5, y1 + 0.5)
        self.order = self.model.static_order()

    def _base(self, domain: list) -> PoseCandidate:
        rng = self.rng
        u = rng.random()
        cand = rng.choice(domain)
        if u < 0.5:
            return cand
        if u < 0.75:
            p = cand.rel
            x, y = p.xyz[0] + rng.uniform(-0.15, 0.15), p.xyz[1] + rng.uniform(-0.15, 0.15)
            yaw = p.yaw + rng.uniform(-0.35, 0.35)
            return PoseCandidate("base_pose", Pose.from_xy_yaw(x, y, wrap_angle(yaw)), None, f"jittered {cand.note}")
        x0, x1, y0, y1 = self.bounds
        x, y, yaw = rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-math.pi, math.pi)
        return PoseCandidate("base_pose", Pose.from_xy_yaw(x, y, wrap_angle(yaw)), None,
                             f"uniform ({x:.2f}, {y:.2f}, {math.degrees(yaw):.0f}°)")

    def _object(self, domain: list) -> PoseCandidate:
        cand = self.rng.choice(domain)
        if self.rng.random() < 0.75 or cand.anchor is not None:
            return cand
        p = cand.rel
        x, y = p.xyz[0] + self.rng.uniform(-0.05, 0.05), p.xyz[1] + self.rng.uniform(-0.05, 0.05)
        return PoseCandidate(cand.type, Pose((x, y, p.xyz[2]), p.quat), None, f"jittered {cand.note}")

    def draw(self, spec) -> tuple:
        chosen: dict[str, PoseCandidate] = {}
        grasp = None
        for name in self.order:
            if name not in spec.scope:
                continue
            var = self.model.variables[name]
            if var.type == "base_pose":
                cand = self._base(var.domain)
            elif var.type == "object_pose":
                cand = self._object(var.domain)
            else:
                pool = var.domain
                if grasp is not None and self.rng.random() < 0.8:
                    pool = [c for c in var.domain if _grasp(c.note) == grasp] or var.domain
                cand = self.rng.choice(pool)
                grasp = grasp or _grasp(cand.note)
            chosen[name] = cand
        return tuple(sorted(chosen.items()))


def build_queries(sources: list, seed: int, n_pose: int, n_path: int) -> dict[str, list[Query]]:
    """hook -> seeded queries, spread round-robin over every (source, constraint) that
    asks the hook."""
    rng = random.Random(seed)
    drawers = [Drawer(c, rng) for c in sources]
    by_hook: dict[str, list[tuple[int, int]]] = defaultdict(list)
    for si, c in enumerate(sources):
        for ci, spec in enumerate(c.model.constraints):
            by_hook[spec.hook].append((si, ci))
    out = {}
    for hook in POSE_HOOKS + PATH_HOOKS:
        n = n_path if hook in PATH_HOOKS else n_pose
        slots = by_hook[hook]
        qs = []
        for k in range(n):
            si, ci = slots[k % len(slots)]
            qs.append(Query(si, ci, drawers[si].draw(sources[si].model.constraints[ci])))
        out[hook] = qs
    return out


def _ask(backend, compiled, query: Query, clear: bool = True):
    spec = compiled.model.constraints[query.spec]
    assignment = dict(query.assignment)
    pc = PredicateConstraint(spec, compiled.model, None)
    kwargs = {name: resolve(value, assignment, compiled.model) if kind == "ref" else value
              for name, (kind, value) in spec.args.items()}
    world = pc.world(assignment)
    # A cold call: the IK memo is what makes repeated targets cheap inside one solve;
    # cleared, each figure is the whole cost of its query. Verdicts must not depend on it.
    if clear:
        backend.ik_memo.clear()
    start = time.perf_counter()
    verdict = getattr(backend, spec.hook)(world, **kwargs)
    return verdict, time.perf_counter() - start


_CATEGORIES = [
    ("relation", ("is not the", "is turned", "away from the placement", "holds nothing", " holds ")),
    ("reach", ("not within reach",)),
    ("IK", ("no IK",)),
    ("gripper", ("wide across the fingers", "not between the fingers")),
    ("support", ("tilted", "sinks", "overhangs", "does not rest")),
    ("path", ("no path within", "not connected", "grazed")),
    ("collision", ("collides",)),
]


def _category(reason: str) -> str:
    for name, needles in _CATEGORIES:
        if any(n in reason for n in needles):
            return name
    return "other"


def _cause(pair: dict, compiled, q: Query, got: dict, seed: int) -> str:
    """Why the two backends of ``pair`` (name -> instance, built on ``compiled``'s scene)
    disagree on ``q``, where they answered ``got``.

    * ``history``: a fresh backend (nothing asked before) answers differently from the
      one that answered in sequence: the verdict depended on earlier queries, which the
      determinism rule forbids;
    * ``IK reach``: one side found no IK solution at all;
    * ``IK branch``: each side is asked again with the other's IK solutions (the memo
      entries its own call left), and on each configuration the two engines agree: the
      verdicts follow the configuration each IK chose, not the engine;
    * ``collision model``: on the same configuration (for hooks without IK: the same
      poses) the engines disagree; for path hooks this includes the planner.
    """
    for b, backend in pair.items():
        fresh = load_backend(b)(compiled.scene, compiled.model.robots, seed=seed)
        try:
            if _ask(fresh, compiled, q)[0] != got[b]:
                return "history"
        finally:
            fresh.close()
    if any("no IK" in v.reason for v in got.values()):
        return "IK reach"
    memo = {}
    for b, backend in pair.items():
        _ask(backend, compiled, q)
        memo[b] = dict(backend.ik_memo)
    if not memo["pybullet"] and not memo["dart"]:
        return "collision model"
    cross = {}
    for b, other in (BACKENDS, BACKENDS[::-1]):
        backend = pair[b]
        backend.ik_memo.clear()
        backend.ik_memo.update(memo[other])
        cross[b] = _ask(backend, compiled, q, clear=False)[0].holds
        backend.ik_memo.clear()
    # cross[b] is b's verdict on the other's configurations.
    if got["pybullet"].holds == cross["dart"] and cross["pybullet"] == got["dart"].holds:
        return "IK branch"
    return "collision model"


def _describe(compiled, query: Query) -> str:
    spec = compiled.model.constraints[query.spec]
    bound = ", ".join(f"{k}={v.note}" for k, v in query.assignment)
    return f"{spec.label}: {bound}"


def queries(seed: int, n_pose: int, n_path: int, recheck: int) -> None:
    t0 = time.perf_counter()
    sources = [compile_skeleton(_path(sk), scene=_path(sc)) for _, sk, sc in QUERY_SOURCES]
    qsets = build_queries(sources, seed, n_pose, n_path)
    backends = {}
    for b in BACKENDS:
        cls = load_backend(b)
        backends[b] = [cls(c.scene, c.model.robots, seed=seed) for c in sources]
    print(f"\n== random queries per hook (seed {seed}; drawn from {', '.join(s for s, _, _ in QUERY_SOURCES)}; "
          f"backends built in {time.perf_counter() - t0:.1f} s)")
    print(f"  {'':<24} {'':>7} {'':>6} {'holds only on':>17} {'':>9}"
          f"  {'median ms, all queries':>23}   {'median ms, both hold':>23}")
    print(f"  {'hook':<24} {'queries':>7} {'agree':>6} {'pybullet':>8} {'dart':>8} {'both hold':>9}"
          f"  {'pybullet':>8} {'dart':>7} {'ratio':>6}   {'pybullet':>8} {'dart':>7} {'ratio':>6}")
    rows = {}
    disagreements = {}
    ik_targets: dict[tuple, tuple] = {}   # (robot, hand, base, target) -> (pybullet q, dart q)
    answers: dict[str, list[dict]] = {}
    for hook, qs in qsets.items():
        agree = pb_only = dt_only = both = 0
        times = {b: [] for b in BACKENDS}
        dis = []
        answers[hook] = []
        for i, q in enumerate(qs):
            order = BACKENDS if i % 2 == 0 else BACKENDS[::-1]
            got, memo = {}, {}
            for b in order:
                verdict, dt = _ask(backends[b][q.source], sources[q.source], q)
                got[b] = verdict
                times[b].append(dt)
                memo[b] = backends[b][q.source].ik_memo
            answers[hook].append(got)
            for key in memo["pybullet"].keys() & memo["dart"].keys():
                ik_targets[key] = (memo["pybullet"][key], memo["dart"][key])
            pb, dv = got["pybullet"].holds, got["dart"].holds
            if pb == dv:
                agree += 1
                both += pb
            elif pb:
                pb_only += 1
                dis.append((q, got))
            else:
                dt_only += 1
                dis.append((q, got))
        mp = statistics.median(times["pybullet"]) * 1e3
        md = statistics.median(times["dart"]) * 1e3
        held = [i for i, got in enumerate(answers[hook]) if got["pybullet"].holds and got["dart"].holds]
        hp = statistics.median(times["pybullet"][i] for i in held) * 1e3 if held else math.nan
        hd = statistics.median(times["dart"][i] for i in held) * 1e3 if held else math.nan
        rows[hook] = (len(qs), agree, pb_only, dt_only, both, mp, md)
        disagreements[hook] = dis
        print(f"  {hook:<24} {len(qs):7d} {agree:6d} {pb_only:8d} {dt_only:8d} {both:9d}"
              f"  {mp:8.2f} {md:7.2f} {md / mp:6.2f}   {hp:8.2f} {hd:7.2f} {hd / hp:6.2f}", flush=True)
    tot = [sum(r[i] for r in rows.values()) for i in range(5)]
    print(f"  {'all':<24} {tot[0]:7d} {tot[1]:6d} {tot[2]:8d} {tot[3]:8d} {tot[4]:9d}"
          f"  ({100 * tot[1] / tot[0]:.1f} % agree)")

    both = [(a, b) for a, b in ik_targets.values() if a is not None and b is not None]
    only = Counter("pybullet" if a is not None else "dart" for a, b in ik_targets.values() if (a is None) != (b is None))
    diffs = sorted(max(abs(x - y) for x, y in zip(a, b)) for a, b in both)
    print(f"\n  IK, over the {len(ik_targets)} distinct targets both backends were asked: "
          f"{len(both)} solved by both, {only['pybullet']} by pybullet only, {only['dart']} by dart only, "
          f"{sum(a is None and b is None for a, b in ik_targets.values())} by neither")
    if diffs:
        close = sum(d < 0.05 for d in diffs)
        print(f"    where both solved, the largest joint difference: median {statistics.median(diffs):.3f} rad; "
              f"{close} ({100 * close / len(diffs):.0f} %) within 0.05 rad, "
              f"{sum(d > 0.5 for d in diffs)} more than 0.5 rad apart (another IK branch)")

    print("\n  what the agreed failures failed on (both sides, by the reason's kind):")
    for hook in qsets:
        kinds = Counter(_category(got["pybullet"].reason) for got in answers[hook]
                        if not got["pybullet"].holds and not got["dart"].holds)
        print(f"    {hook:<24} " + ", ".join(f"{k} {n}" for k, n in kinds.most_common()))

    print("\n  disagreements: cause (history: a fresh backend answers otherwise; IK reach; IK branch: "
          "the engines agree on each other's IK solutions; collision model), then the failing side's reason")
    any_dis = False
    causes_all: Counter = Counter()
    for hook, dis in disagreements.items():
        if not dis:
            continue
        any_dis = True
        causes: Counter = Counter()
        groups: Counter = Counter()
        example = {}
        for q, got in dis:
            cause = _cause({b: backends[b][q.source] for b in BACKENDS}, sources[q.source], q, got, seed)
            causes[cause] += 1
            failing = "dart" if got["pybullet"].holds else "pybullet"
            key = (failing, _norm(got[failing].reason))
            groups[key] += 1
            example.setdefault(key, (q, got[failing].reason, cause))
        causes_all.update(causes)
        print(f"  {hook}: " + ", ".join(f"{c} {n}" for c, n in causes.most_common()))
        for (failing, _), n in groups.most_common(4):
            q, reason, cause = example[(failing, _)]
            print(f"    {n:3d}x only {failing} fails: {reason}")
            print(f"         e.g. ({cause}) [{QUERY_SOURCES[q.source][0]}] {_describe(sources[q.source], q)}")
    if not any_dis:
        print("    none")
    else:
        print("  causes, all hooks: " + ", ".join(f"{c} {n}" for c, n in causes_all.most_common()))

    # Determinism: a sample of pose queries again, in reverse order, on cleared memos.
    changed = asked = 0
    for hook in POSE_HOOKS:
        qs = qsets[hook][:recheck]
        for q, first in reversed(list(zip(qs, answers[hook][:recheck]))):
            for b in BACKENDS:
                verdict, _ = _ask(backends[b][q.source], sources[q.source], q)
                asked += 1
                if verdict != first[b]:
                    changed += 1
                    print(f"  NONDETERMINISTIC {b} {hook}: {first[b]} then {verdict}")
    print(f"\n  determinism: {asked} pose queries asked again in reverse order, {changed} changed verdict")
    for bs in backends.values():
        for backend in bs:
            backend.close()
    print(f"  (random queries took {time.perf_counter() - t0:.0f} s)")


# -- part 4: probes of the designed differences -----------------------------------------
def probes() -> None:
    """The collision models side by side on the simulator primitives, in a small scene:
    a 1 cm cube at the centre of every robot link (inside the link: PyBullet's convex
    hulls are solid, DART/FCL's meshes are hollow surfaces), and a box resting on a
    table at gaps around zero, with and without the 1 cm planning margin."""
    from skelcsp.backends.dart import DartSimulator
    from skelcsp.backends.pybullet import PyBulletSimulator
    from skelcsp.plugins.robots import mobile_panda
    from skelcsp.schemas.scene import Scene

    scene = Scene.model_validate({
        "robots": {"r": {"plugin": "mobile-panda", "base": [0.0, 0.0, 0.0]}},
        "planes": {"t": {"center": [1.0, 0.0], "size": [0.6, 0.8], "height": 0.6}},
        "objects": {"cube": {"shape": "box", "size": [0.01, 0.01, 0.01], "xyz": [5.0, 5.0, 0.5]},
                    "box": {"shape": "box", "size": [0.05, 0.05, 0.12], "on": "t", "xy": [0.9, 0.0]}},
    })
    sims = {"pybullet": PyBulletSimulator(), "dart": DartSimulator()}
    for s in sims.values():
        s.load(scene, {"r": mobile_panda()})
    inside = Counter()
    boxes = sims["pybullet"].link_aabbs("r")
    links = len(boxes)
    for name, (lo, hi) in sorted(boxes.items()):
        centre = Pose(tuple((a + b) / 2 for a, b in zip(lo, hi)))
        for b, s in sims.items():
            s.set_object_pose("cube", centre)
            inside[b] += any(name in pair for pair in s.collisions(["cube"]))
    for s in sims.values():
        s.set_object_pose("cube", None)
    print("\n== probes of the collision models (simulator primitives, mobile-panda tucked)")
    print(f"  1 cm cube at the centre of each of the {links} arm links with collision geometry: "
          f"reported touching that link by pybullet {inside['pybullet']}, by dart {inside['dart']}")
    print("  box resting on a table, gap between its bottom and the top (m): contact / within 1 cm")
    for gap in (0.011, 0.009, 0.001, 0.0, -0.0001, -0.001):
        pose = Pose((0.9, 0.0, 0.6 + 0.06 + gap))
        row = []
        for b, s in sims.items():
            s.set_object_pose("box", pose)
            row.append(f"{b} {'yes' if s.collisions(['box']) else 'no':>3} / "
                       f"{'yes' if s.collisions(['box'], margin=0.01) else 'no':>3}")
        print(f"    {gap:+.4f}: " + "   ".join(row))
    for s in sims.values():
        s.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--queries", type=int, default=300, help="queries per pose hook")
    parser.add_argument("--path-queries", type=int, default=50, help="queries per path hook")
    parser.add_argument("--recheck", type=int, default=30, help="pose queries per hook asked again")
    parser.add_argument("--runs", type=int, default=5, help="timed runs of the built-in example per backend")
    parser.add_argument("--skip-examples", action="store_true")
    parser.add_argument("--skip-queries", action="store_true")
    parser.add_argument("--skip-timing", action="store_true")
    parser.add_argument("--skip-probes", action="store_true")
    args = parser.parse_args()
    t0 = time.perf_counter()
    cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")), "?") \
        if Path("/proc/cpuinfo").exists() else "?"
    repo = Path(__file__).resolve().parent.parent
    commit = subprocess.run(["git", "-C", str(repo), "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", str(repo), "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout
    changed = sorted(line[3:] for line in dirty.splitlines() if line.strip())
    print(f"machine: {os.cpu_count()} cores, {cpu}; load average {os.getloadavg()[0]:.1f}; "
          f"commit {commit or '?'}" + (f" + uncommitted changes to {', '.join(changed)}" if changed else ""))
    builtin_results = None if args.skip_timing else timing(args.runs, args.seed)
    if not args.skip_examples:
        examples(args.seed, builtin_results)
    if not args.skip_queries:
        queries(args.seed, args.queries, args.path_queries, args.recheck)
    if not args.skip_probes:
        probes()
    print(f"\ntotal {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
