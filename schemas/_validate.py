"""Validate located YAML data against a pydantic model, keeping file:line in errors."""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from skelcsp.schemas.errors import InputError, Diagnostic, did_you_mean, shown
from skelcsp.schemas._yaml import Located, load_yaml

M = TypeVar("M", bound=BaseModel)


def _owner(model: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    """Walk ``loc`` through models and the dict/list annotations between them."""
    current: Any = model
    for part in loc:
        if isinstance(current, type) and issubclass(current, BaseModel):
            field = current.model_fields.get(part) if isinstance(part, str) else None
            if field is None:
                return None
            current = field.annotation
            continue
        # typing containers: dict[str, X] / list[X] / X | None
        args = [a for a in getattr(current, "__args__", ()) if a is not type(None)]
        origin = getattr(current, "__origin__", None)
        if origin is dict and len(args) == 2:
            current = args[1]
        elif origin in (list, tuple) and args:
            current = args[0]
        elif len(args) == 1:
            current = args[0]
            # retry this part against the unwrapped annotation
            if isinstance(current, type) and issubclass(current, BaseModel):
                field = current.model_fields.get(part) if isinstance(part, str) else None
                if field is None:
                    return None
                current = field.annotation
        else:
            return None
    while not (isinstance(current, type) and issubclass(current, BaseModel)):
        args = [a for a in getattr(current, "__args__", ()) if a is not type(None)]
        if len(args) != 1:
            return None
        current = args[0]
    return current


#: What a name in a scene (a robot, plane, object, hand, pose reference) may look like.
NAME_RULE = "a name starts with a letter or _ and holds letters, digits, _, - and ."


def _in_data(data: Any, loc: tuple) -> tuple[tuple, bool]:
    """Pydantic's ``loc`` as a path through the data, and whether it names a dict key.

    Pydantic adds tags of its own to a path (``[key]`` for a key, ``function-after[...]``
    for a validator); a key the user wrote may hold brackets too. So each part is looked
    up in the data: what is there is the user's, what is not is pydantic's, except the
    last part of a missing key or item.
    """
    out: list = []
    current = data
    for i, part in enumerate(loc):
        if isinstance(current, dict) and not isinstance(part, bool) and part in current:
            current = current[part]
            out.append(part)
        elif isinstance(current, list) and isinstance(part, int) and 0 <= part < len(current):
            current = current[part]
            out.append(part)
        elif part == "[key]":
            return tuple(out), True
        elif i == len(loc) - 1:
            out.append(part)
    return tuple(out), False


def _value_at(data: Any, loc: tuple) -> Any:
    for part in loc:
        data = data[part]
    return data


def problems_from(error: ValidationError, located: Located, model: type[BaseModel],
                  prefix: tuple = ()) -> list[Diagnostic]:
    """Each of pydantic's errors as a :class:`Diagnostic` at its file:line."""
    problems = []
    short: dict[tuple, int] = {}   # a list too short -> how many items it needs
    for err in error.errors(include_url=False):
        loc, is_key = _in_data(located.data, tuple(err["loc"]))
        kind = err["type"]
        if is_key:
            problems.append(located.problem(prefix + loc, f"bad name {shown(loc[-1])}", NAME_RULE))
        elif kind == "extra_forbidden":
            owner = _owner(model, tuple(loc[:-1]))
            allowed = [a for a, f in owner.model_fields.items() if not f.exclude] if owner else []
            problems.append(located.problem(prefix + loc, f"unknown key {shown(loc[-1])}",
                                            did_you_mean(loc[-1], allowed)))
        elif kind == "missing" and loc and isinstance(loc[-1], int):
            short[loc[:-1]] = max(short.get(loc[:-1], 0), loc[-1] + 1)
        elif kind == "missing":
            problems.append(located.problem(prefix + loc, "required key is missing"))
        else:
            problems.append(located.problem(prefix + loc, _message(err)))
    for loc, want in short.items():
        have = len(_value_at(located.data, loc))
        problems.append(located.problem(prefix + loc, f"expected {want} values, got {have}"))
    return problems


def _message(err: dict) -> str:
    kind, msg, ctx = err["type"], err["msg"], err.get("ctx") or {}
    if kind in ("too_short", "too_long"):
        bound = ctx.get("min_length") if kind == "too_short" else ctx.get("max_length")
        msg = (f"expected {'at least' if kind == 'too_short' else 'at most'} {bound} "
               f"item{'s' if bound != 1 else ''}, got {ctx.get('actual_length')}")
    elif msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    elif msg.startswith("Input should be "):
        msg = "should be " + msg[len("Input should be "):]
    got = err.get("input")
    if isinstance(got, (dict, list)) or got is None or kind in ("too_short", "too_long"):
        return msg
    return f"{msg} (got {shown(got)})"


def validate(model: type[M], located: Located, extra: dict | None = None) -> M:
    data = located.data
    if data is None:
        raise InputError([located.problem((), f"the file is empty; expected a {model.__name__} mapping")])
    if not isinstance(data, dict):
        raise InputError([located.problem((), f"expected a mapping ({model.__name__}), got {type(data).__name__}")])
    try:
        return model.model_validate({**data, **(extra or {})})
    except ValidationError as exc:
        raise InputError(problems_from(exc, located, model)) from None


def load_model(model: type[M], path: str | Path, extra: dict | None = None) -> M:
    return validate(model, load_yaml(path), extra)
