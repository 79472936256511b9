"""The catalogue checked against the backend contract.

Each pose and path predicate of a catalogue names a ``hook``, and the compiler calls it as
``backend.<hook>(world, **{arg: value for each catalogue arg})``. The hooks and their
keyword arguments are read from :class:`skelcsp.backends.protocol.Backend`, so a misspelt
hook or argument name is an input error pointing at its line of the catalogue, not an
AttributeError in the middle of a search.
"""

from __future__ import annotations

import difflib
import functools
import inspect
from pathlib import Path

from skelcsp.backends.protocol import Backend
from skelcsp.schemas import load as schemas
from skelcsp.schemas.domain import Catalogue
from skelcsp.schemas.errors import Diagnostic, InputError, did_you_mean

__all__ = ["backend_hooks", "contract_problems", "checked", "load_catalogue", "load_domain"]


@functools.cache
def backend_hooks() -> dict[str, tuple[str, ...]]:
    """Each hook of the Backend protocol and its keyword arguments.

    A hook is a method whose first argument after ``self`` is ``world``; that leaves out
    ``close`` and the constructor.
    """
    hooks = {}
    for name, member in vars(Backend).items():
        if name.startswith("_") or not inspect.isfunction(member):
            continue
        params = list(inspect.signature(member).parameters.values())[1:]
        if params and params[0].name == "world":
            hooks[name] = tuple(p.name for p in params[1:] if p.kind is p.KEYWORD_ONLY)
    return hooks


def contract_problems(catalogue: Catalogue, located: schemas.Located) -> list[Diagnostic]:
    """Every ``hook`` that is not a Backend hook, and every argument list the hook does not take."""
    hooks = backend_hooks()
    problems = []
    for name, spec in catalogue.predicates.items():
        if spec.hook is None:
            continue
        loc = ("predicates", name)
        if spec.hook not in hooks:
            problems.append(located.problem(loc + ("hook",), f"{spec.hook!r} is not a hook of the backend "
                                            "protocol (skelcsp.backends.protocol.Backend)",
                                            did_you_mean(spec.hook, hooks)))
            continue
        takes = hooks[spec.hook]
        missing = [a for a in takes if a not in spec.args]
        for arg in spec.args:
            if arg in takes:
                continue
            # A wrong name is most likely a misspelling of an argument the hook misses.
            close = difflib.get_close_matches(arg, missing, n=1, cutoff=0.6)
            if close:
                missing.remove(close[0])
            hint = f"did you mean {close[0]!r}?" if close else f"it takes {', '.join(takes)}"
            problems.append(located.problem(loc + ("args", arg), f"hook {spec.hook} takes no argument "
                                            f"{arg!r}", hint))
        if missing:
            problems.append(located.problem(loc + ("args",), f"hook {spec.hook} needs the argument"
                                            f"{'s' if len(missing) > 1 else ''} {', '.join(missing)}",
                                            f"it takes {', '.join(takes)}"))
    return problems


def load_catalogue(path: str | Path) -> tuple[Catalogue, schemas.Located]:
    """:func:`skelcsp.schemas.load.load_catalogue`, then the hooks checked against the backend contract."""
    catalogue, located = schemas.load_catalogue(path)
    problems = contract_problems(catalogue, located)
    if problems:
        raise InputError(problems)
    return catalogue, located


def load_domain(path: str | Path | None = None) -> schemas.LoadedDomain:
    """:func:`skelcsp.schemas.load.load_domain`, then its catalogue checked against the backend contract."""
    return checked(schemas.load_domain(path))


def checked(loaded: schemas.LoadedDomain) -> schemas.LoadedDomain:
    """``loaded`` itself, once its catalogue keeps the backend contract; else InputError."""
    problems = contract_problems(loaded.catalogue, loaded.catalogue_located)
    if problems:
        raise InputError(problems)
    return loaded
