"""Load and cross-check domain, catalogue and scene files.

Every check of a file runs before any error is raised, so one report lists them all.
Each problem names file, line, column and field, and suggests the closest name for a
misspelt one.
"""

from __future__ import annotations

import json
import os
from importlib.resources import files
from pathlib import Path

from skelcsp.schemas.errors import InputError, Diagnostic, did_you_mean
from skelcsp.schemas._validate import validate
from skelcsp.schemas._yaml import Located, load_yaml, read_text
from skelcsp.schemas.domain import POSE_TYPES, Catalogue, Domain, parse_atom
from skelcsp.schemas.limits import MAX_CANDIDATES
from skelcsp.schemas.scene import Scene

__all__ = ["load_catalogue", "load_domain", "load_scene", "load_json", "builtin", "LoadedDomain",
           "load_yaml", "read_text", "Located", "validate"]


def builtin(name: str) -> Path:
    """Path of a file shipped in ``schemas/data`` (``"pick-place.yaml"``,
    ``"examples/table2.yaml"``)."""
    return Path(str(files("skelcsp.schemas") / "data" / name))


class LoadedDomain:
    """A validated domain with its catalogue and where both were read from."""

    def __init__(self, domain: Domain, catalogue: Catalogue, located: Located, catalogue_located: Located):
        self.domain = domain
        self.catalogue = catalogue
        self.located = located
        self.catalogue_located = catalogue_located
        self.file = located.file


def load_catalogue(path: str | Path) -> tuple[Catalogue, Located]:
    located = load_yaml(path)
    catalogue = validate(Catalogue, located)
    problems = []
    for name, spec in catalogue.predicates.items():
        loc = ("predicates", name)
        if spec.kind != "state" and not spec.hook:
            problems.append(located.problem(loc + ("kind",), f"a {spec.kind} predicate needs a `hook`",
                                            "name the backend method that decides it"))
        if spec.kind == "state" and (spec.hook or spec.samples):
            problems.append(located.problem(loc + ("kind",), "a state predicate takes no `hook` or `samples`"))
        if spec.samples:
            for key in ("arg", "around"):
                value = getattr(spec.samples, key)
                if value not in spec.args:
                    problems.append(located.problem(loc + ("samples", key), f"{value!r} is not an argument",
                                                    did_you_mean(value, spec.args)))
            if spec.samples.arg in spec.args and spec.args[spec.samples.arg] not in POSE_TYPES:
                problems.append(located.problem(loc + ("samples", "arg"), "only a pose argument can be sampled"))
            around = spec.args.get(spec.samples.around)
            if around is not None and around not in POSE_TYPES + ("plane",):
                problems.append(located.problem(loc + ("samples", "around"),
                                                f"candidates are sampled around a pose or a plane, not a {around}"))
    if problems:
        raise InputError(problems)
    return catalogue, located


def load_domain(path: str | Path | None = None) -> LoadedDomain:
    """Load a domain file (default: the built-in pick-and-place) and its catalogue."""
    path = Path(path) if path else builtin("pick-place.yaml")
    located = load_yaml(path)
    domain = validate(Domain, located)
    cat_path = (path.parent / domain.catalogue) if not Path(domain.catalogue).is_absolute() else Path(domain.catalogue)
    if not os.path.exists(cat_path) and domain.catalogue == "predicates.yaml":
        cat_path = builtin("predicates.yaml")
    try:
        catalogue, cat_located = load_catalogue(cat_path)
    except InputError as exc:
        if any(p.message == "file not found" for p in exc.problems):
            raise InputError([located.problem(("catalogue",), f"catalogue {str(cat_path)!r} not found")]) from None
        raise
    loaded = LoadedDomain(domain, catalogue, located, cat_located)
    problems = _check_domain(loaded)
    if problems:
        raise InputError(problems)
    return loaded


