"""The predicate catalogue and the domain (action schemas).

The catalogue says what each predicate means to the solver; the domain's action schemas
use its predicates in their preconditions and effects. Both are YAML; see
``schemas/data/predicates.yaml`` and ``schemas/data/pick-place.yaml``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from skelcsp.schemas.errors import shown

__all__ = ["Atom", "parse_atom", "matching", "Catalogue", "PredicateSpec", "Sampler", "Domain",
           "ActionSchema", "Precondition", "TASK_TYPES", "POSE_TYPES"]

TASK_TYPES = ("robot", "hand", "object", "plane")
POSE_TYPES = ("base_pose", "hand_pose", "object_pose")
ArgType = Literal["robot", "hand", "object", "plane", "base_pose", "hand_pose", "object_pose"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# -- atoms ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Atom:
    """``predicate(arg, ...)``, possibly negated (in preconditions, effects and ``during``)."""

    predicate: str
    args: tuple[str, ...]
    negated: bool = False

    def __str__(self) -> str:
        return f"{'not ' if self.negated else ''}{self.predicate}({', '.join(self.args)})"

    def ground(self, binding: dict[str, str]) -> "Atom":
        return Atom(self.predicate, tuple(binding.get(a, a) for a in self.args), self.negated)


def matching(state, atom: Atom, binding: dict[str, str]) -> list[Atom]:
    """The facts of ``state`` that ``atom`` matches under ``binding``, sorted: the same
    predicate and arity, each name ``binding`` binds equal to its value, every other name
    matching any value.

    >>> state = {Atom("stackedOn", ("b2", "b1")), Atom("stackedOn", ("b3", "b2"))}
    >>> [str(f) for f in matching(state, parse_atom("stackedOn(above, obj)"), {"obj": "b1"})]
    ['stackedOn(b2, b1)']
    """
    return sorted((f for f in state if f.predicate == atom.predicate and len(f.args) == len(atom.args)
                   and all(a not in binding or binding[a] == v for a, v in zip(atom.args, f.args))), key=str)


# Arguments as one greedy group, stripped after the match: a lazy group between
# optional spaces backtracks quadratically on a long run of spaces.
_ATOM = re.compile(r"^(not\s+)?([A-Za-z_][\w-]*)\s*\((.*)\)$", re.DOTALL)
_NAME = re.compile(r"^[A-Za-z_][\w-]*$")


def parse_atom(text: str) -> Atom:
    """Parse ``"not robotAt(robot, baseLoc0)"``; raise ValueError with what is wrong.

    >>> parse_atom("robotAt(robot, baseLoc0)")
    Atom(predicate='robotAt', args=('robot', 'baseLoc0'), negated=False)
    """
    m = _ATOM.match(text.strip())
    if not m:
        raise ValueError(f"expected 'predicate(arg, ...)', got {shown(text)}")
    args = tuple(a.strip() for a in m.group(3).split(",")) if m.group(3).strip() else ()
    bad = [a for a in args if not _NAME.fullmatch(a)]
    if bad:
        raise ValueError(f"bad argument name {shown(bad[0])} in {shown(text)}")
    return Atom(m.group(2), args, bool(m.group(1)))


# -- catalogue -------------------------------------------------------------------------
class Sampler(_Strict):
    arg: str = Field(description="The argument whose domain this predicate generates")
    sampler: Literal["base_reach", "base_place", "grasp", "pregrasp", "postgrasp",
                     "placement", "place", "lower", "retract", "stack", "handover"]
    around: str = Field(description="The argument the candidates are anchored on")


class PredicateSpec(_Strict):
    kind: Literal["state", "pose", "path"]
    args: dict[str, ArgType]
    cost: Literal["cheap", "expensive"] = "expensive"
    hook: str | None = Field(None, description="Backend method deciding it (pose and path kinds)")
    samples: Sampler | None = None
    world: tuple[Literal["objects", "held"], ...] = Field(
        ("objects", "held"),
        description="What of the world the check reads: resting objects, held objects")
    description: str = ""


class Catalogue(_Strict):
    predicates: dict[str, PredicateSpec] = Field(min_length=1)


# -- domain -----------------------------------------------------------------------------
class Precondition(_Strict):
    holds: str
    during: tuple[str, ...] = ()

    @field_validator("holds", "during")
    @classmethod
    def _atoms_parse(cls, value):
        for text in ([value] if isinstance(value, str) else value):
            parse_atom(text)
        return value

    @property
    def atom(self) -> Atom:
        return parse_atom(self.holds)

    @property
    def during_atoms(self) -> tuple[Atom, ...]:
        return tuple(parse_atom(t) for t in self.during)


class ActionSchema(_Strict):
    parameters: dict[str, ArgType] = Field(description="Ordered: skeleton arguments bind in this order")
    preconditions: tuple[Precondition, ...] = ()
    effects: tuple[str, ...] = ()
    orders_with: Literal["self", "next"] = Field(
        "self", description="'next': rank this action's variables with the next action's")

    @field_validator("preconditions", mode="before")
    @classmethod
    def _strings_are_preconditions(cls, value):
        if isinstance(value, (list, tuple)):
            return [{"holds": v} if isinstance(v, str) else v for v in value]
        return value

    @field_validator("effects")
    @classmethod
    def _effects_parse(cls, value):
        for text in value:
            parse_atom(text)
        return value

    @property
    def effect_atoms(self) -> tuple[Atom, ...]:
        return tuple(parse_atom(t) for t in self.effects)


class Domain(_Strict):
    name: str
    catalogue: str = Field("predicates.yaml", description="Catalogue file, relative to this file")
    actions: dict[str, ActionSchema] = Field(min_length=1)
