"""Why a skeleton is infeasible: which constraint emptied which variable's domain."""

from __future__ import annotations

import re
from collections import Counter

from skelcsp.compiler._compile import CSPModel
from skelcsp.compiler._sampling import GRASP_SAMPLERS
from skelcsp.compiler._solver import SolveReport
from skelcsp.schemas.scene import Scene

__all__ = ["explain", "low_object_hint"]

_MORE = re.compile(r" \(\+\d+ more\)$")
# A detail line of a gripper link hitting a body: "4x graspableHandPose: robot/panda_hand collides with table01".
_HIT = re.compile(r"^(?P<n>\d+)x \w+: (?P<robot>[^/\s]+)/(?P<link>\S+) collides with (?P<body>\S+)")
# Any detail line of the failed variable's own candidates: "6x graspableHandPose: no IK solution".
_COUNT = re.compile(r"^(?P<n>\d+)x ")


def _reason(c, assignment: dict) -> str:
    """'predicate: reason', without a backend's '(+N more)' so like reasons count together."""
    return f"{c.spec.predicate}: {_MORE.sub('', c.evaluate(assignment).reason)}"


def explain(report: SolveReport, model: CSPModel) -> tuple[str, list[str]]:
    """Say which constraint emptied which variable's domain, with the backend's reasons.

    Returns a one-line reason and details, each ``"<count>x <predicate>: <reason>"``."""
    failure = report.failure
    if failure is None:
        return "no consistent assignment exists over the sampled domains", []
    var = failure.variable
    constraints = list(failure.constraints) if isinstance(failure.constraints, (list, tuple)) else [failure.constraints]
    size = len(model.variables[var].domain)
    reasons: Counter = Counter()
    if failure.stage == "preprocessing":
        for value, c in report.removed.get(var, []):
            if hasattr(c, "evaluate"):
                reasons[_reason(c, {var: value})] += 1
        names = sorted({c.spec.predicate for _, c in report.removed.get(var, []) if hasattr(c, "spec")})
        head = f"all {size} candidates of {var} fail {', '.join(names) or 'a unary constraint'}"
    else:
        context = dict(failure.assignment or {})
        for value in model.variables[var].domain:
            for c in constraints:
                if not hasattr(c, "evaluate") or any(v not in {**context, var: value} for v in c.spec.scope):
                    continue
                if not c.evaluate({**context, var: value}).holds:
                    reasons[_reason(c, {**context, var: value})] += 1
                    break
        bound = ", ".join(f"{k}={v.note or v}" for k, v in sorted(context.items()))
        labels = ", ".join(getattr(c, "name", str(c)) for c in constraints)
        head = f"no candidate of {var} satisfies {labels}" + (f" given {bound}" if bound else "")
    details = [f"{n}x {r}" for r, n in reasons.most_common()]
    if failure.stage != "preprocessing":
        # What node consistency had already removed is part of the story.
        for name, removed in report.removed.items():
            kept = len(model.variables[name].domain) - len(removed)
            why = Counter(_reason(c, {name: v}) for v, c in removed if hasattr(c, "spec"))
            top = "; ".join(f"{n}x {r}" for r, n in why.most_common(2))
            details.append(f"preprocessing kept {kept} of {len(model.variables[name].domain)} "
                           f"candidates of {name} ({top})")
    return head, details


def low_object_hint(model: CSPModel, scene: Scene, failure: dict | None, details: list[str]) -> str | None:
    """A detail line for an object held only from the side whose grasps put the gripper
    into the plane it stands on (a 4 cm cube, a small sphere): such an object is taken
    from above, which its grasp settings leave out. None when that is not the story:
    when fewer than half of the failed grasps hit that plane, the object is not what is
    low (a robot that cannot reach down to a low table finds no IK for most of them, and
    a finger grazing the table in one is no reason to grasp from above)."""
    if not failure or failure["variable"] not in model.variables:
        return None
    var = model.variables[failure["variable"]]
    if var.sampler not in GRASP_SAMPLERS:
        return None
    named = [v for t, v in model.constraints[var.defined_by].args.values() if t == "task"]
    obj = next((v for v in named if v in scene.objects), None)
    robot = next((v for v in named if v in model.robots), None)
    if obj is None or robot is None or scene.objects[obj].on is None or "top" in scene.grasp(obj).types:
        return None
    plane = scene.objects[obj].on
    desc = model.robots[robot]
    gripper = {link for hand in desc.hands.values() for link in (*hand.gripper_links, hand.end_effector)}
    hits = [m for m in map(_HIT.match, details) if m and m["robot"] == robot and m["link"] in gripper
            and m["body"] == plane]
    failed = sum(int(m["n"]) for m in map(_COUNT.match, details) if m)
    if not hits or 2 * sum(int(m["n"]) for m in hits) < failed:
        return None
    return (f"{obj}'s side grasps put the gripper into {plane}, which {obj} stands on: an object this low "
            f"is taken from above; give it top grasps (objects.{obj}.grasp: {{types: [side, top]}})")
