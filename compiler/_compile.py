"""Skeleton -> CSP: a symbolic run of the skeleton over the state.

Walking the skeleton action by action, state preconditions are matched against the
current state (binding extra variables such as ``objLoc``), pose and path preconditions
become constraint specs (Table 6), and effects update the state. Pose references are
variables unless they name an initial pose (Table 5). Domains come from the catalogue's
``samples`` entries (equations 1-4); the solver's priorities from action order and the
dependency of each variable's sampling constraint on other variables (Figure 8).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from skelcsp.backends.protocol import TUCK
from skelcsp.schemas import deadline
from skelcsp.schemas.errors import InputError, Diagnostic, did_you_mean
from skelcsp.schemas.geometry import Pose
from skelcsp.compiler._sampling import GRASP_SAMPLERS, PoseCandidate, sample
from skelcsp.schemas.domain import POSE_TYPES, Atom, matching
from skelcsp.schemas.load import LoadedDomain
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Scene
from skelcsp.schemas.skeleton import Skeleton, Step

__all__ = ["Variable", "ConstraintSpec", "WorldSpec", "CSPModel", "build_model"]


@dataclass
class Variable:
    """A pose reference the solver must bind."""

    name: str
    type: str
    first_step: int
    domain: list[PoseCandidate] = field(default_factory=list)
    sampler: str = ""
    defined_by: int | None = None   # index of the constraint that samples it
    group: int = 0                  # ordering group (action order, `orders_with`)
    depth: int = 0                  # intra-action dependency depth
    #: Why sampling gave no candidate (set only then): a skeleton that needs this pose
    #: is infeasible before any check (an object wider than every opening of the hand,
    #: a plane too small for the object), which is a verdict, not a mistake in the input.
    why_empty: str = ""


@dataclass(frozen=True)
class WorldSpec:
    """Where each movable object is (pose references) and what each hand holds."""

    objects: tuple[tuple[str, str], ...]          # (object, pose ref)
    held: tuple[tuple[str, str, str], ...]        # (hand, object, grasp pose ref)


@dataclass
class ConstraintSpec:
    """One pose or path precondition of one skeleton step."""

    predicate: str
    kind: str
    cost: str
    hook: str
    step: int
    step_text: str
    args: dict[str, tuple[str, str]]   # catalogue arg -> ("task", name) | ("ref", pose ref)
    world: WorldSpec
    own: tuple[str, ...] = ()          # variables among its arguments
    scope: tuple[str, ...] = ()        # own + anchors + world references (what it reads)

    @property
    def hand(self) -> str | None:
        """The hand the precondition is about: its task argument named ``hand``, as the
        catalogue names it (another hand argument, a receiver or the other arm of a
        hand-over, has a name of its own); None without one."""
        found = self.args.get("hand")
        return found[1] if found is not None and found[0] == "task" else None

    @property
    def label(self) -> str:
        refs = [v for k, v in self.args.values() if k == "ref"]
        return f"{self.predicate}({', '.join(refs)}) [step {self.step + 1}]"


@dataclass
class CSPModel:
    """Everything the solver and the constraint layer need, before any backend exists."""

    variables: dict[str, Variable]
    constants: dict[str, Pose | str]      # initial pose reference -> pose (TUCK for hands)
    constant_types: dict[str, str]
    constraints: list[ConstraintSpec]
    steps: tuple[Step, ...]
    robots: dict[str, RobotDescription]

    def priority(self) -> dict[str, tuple[int, int]]:
        return {n: (v.group, v.depth) for n, v in self.variables.items()}

    def action_index(self) -> dict[str, int]:
        return {n: v.first_step for n, v in self.variables.items()}

    def empty(self) -> list[Variable]:
        """The variables sampling gave no candidate (:attr:`Variable.why_empty`), in
        skeleton order."""
        return sorted((v for v in self.variables.values() if not v.domain),
                      key=lambda v: (v.first_step, v.group, v.depth))

    def static_order(self) -> list[str]:
        """The paper's order with MRV on the sampled (not yet pruned) domain sizes."""
        names = list(self.variables)
        return sorted(names, key=lambda n: (self.variables[n].group, self.variables[n].depth,
                                            len(self.variables[n].domain), names.index(n)))


def _schema_name(loaded: LoadedDomain, action: str) -> str:
    """The domain's spelling of a skeleton step's action (matched case-insensitively)."""
    return next((a for a in loaded.domain.actions if a.lower() == action.lower()), action)