def _check_domain(loaded: LoadedDomain) -> list[Diagnostic]:
    """Predicates exist, arities and types agree, every variable is typed once and bound."""
    problems: list[Diagnostic] = []
    preds = loaded.catalogue.predicates
    located = loaded.located
    for aname, action in loaded.domain.actions.items():
        aloc = ("actions", aname)
        types: dict[str, str] = dict(action.parameters)
        state_bound = set(action.parameters)

        def use(atom, loc, allow_kinds):
            spec = preds.get(atom.predicate)
            if spec is None:
                problems.append(located.problem(loc, f"unknown predicate {atom.predicate!r}",
                                                did_you_mean(atom.predicate, preds)))
                return
            if spec.kind not in allow_kinds:
                problems.append(located.problem(loc, f"{atom.predicate} is a {spec.kind} predicate; "
                                                f"only {' or '.join(allow_kinds)} predicates are allowed here"))
                return
            if len(atom.args) != len(spec.args):
                problems.append(located.problem(
                    loc, f"{atom.predicate} takes {len(spec.args)} arguments "
                    f"({', '.join(spec.args)}), got {len(atom.args)}"))
                return
            for arg, (pname, ptype) in zip(atom.args, spec.args.items()):
                known = types.get(arg)
                if known is None:
                    types[arg] = ptype
                elif known != ptype:
                    problems.append(located.problem(
                        loc, f"{arg!r} is a {known} but {atom.predicate}'s {pname!r} takes a {ptype}"))

        pre_atoms = []
        for i, pre in enumerate(action.preconditions):
            ploc = aloc + ("preconditions", i)
            atom = pre.atom
            use(atom, ploc, ("state", "pose", "path"))
            pre_atoms.append((atom, ploc))
            if atom.negated and preds.get(atom.predicate) is not None and preds[atom.predicate].kind != "state":
                problems.append(located.problem(ploc, f"only a state precondition can be negated; "
                                                f"{atom.predicate} is a {preds[atom.predicate].kind} predicate"))
            for j, d in enumerate(pre.during_atoms):
                use(d, ploc + ("during", j), ("state",))
            if atom.predicate in preds and preds[atom.predicate].kind == "state" and pre.during:
                problems.append(located.problem(ploc + ("during",), "a state precondition takes no `during`"))
        # Extra variables are bound by state preconditions; geometric ones must use bound names.
        # A negated state precondition binds nothing: its unbound names match any value.
        for atom, ploc in pre_atoms:
            if preds.get(atom.predicate) is not None and preds[atom.predicate].kind == "state" and not atom.negated:
                state_bound.update(atom.args)
        for atom, ploc in pre_atoms:
            spec = preds.get(atom.predicate)
            if spec is not None and spec.kind != "state":
                for arg in atom.args:
                    if arg not in state_bound:
                        problems.append(located.problem(
                            ploc, f"{arg!r} is neither a parameter nor bound by a state precondition",
                            did_you_mean(arg, state_bound)))
        for i, pre in enumerate(action.preconditions):
            for j, d in enumerate(pre.during_atoms):
                for arg in d.args:
                    if arg not in state_bound:
                        problems.append(located.problem(
                            aloc + ("preconditions", i, "during", j),
                            f"{arg!r} is neither a parameter nor bound by a state precondition",
                            did_you_mean(arg, state_bound)))
        for i, text in enumerate(action.effects):
            eloc = aloc + ("effects", i)
            atom = parse_atom(text)
            use(atom, eloc, ("state",))
            for arg in atom.args:
                # A deleted fact's unbound names match any value (`not stackedOn(obj, below)`).
                if arg not in state_bound and not atom.negated:
                    problems.append(located.problem(eloc, f"{arg!r} is not bound in this action",
                                                    did_you_mean(arg, state_bound)))
    return problems


def load_scene(path: str | Path | None = None) -> Scene:
    """Load a scene file (default: the built-in example) and check its names."""
    path = Path(path) if path else builtin("examples/table2-scene.yaml")
    located = load_yaml(path)
    scene = Scene.from_located(located)
    problems = []
    for group in ("objects", "obstacles"):
        for name, body in getattr(scene, group).items():
            if body.on is not None and body.on not in scene.planes:
                problems.append(located.problem((group, name, "on"), f"no plane named {body.on!r}",
                                                did_you_mean(body.on, scene.planes)))
            if group == "obstacles" and body.pose_ref is not None:
                problems.append(located.problem((group, name, "pose_ref"), "obstacles do not move and take no pose_ref"))
            if group == "obstacles" and body.grasp is not None:
                problems.append(located.problem((group, name, "grasp"), "obstacles are not grasped and take no grasp"))
            if group == "objects" and body.grasp is not None and scene.sampling.too_many(scene.grasp(name)):
                problems.append(located.problem(
                    (group, name, "grasp"), f"at most {MAX_CANDIDATES} candidates per variable; these give "
                    f"more: {', '.join(scene.sampling.too_many(scene.grasp(name)))}", "see docs/limits.md"))
    groups = {"robots": scene.robots, "planes": scene.planes, "objects": scene.objects, "obstacles": scene.obstacles}
    seen: dict[str, str] = {}
    for group, items in groups.items():
        for name in items:
            if name.lower() in seen:
                problems.append(located.problem((group, name), f"name {name!r} is used twice "
                                                f"(also in {seen[name.lower()]}; names are case-insensitive)"))
            seen[name.lower()] = group
    refs: dict[str, tuple] = {}
    for rname, robot in scene.robots.items():
        candidates = [((("robots", rname, "pose_ref")), robot.pose_ref)]
        candidates += [(("robots", rname, "hands", h, "pose_ref"), hand.pose_ref) for h, hand in robot.hands.items()]
        for loc, ref in candidates:
            _claim(refs, ref, loc, located, problems)
    for oname in scene.objects:
        _claim(refs, scene.object_pose_ref(oname), ("objects", oname, "pose_ref"), located, problems)
    if problems:
        raise InputError(problems)
    return scene


def _claim(refs, ref, loc, located, problems):
    if ref.lower() in refs:
        problems.append(located.problem(loc, f"pose reference {ref!r} is used twice",
                                        "each initial pose needs its own reference"))
    refs[ref.lower()] = loc


def load_json(path: str | Path, hint: str):
    """The content of a JSON file skelcsp wrote (a result, a trajectory file); an
    InputError naming the file (and the line of a syntax error) with ``hint`` when it is
    missing or not JSON."""
    name = str(path)
    try:
        text = read_text(path)   # bounded; missing, special and non-UTF-8 files refused
    except InputError as exc:
        raise InputError([Diagnostic(p.file, p.line, p.column, p.field, p.message, p.hint or hint)
                          for p in exc.problems]) from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError([Diagnostic(name, exc.lineno, exc.colno, "", f"not JSON: {exc.msg}", hint)]) from None
    except RecursionError:
        raise InputError([Diagnostic(name, None, None, "", "JSON nested too deep", hint)]) from None
