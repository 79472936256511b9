"""Validate located YAML data against a pydantic model, keeping file:line in errors."""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from skelcsp.schemas.errors import InputError, Diagnostic, did_you_mean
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


def problems_from(error: ValidationError, located: Located, model: type[BaseModel],
                  prefix: tuple = ()) -> list[Diagnostic]:
    problems = []
    for err in error.errors(include_url=False):
        loc = prefix + tuple(p for p in err["loc"] if not (isinstance(p, str) and "[" in p))
        kind = err["type"]
        if kind == "extra_forbidden":
            owner = _owner(model, tuple(loc[len(prefix):-1]))
            allowed = list(owner.model_fields) if owner else []
            allowed = [a for a in allowed if not (owner.model_fields[a].exclude)] if owner else []
            problems.append(located.problem(loc, f"unknown key {loc[-1]!r}", did_you_mean(loc[-1], allowed)))
        elif kind == "missing":
            problems.append(located.problem(loc, "required key is missing"))
        else:
            msg = err["msg"]
            if msg.startswith("Value error, "):
                msg = msg[len("Value error, "):]
            got = err.get("input")
            shown = "" if isinstance(got, (dict, list)) or got is None else f" (got {got!r})"
            problems.append(located.problem(loc, msg + shown))
    return problems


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