class _Names:
    """Case-insensitive lookup: Fast Downward lowercases every name."""

    def __init__(self):
        self.canonical: dict[str, str] = {}

    def add(self, name: str) -> str:
        return self.canonical.setdefault(name.lower(), name)

    def get(self, name: str) -> str | None:
        return self.canonical.get(name.lower())


def build_model(loaded: LoadedDomain, scene: Scene, skeleton: Skeleton,
                robots: dict[str, RobotDescription]) -> CSPModel:
    """Compile; raises :class:`InputError` with every problem found in the skeleton."""
    return _Builder(loaded, scene, skeleton, robots).run()


class _Builder:
    def __init__(self, loaded, scene, skeleton, robots):
        self.loaded, self.scene, self.skeleton, self.robots = loaded, scene, skeleton, robots
        self.catalogue = loaded.catalogue.predicates
        self.problems: list[Diagnostic] = []
        self.task_names: dict[str, _Names] = {t: _Names() for t in ("robot", "hand", "object", "plane")}
        for r in scene.robots:
            self.task_names["robot"].add(r)
        for desc in robots.values():
            for h in desc.hands:
                self.task_names["hand"].add(h)
        for o in scene.objects:
            self.task_names["object"].add(o)
        for p in scene.planes:
            self.task_names["plane"].add(p)
        self.refs = _Names()
        self.ref_types: dict[str, str] = {}
        self.constants: dict[str, Pose | str] = {}
        self.variables: dict[str, Variable] = {}
        self.constraints: list[ConstraintSpec] = []
        self.state: set[Atom] = set()
        self.broken = False
        self._initial_state()

    # -- initial state ------------------------------------------------------------------
    def _initial_state(self):
        for rname, robot in self.scene.robots.items():
            ref = self._const(robot.pose_ref, "base_pose", Pose.from_xy_yaw(*robot.base))
            self.state.add(Atom("robotAt", (rname, ref)))
            for hand in self.robots[rname].hands:
                in_scene = robot.hands.get(hand)
                href = self._const(in_scene.pose_ref if in_scene else "Hinit", "hand_pose", TUCK)
                self.state |= {Atom("hasHand", (rname, hand)), Atom("handAt", (hand, href)),
                               Atom("empty", (hand,))}
        for oname, body in self.scene.objects.items():
            x, y, z = self.scene.body_center(oname)
            pose = Pose.from_xy_yaw(x, y, body.yaw, z=z)
            ref = self._const(self.scene.object_pose_ref(oname), "object_pose", pose)
            self.state.add(Atom("objectAt", (oname, ref)))

    def _const(self, ref: str, type_: str, value) -> str:
        name = self.refs.add(ref)
        self.ref_types[name] = type_
        self.constants[name] = value
        return name

    # -- the run ----------------------------------------------------------------------------
    def run(self) -> CSPModel:
        for i, step in enumerate(self.skeleton.steps):
            deadline.check("compiling the skeleton")
            before = len(self.problems)
            self._step(i, step)
            # After a broken step the state is unknown: later steps get their names and
            # arities checked, not their state preconditions (which would only echo it).
            self.broken = self.broken or len(self.problems) > before
        if not self.problems:
            self._sample_domains()
        if self.problems:
            raise InputError(self.problems)
        self._rank()
        return CSPModel(self.variables, self.constants, {r: self.ref_types[r] for r in self.constants},
                        self.constraints, self.skeleton.steps, self.robots)

    def _step(self, i: int, step: Step):
        actions = self.loaded.domain.actions
        by_lower = {a.lower(): a for a in actions}
        aname = by_lower.get(step.action.lower())
        field = f"step {i + 1}"
        if aname is None:
            self.problems.append(step.problem(field, f"unknown action {step.action!r}",
                                              f"{self.loaded.file}: {did_you_mean(step.action, actions)}"))
            return
        schema = actions[aname]
        params = list(schema.parameters.items())
        if len(step.args) != len(params):
            self.problems.append(step.problem(
                field, f"{aname} takes {len(params)} arguments ({', '.join(p for p, _ in params)}), got {len(step.args)}",
                f"as the domain declares it at {self._in_domain(aname, 'parameters')}"))
            return
        binding: dict[str, str] = {}
        ok = True
        for (pname, ptype), arg in zip(params, step.args):
            value = self._bind_arg(i, step, field, aname, pname, ptype, arg)
            ok &= value is not None
            binding[pname] = value
        if not ok or self.broken:
            return
        if not self._match_state(step, field, schema, binding):
            return
        for pre in schema.preconditions:
            spec = self.catalogue[pre.atom.predicate]
            if spec.kind == "state":
                continue
            world_state = set(self.state)
            for d in pre.during_atoms:
                (world_state.discard if d.negated else world_state.add)(Atom(d.predicate, d.ground(binding).args))
            self.constraints.append(self._constraint(i, step, pre.atom, binding, world_state))
        for eff in schema.effect_atoms:
            if eff.negated:
                # A name the action does not bind matches any value: every such fact goes.
                self.state.difference_update(matching(self.state, eff, binding))
        for eff in schema.effect_atoms:
            if not eff.negated:
                self.state.add(Atom(eff.predicate, eff.ground(binding).args))

    def _bind_arg(self, i, step, field, aname, pname, ptype, arg) -> str | None:
        if ptype in POSE_TYPES:
            name = self.refs.add(arg)
            known = self.ref_types.get(name)
            if known is not None and known != ptype:
                self.problems.append(step.problem(
                    field, f"pose reference {arg!r} is a {known} here used as {aname}'s {pname} ({ptype})",
                    "use a different name for each pose"))
                return None
            if known is None:
                self.ref_types[name] = ptype
                self.variables[name] = Variable(name, ptype, i)
            return name
        name = self.task_names[ptype].get(arg)
        if name is None:
            pool = self.task_names[ptype].canonical.values()
            self.problems.append(step.problem(
                field, f"{aname}'s {pname} must be a {ptype} of the scene; there is no {ptype} {arg!r}",
                f"{did_you_mean(arg, pool)}; the domain declares {pname} a {ptype} at "
                f"{self._in_domain(aname, 'parameters', pname)}"))
            return None
        return name

    def _match_state(self, step, field, schema, binding) -> bool:
        """Bind extra variables by matching state preconditions; report any that fail."""
        ok = True
        state_pres = [(index, pre.atom) for index, pre in enumerate(schema.preconditions)
                      if self.catalogue[pre.atom.predicate].kind == "state"]
        for index, atom in [(i, a) for i, a in state_pres if not a.negated]:
            pattern = [binding.get(a) for a in atom.args]
            matches = matching(self.state, atom, binding)
            if not matches:
                shown = atom.ground({k: v for k, v in binding.items() if v})
                related = sorted(str(s) for s in self.state if s.predicate == atom.predicate)
                state = f"the state has {', '.join(related)}" if related else f"no {atom.predicate} fact holds now"
                where = self._in_domain(_schema_name(self.loaded, step.action), "preconditions", index)
                self.problems.append(step.problem(
                    field, f"precondition {shown} of {step.action} does not hold here",
                    f"{state}; the precondition is at {where}"))
                ok = False
                continue
            if len(matches) > 1 and any(p is None for p in pattern):
                unbound = [a for a, p in zip(atom.args, pattern) if p is None]
                self.problems.append(step.problem(
                    field, f"precondition {atom} is ambiguous: {', '.join(map(str, matches))}",
                    f"the domain's {step.action} ({self._in_domain(_schema_name(self.loaded, step.action))}) "
                    f"leaves {', '.join(unbound)} to be found in the state; bind it through a parameter"))
                ok = False
                continue
            for a, v in zip(atom.args, matches[0].args):
                binding.setdefault(a, v)
        # A negated precondition holds when no fact matches it, once the others have bound
        # what they bind.
        for index, atom in [(i, a) for i, a in state_pres if a.negated] if ok else ():
            found = matching(self.state, atom, binding)
            if found:
                shown = atom.ground({k: v for k, v in binding.items() if v})
                where = self._in_domain(_schema_name(self.loaded, step.action), "preconditions", index)
                self.problems.append(step.problem(
                    field, f"precondition {shown} of {step.action} does not hold here: {found[0]} holds",
                    f"an earlier step must end {found[0]} first; the precondition is at {where}"))
                ok = False
        return ok

    def _constraint(self, i, step, atom: Atom, binding, world_state) -> ConstraintSpec:
        spec = self.catalogue[atom.predicate]
        args = {}
        for (pname, ptype), a in zip(spec.args.items(), atom.args):
            value = binding[a]
            args[pname] = ("ref", value) if ptype in POSE_TYPES else ("task", value)
        reads = spec.world
        objects = tuple(sorted((s.args[0], s.args[1]) for s in world_state if s.predicate == "objectAt")) \
            if "objects" in reads else ()
        held = tuple(sorted((s.args[1], s.args[0], s.args[2]) for s in world_state if s.predicate == "graspedBy")) \
            if "held" in reads else ()
        return ConstraintSpec(atom.predicate, spec.kind, spec.cost, spec.hook, i, str(step), args,
                              WorldSpec(objects, held))

    # -- domains --------------------------------------------------------------------------
    def _sample_domains(self):
        refused: set[str] = set()   # variables whose sampling is not supported (told once)
        for ci, c in enumerate(self.constraints):
            samples = self.catalogue[c.predicate].samples
            if samples is None:
                continue
            deadline.check("sampling domains")
            ref = c.args[samples.arg][1]
            var = self.variables.get(ref)
            if var is None or var.defined_by is not None:
                continue
            var.defined_by, var.sampler = ci, samples.sampler
            kind, around = c.args[samples.around]
            anchor = anchor_pose = plane = body = None
            plane_name = ""
            if kind == "ref":
                anchor = around
                anchor_pose = self.constants.get(around)
            else:
                plane_name = around
                plane = self.scene.planes[around]
            obj = self._task_arg(c, "object")
            grasp = opening = support = None
            if samples.sampler in GRASP_SAMPLERS:
                if obj is None:
                    self.problems.append(self._unsupported(c, f"the {samples.sampler} sampler needs an object argument"))
                    refused.add(var.name)
                    continue
                grasp = self.scene.grasp(obj)
                opening = self._opening(c)
            if obj is not None:
                body = self.scene.objects[obj]
                if anchor_pose is None and samples.sampler == "placement":
                    anchor_pose = self._initial_object_pose(obj)
            target = obj if samples.sampler == "base_reach" else plane_name or (obj or "")
            if samples.sampler == "stack":
                below = self._task_args(c, "object")[1:]
                if not below:
                    self.problems.append(self._unsupported(c, "the stack sampler needs the object below as a second object argument"))
                    refused.add(var.name)
                    continue
                target, support = below[0], self.scene.objects[below[0]]
            # A base ring around a fixed object is absolute; around an object pose that is
            # itself a variable (an object stacked earlier) it is relative to that pose.
            ring_anchor = anchor if anchor is not None and anchor not in self.constants else None
            var.domain = sample(samples.sampler, self.scene.sampling,
                                anchor=ring_anchor if samples.sampler.startswith("base") else anchor,
                                anchor_pose=anchor_pose if samples.sampler != "base_place" else None,
                                plane=plane, plane_name=plane_name, body=body, target=target,
                                grasp=grasp, opening=opening, support=support)
        for var in self.variables.values():
            if var.defined_by is None:
                users = sorted({c.predicate for c in self.constraints if var.name in [v for k, v in c.args.values() if k == "ref"]})
                step = self.skeleton.steps[var.first_step]
                self.problems.append(step.problem(
                    f"step {var.first_step + 1}",
                    f"pose reference {var.name!r} is not an initial pose and no precondition samples it "
                    f"(used by {', '.join(users) or 'nothing'})",
                    "check its spelling" + (f"; {did_you_mean(var.name, [r for r in self.refs.canonical.values() if r != var.name])}")))
            elif not var.domain and var.name not in refused:   # a refused sampling is told already
                var.why_empty = self._why_empty(var)
        # Scopes: own variables, the anchors they are relative to, and world references.
        for c in self.constraints:
            own = [v for k, v in c.args.values() if k == "ref" and v in self.variables]
            reads = list(own)
            for v in own:
                reads += self._anchors(v)
            for _, ref in c.world.objects:
                if ref in self.variables:
                    reads.append(ref)
            for _, _, g in c.world.held:
                if g in self.variables:
                    reads.append(g)
                else:
                    self.problems.append(self._unsupported(c, f"the grasp {g!r} of a held object must be a sampled hand pose"))
            c.own = tuple(dict.fromkeys(own))
            c.scope = tuple(dict.fromkeys(reads))

    def _task_arg(self, c: ConstraintSpec, type_: str) -> str | None:
        """The first task argument of type ``type_`` (robot, hand, object, plane) of ``c``."""
        return next(iter(self._task_args(c, type_)), None)

    def _task_args(self, c: ConstraintSpec, type_: str) -> list[str]:
        """The task arguments of type ``type_`` of ``c``, in the catalogue's order."""
        types = self.catalogue[c.predicate].args
        return [v for k, (t, v) in c.args.items() if t == "task" and types[k] == type_]

    def _opening(self, c: ConstraintSpec) -> float | None:
        """The opening of the hand a grasp-derived pose is sampled for (None: no hand argument)."""
        robot, hand = self._task_arg(c, "robot"), c.hand or self._task_arg(c, "hand")
        if hand is None:
            return None
        descs = [self.robots[robot]] if robot in self.robots else list(self.robots.values())
        found = [d.hands[hand].opening for d in descs if hand in d.hands]
        return found[0] if found else None

    def _why_empty(self, var: Variable) -> str:
        """Why ``var``'s sampler gave it no candidate, in the scene's terms."""
        c = self.constraints[var.defined_by]
        if var.sampler == "placement":
            name = self._task_arg(c, "plane")
            plane, padding = self.scene.planes[name], self.scene.sampling.resolved("placement").padding
            return (f"plane {name} ({plane.size[0]:g} x {plane.size[1]:g} m) leaves no room for a placement "
                    f"inside its padding of {padding:g} m (sampling.placement.padding)")
        if var.sampler in GRASP_SAMPLERS:
            obj, hand, opening = self._task_arg(c, "object"), self._task_arg(c, "hand"), self._opening(c)
            grasp = self.scene.grasp(obj)
            if opening is not None:
                return (f"no pair of faces of {obj} that its grasp types ({', '.join(grasp.types)}) close on "
                        f"fits {hand}'s opening of {opening:.3f} m")
            return f"the grasp settings of {obj} give no grasp"
        return f"the {var.sampler} sampler gives no candidate with the scene's sampling settings"

    def _anchors(self, var: str) -> list[str]:
        out = []
        for cand in self.variables[var].domain[:1]:
            if cand.anchor and cand.anchor in self.variables:
                out += [cand.anchor] + self._anchors(cand.anchor)
        return out

    def _initial_object_pose(self, obj: str) -> Pose:
        return self.constants[self.refs.get(self.scene.object_pose_ref(obj))]

    def _unsupported(self, c: ConstraintSpec, message: str) -> Diagnostic:
        step = self.skeleton.steps[c.step]
        aname = _schema_name(self.loaded, step.action)
        index = next((i for i, p in enumerate(self.loaded.domain.actions[aname].preconditions)
                      if p.atom.predicate == c.predicate), None)
        where = self._in_domain(aname, *(("preconditions", index) if index is not None else ()))
        return step.problem(f"step {c.step + 1}", f"{c.predicate} ({where}): {message}")

    def _in_domain(self, action: str, *loc) -> str:
        """``file:line`` of an action schema (or a part of it) in the domain file: a
        problem met in a skeleton step may be the domain's."""
        line = (self.loaded.located.where(("actions", action) + loc) or (None,))[0]
        return f"{self.loaded.file}:{line}" if line is not None else self.loaded.file

    # -- ordering -------------------------------------------------------------------------
    def _rank(self):
        """Group = action (merged forward by `orders_with: next`); depth = how many
        same-group variables the sampling constraint of a variable waits for."""
        steps = self.skeleton.steps
        actions = self.loaded.domain.actions
        by_lower = {a.lower(): a for a in actions}
        group_of = [0] * len(steps)
        g = 0
        pending = []
        for i, step in enumerate(steps):
            pending.append(i)
            if actions[by_lower[step.action.lower()]].orders_with != "next" or i == len(steps) - 1:
                for j in pending:
                    group_of[j] = g
                pending, g = [], g + 1
        for var in self.variables.values():
            var.group = group_of[var.first_step]
        memo: dict[str, int] = {}

        def depth(name: str, seen=()) -> int:
            if name in memo:
                return memo[name]
            var = self.variables[name]
            c = self.constraints[var.defined_by]
            deps = [v for v in c.scope if v != name and v not in seen
                    and self.variables[v].group == var.group]
            memo[name] = 0 if not deps else 1 + max(depth(d, seen + (name,)) for d in deps)
            return memo[name]

        for name in self.variables:
            self.variables[name].depth = depth(name)
