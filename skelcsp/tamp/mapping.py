"""The PDDL-to-skeleton mapping file: which YAML action each PDDL action is.

A task-level PDDL domain has no pose parameters; the mapping (``<domain>.mapping.yaml``
next to the PDDL domain, see ``schemas/data/pddl/pick-place.mapping.yaml``) says, per
PDDL action, which YAML action schema it becomes, where each schema argument comes from
(a PDDL parameter, the pose the state holds now, or a fresh pose reference), and which
PDDL fact to add to the task problem when that step's motion check fails.

This module validates the file on its own and against the YAML domain
(:func:`load_mapping`); :func:`check_against_pddl` checks it against a parsed PDDL
domain and problem. Every problem names file, line and the names involved.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, field_validator

from skelcsp.compiler import load_domain
from skelcsp.schemas.domain import POSE_TYPES, TASK_TYPES
from skelcsp.schemas.errors import InputError, Diagnostic, did_you_mean
from skelcsp.schemas.load import LoadedDomain, Located, load_yaml, validate

__all__ = ["Mapping", "ActionMapping", "LoadedMapping", "Source", "FactTemplate", "load_mapping",
           "default_mapping_path", "check_against_pddl", "ANY_PREDICATE", "CULPRIT"]

#: The ``learn`` key that stands for every predicate without an entry of its own.
ANY_PREDICATE = "*"
#: The name a learned fact may use for the movable object the failing checks blame:
#: the one their reasons name most often (``(obstructs ?culprit ?o)``).
CULPRIT = "culprit"

_NAME = r"[A-Za-z_][\w-]*"
_SOURCE = re.compile(rf"^(?:(current)|new\s+([A-Za-z_]\w*)|initial\s+({_NAME})|({_NAME}))$")
_FACT = re.compile(rf"\(\s*({_NAME})((?:\s+\?{_NAME})*)\s*\)")
_FACTS = re.compile(rf"^\s*(?:{_FACT.pattern}\s*)+$")
_RESERVED = ("current", "new", "initial", CULPRIT)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ActionMapping(_Strict):
    """One PDDL action: the YAML schema it becomes and where its arguments come from."""

    action: str = Field(description="The YAML action schema this PDDL action becomes")
    parameters: tuple[str, ...] = Field(
        description="Names for the PDDL action's parameters, in order")
    args: dict[str, str] = Field(
        description="Every YAML schema parameter: a PDDL parameter name, `current`, "
        "`new <Name>` (a fresh pose reference) or `initial <parameter>` (that object's "
        "initial pose in the scene)")
    learn: dict[str, str | tuple[str, ...]] = Field(
        default_factory=dict,
        description="Failing predicate (or `*`) -> PDDL facts over ?parameters (and ?culprit, "
        "the movable object the failing checks name most) to add when this step's motion "
        "check fails; a list: the first of them that applies and is new")

    @field_validator("args")
    @classmethod
    def _sources_parse(cls, value: dict[str, str]) -> dict[str, str]:
        for key, text in value.items():
            if not isinstance(text, str) or not _SOURCE.match(text.strip()):
                raise ValueError(f"{key}: expected a PDDL parameter name, `current`, "
                                 f"`new <Name>` or `initial <parameter>`, got {text!r}")
        return value

    @field_validator("learn")
    @classmethod
    def _facts_parse(cls, value: dict) -> dict[str, tuple[str, ...]]:
        out = {}
        for key, texts in value.items():
            texts = (texts,) if isinstance(texts, str) else tuple(texts)
            for text in texts:
                if not isinstance(text, str) or not _FACTS.match(text):
                    raise ValueError(f"{key}: expected a PDDL fact such as '(blocked-placement ?o ?p)' (or several), "
                                     f"got {text!r}")
            out[key] = texts
        return out


class Mapping(_Strict):
    """A whole mapping file."""

    domain: str | None = Field(None, description="YAML domain, relative to this file "
                               "(default: the built-in pick-and-place domain)")
    types: dict[str, str] = Field(description="PDDL type -> task type (robot, hand, object, plane)")
    actions: dict[str, ActionMapping] = Field(min_length=1, description="PDDL action name -> mapping")


@dataclass(frozen=True)
class Source:
    """Where one YAML argument comes from: ``param`` (a PDDL parameter's index),
    ``current`` (the pose the state holds), ``new`` (a fresh pose reference) or
    ``initial`` (the scene's initial pose of the object a PDDL parameter names)."""

    kind: str
    index: int = -1      # param, initial: position among the PDDL parameters
    name: str = ""       # new: the base name; param, initial: the parameter's name


@dataclass(frozen=True)
class FactTemplate:
    """``(predicate ?a ?b)`` over PDDL parameter positions; position -1 is ``?culprit``."""

    predicate: str
    indices: tuple[int, ...]
    text: str

    @property
    def needs_culprit(self) -> bool:
        return -1 in self.indices

    def ground(self, args: tuple[str, ...], culprit: str | None = None) -> tuple[str, tuple[str, ...]] | None:
        """The fact for one ground PDDL action; None when it names ``?culprit`` and there
        is none."""
        if self.needs_culprit and culprit is None:
            return None
        return self.predicate, tuple(culprit if i == -1 else args[i] for i in self.indices)


@dataclass
class LoadedAction:
    pddl_name: str            # lowercased, as the PDDL reader gives it
    schema: str               # canonical YAML action name
    parameters: tuple[str, ...]
    sources: dict[str, Source]      # YAML parameter -> source, in YAML parameter order
    # predicate or "*" -> alternatives, the first applicable wins; each the facts learned together
    learn: dict[str, tuple[tuple[FactTemplate, ...], ...]]


class LoadedMapping:
    """A validated mapping, its YAML domain, and where it was read from."""

    def __init__(self, mapping: Mapping, located: Located, domain: LoadedDomain,
                 actions: dict[str, LoadedAction]):
        self.mapping = mapping
        self.located = located
        self.file = located.file
        self.domain = domain
        self.actions = actions
        self.types = {k.lower(): v for k, v in mapping.types.items()}

    def problem(self, loc: tuple, message: str, hint: str = "") -> Diagnostic:
        return self.located.problem(loc, message, hint)

    def key_of(self, pddl_name: str) -> str:
        """The mapping's own spelling of a (lowercased) PDDL action name."""
        return next(k for k in self.mapping.actions if k.lower() == pddl_name)


def default_mapping_path(pddl_domain: str | Path) -> Path:
    """``pick-place.pddl`` -> ``pick-place.mapping.yaml`` in the same folder."""
    path = Path(pddl_domain)
    return path.with_name(f"{path.stem}.mapping.yaml")


def load_mapping(path: str | Path) -> LoadedMapping:
    """Read and validate a mapping file against its YAML domain and catalogue.

    Raises :class:`InputError` listing every problem (file, line, field, names).
    """
    located = load_yaml(path)
    mapping = validate(Mapping, located)
    problems: list[Diagnostic] = []
    domain_path = None
    if mapping.domain is not None:
        domain_path = Path(mapping.domain)
        if not domain_path.is_absolute():
            domain_path = Path(located.file).parent / domain_path
        if not os.path.exists(domain_path):   # False, not OSError, for a name too long
            raise InputError([located.problem(("domain",), f"YAML domain {str(domain_path)!r} not found")])
    domain = load_domain(domain_path)
    for ptype, ttype in mapping.types.items():
        if ttype not in TASK_TYPES:
            problems.append(located.problem(("types", ptype), f"{ttype!r} is not a task type",
                                            did_you_mean(ttype, TASK_TYPES)))
    seen: dict[str, str] = {}
    actions: dict[str, LoadedAction] = {}
    for name, am in mapping.actions.items():
        if name.lower() in seen:
            problems.append(located.problem(("actions", name), f"PDDL action {name!r} is mapped twice "
                                            f"(also as {seen[name.lower()]!r}; PDDL names are case-insensitive)"))
            continue
        seen[name.lower()] = name
        loaded = _load_action(name, am, domain, located, problems)
        if loaded is not None:
            actions[name.lower()] = loaded
    if problems:
        raise InputError(problems)
    return LoadedMapping(mapping, located, domain, actions)


def _load_action(name: str, am: ActionMapping, domain: LoadedDomain, located: Located,
                 problems: list[Diagnostic]) -> LoadedAction | None:
    loc = ("actions", name)
    before = len(problems)
    schemas = domain.domain.actions
    by_lower = {a.lower(): a for a in schemas}
    schema_name = by_lower.get(am.action.lower())
    if schema_name is None:
        problems.append(located.problem(loc + ("action",), f"the YAML domain has no action {am.action!r}",
                                        did_you_mean(am.action, schemas)))
        return None
    schema = schemas[schema_name]
    params = [p.lower() for p in am.parameters]
    for i, p in enumerate(am.parameters):
        if not re.fullmatch(_NAME, p):
            problems.append(located.problem(loc + ("parameters", i), f"bad parameter name {p!r}"))
        elif p.lower() in _RESERVED:
            problems.append(located.problem(loc + ("parameters", i), f"{p!r} is a keyword of `args`",
                                            "name the parameter differently"))
        elif params.index(p.lower()) != i:
            problems.append(located.problem(loc + ("parameters", i), f"parameter {p!r} is named twice"))
    for key in am.args:
        if key not in schema.parameters:
            problems.append(located.problem(loc + ("args", key), f"{schema_name} has no parameter {key!r}",
                                            did_you_mean(key, schema.parameters)))
    missing = [p for p in schema.parameters if p not in am.args]
    if missing:
        problems.append(located.problem(loc + ("args",), f"{schema_name}'s {', '.join(missing)} "
                                        f"{'is' if len(missing) == 1 else 'are'} not mapped",
                                        "every parameter of the YAML schema needs a source"))
    catalogue = domain.catalogue.predicates
    state_named = {a for pre in schema.preconditions
                   if catalogue.get(pre.atom.predicate) is not None and catalogue[pre.atom.predicate].kind == "state"
                   for a in pre.atom.args}
    sources: dict[str, Source] = {}
    for pname, ptype in schema.parameters.items():
        text = am.args.get(pname)
        if text is None:
            continue
        m = _SOURCE.match(text.strip())
        where = loc + ("args", pname)
        if ptype in POSE_TYPES:
            if m.group(1):
                if pname not in state_named:
                    problems.append(located.problem(where, f"`current` needs a state precondition of "
                                                    f"{schema_name} that names {pname}, and there is none",
                                                    "write `new <Name>` for a pose the action chooses"))
                sources[pname] = Source("current")
            elif m.group(2):
                sources[pname] = Source("new", name=m.group(2))
            elif ptype == "object_pose" and m.group(3):
                if m.group(3).lower() not in params:
                    problems.append(located.problem(where, f"{m.group(3)!r} is not one of this action's parameters "
                                                    f"({', '.join(am.parameters)})", did_you_mean(m.group(3), am.parameters)))
                else:
                    sources[pname] = Source("initial", params.index(m.group(3).lower()), m.group(3))
            else:
                problems.append(located.problem(
                    where, f"{schema_name}'s {pname} is a {ptype}, and the PDDL actions have no poses: write "
                    + ("`current`, `new <Name>` or `initial <parameter>`" if ptype == "object_pose"
                       else "`current` or `new <Name>`")))
        else:
            if not m.group(4):
                problems.append(located.problem(where, f"{schema_name}'s {pname} is a {ptype}: "
                                                "name the PDDL parameter it comes from",
                                                f"one of {', '.join(am.parameters)}"))
            elif m.group(4).lower() not in params:
                problems.append(located.problem(where, f"{m.group(4)!r} is not one of this action's parameters "
                                                f"({', '.join(am.parameters)})", did_you_mean(m.group(4), am.parameters)))
            else:
                sources[pname] = Source("param", params.index(m.group(4).lower()), m.group(4))
    used = {a.atom.predicate for a in schema.preconditions}
    learn: dict[str, tuple[tuple[FactTemplate, ...], ...]] = {}
    for key, texts in am.learn.items():
        where = loc + ("learn", key)
        if key != ANY_PREDICATE:
            if key not in catalogue:
                problems.append(located.problem(where, f"unknown predicate {key!r}", did_you_mean(key, catalogue)))
                continue
            if key not in used or catalogue[key].kind == "state":
                problems.append(located.problem(where, f"{key} is not a pose or path precondition of {schema_name}",
                                                did_you_mean(key, sorted(p for p in used
                                                                         if catalogue.get(p) and catalogue[p].kind != "state"))))
                continue
        alternatives = []
        for text in texts:
            group = []
            for m in _FACT.finditer(text):
                names = [v[1:] for v in m.group(2).split()]
                bad = [v for v in names if v.lower() not in params and v.lower() != CULPRIT]
                if bad:
                    problems.append(located.problem(where, f"?{bad[0]} is not one of this action's parameters "
                                                    f"({', '.join(am.parameters)})", did_you_mean(bad[0], am.parameters)))
                    continue
                group.append(FactTemplate(m.group(1).lower(), tuple(-1 if v.lower() == CULPRIT else params.index(v.lower())
                                                                    for v in names), m.group(0)))
            alternatives.append(tuple(group))
        learn[key] = tuple(alternatives)
    if len(problems) > before:
        return None
    return LoadedAction(name.lower(), schema_name, tuple(am.parameters), sources, learn)


# -- against a parsed PDDL domain and problem -----------------------------------------------
@dataclass(frozen=True)
class PddlText:
    """A PDDL file's name and text, for pointing at lines."""

    file: str
    text: str

    def line_of(self, pattern: str, after: str | None = None) -> int | None:
        """1-based line of the first match of ``pattern`` (case-insensitive), ignoring
        comments; with ``after``, only past the first match of that pattern."""
        text = re.sub(r";[^\n]*", lambda m: " " * len(m.group(0)), self.text)
        start = 0
        if after is not None:
            m = re.search(after, text, re.IGNORECASE)
            if m is None:
                return None
            start = m.end()
        m = re.search(pattern, text[start:], re.IGNORECASE)
        return None if m is None else text.count("\n", 0, start + m.start()) + 1

    def problem(self, line: int | None, field: str, message: str, hint: str = "") -> Diagnostic:
        return Diagnostic(self.file, line, None, field, message, hint)


def _word(name: str) -> str:
    return rf"(?<![\w-]){re.escape(name)}(?![\w-])"


def check_against_pddl(mapping: LoadedMapping, task, scene_names: dict[str, set[str]]) -> None:
    """Check the mapping against a parsed PDDL task (a :class:`skelcsp.tamp.planner.Task`).

    Every PDDL action needs an entry and the same number of parameters; task arguments'
    PDDL types must map to the YAML parameter's type; learned facts must be PDDL
    predicates the domain requires false somewhere; and PDDL objects of mapped types must
    be in the scene (``scene_names``: task type -> lowercased names). Raises InputError.
    """
    problems: list[Diagnostic] = []
    dom = task.domain_text
    pddl_actions = task.actions()             # name -> [(param, type)]
    negated = task.negated_in_preconditions()
    fluents = task.fluents()                  # name -> [type]
    for name, params in pddl_actions.items():
        line = dom.line_of(rf"\(\s*:action\s+{_word(name)}")
        loaded = mapping.actions.get(name)
        if loaded is None:
            problems.append(dom.problem(line, f"action {name}", f"PDDL action {name!r} has no entry in the "
                                        f"mapping {mapping.file}", "add it under `actions:` with the YAML "
                                        f"action it becomes ({', '.join(mapping.domain.domain.actions)})"))
            continue
        key = mapping.key_of(name)
        if len(params) != len(loaded.parameters):
            problems.append(mapping.problem(
                ("actions", key, "parameters"),
                f"PDDL action {name!r} takes {len(params)} parameters "
                f"({' '.join('?' + p for p, _ in params)}, {dom.file}:{line}) but the mapping names "
                f"{len(loaded.parameters)} ({', '.join(loaded.parameters)})"))
            continue
        schema = mapping.domain.domain.actions[loaded.schema]
        for yname, src in loaded.sources.items():
            if src.kind == "initial":
                pddl_param, pddl_type = params[src.index]
                got = _task_type(mapping, task, pddl_type)
                if got != "object":
                    problems.append(mapping.problem(
                        ("actions", key, "args", yname),
                        f"`initial ?{pddl_param}` needs a movable object, but ?{pddl_param} of {name!r} is "
                        f"{_a(pddl_type)} ({f'mapped to {got}' if got else 'a type not mapped'} in `types`)"))
                continue
            if src.kind != "param":
                continue
            pddl_param, pddl_type = params[src.index]
            want = schema.parameters[yname]
            got = _task_type(mapping, task, pddl_type)
            if got != want:
                problems.append(mapping.problem(
                    ("actions", key, "args", yname),
                    f"{loaded.schema}'s {yname} is {_a(want)} but PDDL parameter ?{pddl_param} of {name!r} is "
                    f"{_a(pddl_type)} ({f'mapped to {got}' if got else 'a type not mapped'} in `types`)"))
        for pred, group in [(p, g) for p, alts in loaded.learn.items() for g in alts]:
            where = ("actions", key, "learn", pred)
            if not any(t.predicate in negated for t in group):
                shown = " or ".join(f"(not ({t.predicate} ...))" for t in group)
                problems.append(mapping.problem(
                    where, f"no PDDL action requires {shown}: learning it would "
                    "not change the next plan", f"add the negated precondition to the actions in {dom.file}"))
            for template in group:
                problems.extend(_fact_problems(mapping, task, loaded, params, fluents, where, template))
    for key, loaded in mapping.actions.items():
        if key not in pddl_actions:
            problems.append(mapping.problem(("actions", mapping.key_of(key)),
                                            f"the PDDL domain {dom.file} has no action {key!r}",
                                            did_you_mean(key, pddl_actions)))
    for ptype in mapping.mapping.types:
        if not task.has_type(ptype.lower()):
            problems.append(mapping.problem(("types", ptype), f"the PDDL domain has no type {ptype!r}",
                                            did_you_mean(ptype, task.type_names())))
    prob = task.problem_text
    for obj, otype in task.objects():
        ttype = _task_type(mapping, task, otype)
        if ttype is None or obj in scene_names[ttype]:
            continue
        line = prob.line_of(_word(obj), after=r"\(\s*:objects")
        problems.append(prob.problem(line, f"object {obj}", f"the scene has no {ttype} {obj!r} "
                                     f"(PDDL type {otype} maps to {ttype})",
                                     did_you_mean(obj, scene_names[ttype])))
    if problems:
        raise InputError(problems)


def _fact_problems(mapping: LoadedMapping, task, loaded: LoadedAction, params, fluents, where,
                   template: FactTemplate) -> list[Diagnostic]:
    """What is wrong with one learned fact against the PDDL domain: an unknown predicate,
    the wrong number of arguments, or arguments of the wrong type."""
    sig = fluents.get(template.predicate)
    if sig is None:
        return [mapping.problem(where, f"the PDDL domain has no predicate {template.predicate!r}",
                                did_you_mean(template.predicate, fluents))]
    if len(sig) != len(template.indices):
        return [mapping.problem(where, f"PDDL predicate {template.predicate!r} takes {len(sig)} "
                                f"arguments, the fact gives {len(template.indices)}")]
    problems = []
    for i, want in zip(template.indices, sig):
        if i == -1:
            if _task_type(mapping, task, want) != "object":
                problems.append(mapping.problem(where, f"?{CULPRIT} is a movable object, but "
                                                f"{template.predicate!r} takes a {want} there"))
        elif not task.is_subtype(params[i][1], want):
            problems.append(mapping.problem(where, f"?{loaded.parameters[i]} is a {params[i][1]} but "
                                            f"{template.predicate!r} takes a {want} there"))
    return problems


def _a(word: str) -> str:
    return f"{'an' if word[:1].lower() in 'aeiou' else 'a'} {word}"


def _task_type(mapping: LoadedMapping, task, pddl_type: str) -> str | None:
    """The task type a PDDL type (or its nearest mapped ancestor) maps to."""
    for t in task.ancestors(pddl_type):
        if t in mapping.types:
            return mapping.types[t]
    return None
