"""Public names of a package loaded on first use (a module ``__getattr__``, PEP 562).

A package whose public names live in heavy modules (pydantic models, the simulators)
lists them in a table and gets its ``__getattr__`` and ``__dir__`` from
:func:`lazy_exports`, so that importing the package imports none of them.
"""

from __future__ import annotations

import importlib
import sys
from typing import Callable

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: dict[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package``: a name of ``exports`` (name ->
    the module defining it) is imported when first asked and then kept in the package."""

    def __getattr__(name: str):
        if name in exports:
            value = getattr(importlib.import_module(exports[name]), name)
            setattr(sys.modules[package], name, value)
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(exports))

    return __getattr__, __dir__
