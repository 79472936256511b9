"""Constraints that ask a backend, through one memo.

A :class:`PredicateConstraint` is a python-constraint ``Constraint``: the solver calls it
with an assignment; once every variable of its scope is bound it resolves the candidates
to world poses, builds the :class:`~skelcsp.backends.protocol.World` the check sees, and
asks the backend hook through a :class:`~skelcsp.compiler.VerdictMemo`, so backtracking
never repeats an IK or motion-planning query.
"""

from __future__ import annotations

from constraint import Constraint

from skelcsp.backends.protocol import Held, Verdict, World
from skelcsp.compiler._compile import ConstraintSpec, CSPModel
from skelcsp.compiler._memo import VerdictMemo
from skelcsp.schemas.geometry import Pose

__all__ = ["PredicateConstraint", "resolve"]


def resolve(ref: str, assignment: dict, model: CSPModel):
    """World value of a pose reference under an assignment (Pose, or TUCK)."""
    if ref in model.constants:
        return model.constants[ref]
    cand = assignment[ref]
    if cand.anchor is None:
        return cand.rel
    anchor = resolve(cand.anchor, assignment, model)
    if cand.type == "base_pose":
        # A base pose sampled around an object stands on the floor under it, turned with it.
        anchor = Pose.from_xy_yaw(anchor.xyz[0], anchor.xyz[1], anchor.yaw)
    return anchor * cand.rel


class PredicateConstraint(Constraint):
    """One precondition of one skeleton step, as a CSP constraint."""

    def __init__(self, spec: ConstraintSpec, model: CSPModel, memo: VerdictMemo, rejected: list | None = None):
        """``rejected``, if given, collects ``(spec, scope assignment, verdict)`` for every
        assignment the search asks about that fails (pictures mark those candidates)."""
        self.spec = spec
        self.model = model
        self.memo = memo
        self.kind = spec.kind
        self.name = spec.label
        self.rejected = rejected

    def __repr__(self) -> str:
        return self.name

    def preProcess(self, variables, domains, constraints, vconstraints):
        # python-constraint's default removes values for good and drops unary
        # constraints before the solver sees them (docs/solver.md): node consistency is
        # the solver's job, on its own copies, so a Problem can be solved twice.
        return

    def __call__(self, variables, domains, assignments, forwardcheck=False):
        if any(v not in assignments for v in self.spec.scope):
            return True
        verdict = self.evaluate(assignments)
        if not verdict.holds and self.rejected is not None:
            self.rejected.append((self.spec, {v: assignments[v] for v in self.spec.scope}, verdict))
        return verdict.holds

    def arguments(self, assignment: dict) -> dict:
        """The hook's keyword arguments under an assignment binding the whole scope."""
        return {name: resolve(value, assignment, self.model) if kind == "ref" else value
                for name, (kind, value) in self.spec.args.items()}

    def evaluate(self, assignment: dict) -> Verdict:
        """The verdict under an assignment binding the whole scope."""
        return self.memo.ask(self.kind, self.spec.hook, self.arguments(assignment), self.world(assignment))

    def known(self, assignment: dict) -> Verdict | None:
        """The verdict the memo holds for an assignment binding the whole scope, or None
        if it was never asked (nothing is asked now)."""
        return self.memo.peek(self.spec.hook, self.arguments(assignment), self.world(assignment))

    def world(self, assignment: dict) -> World:
        objects = tuple((obj, resolve(ref, assignment, self.model)) for obj, ref in self.spec.world.objects)
        held = []
        for hand, obj, grasp_ref in self.spec.world.held:
            cand = assignment[grasp_ref]
            # The grasp is the hand's pose in the object's frame: the candidate's pose
            # relative to the object it was sampled around.
            grasp = cand.rel if cand.anchor else Pose()
            held.append(Held(hand, obj, grasp))
        return World(objects, tuple(held))
