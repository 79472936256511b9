"""The plugin registry: backends and robots found through entry points.

Two groups, read lazily and checked on load (in the manner of fsspec's registry):

* ``skelcsp.backends`` -- a class implementing :class:`skelcsp.backends.Backend`.
* ``skelcsp.robots`` -- a callable returning a :class:`skelcsp.schemas.RobotDescription`.

Nothing is imported until asked for by name, so choosing the DART backend never imports
PyBullet. An unknown name gets the closest known one suggested; a plugin whose optional
dependency is missing says which extra to install; a plugin that fails to load is
reported with its name and error, never skipped in silence.

A third-party distribution registers in its own ``pyproject.toml``::

    [project.entry-points."skelcsp.robots"]
    my-robot = "my_package:describe"
"""

from __future__ import annotations

import contextlib
import inspect
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from skelcsp.schemas.errors import PluginError, did_you_mean

__all__ = ["PluginInfo", "available", "load_backend", "load_robot", "open_backend"]

BACKENDS = "skelcsp.backends"
ROBOTS = "skelcsp.robots"

# Optional dependencies of the built-in plugins: module -> extra that installs it.
_EXTRAS = {"dartpy": "dart", "pybullet": None, "ompl": None, "example_robot_data": "robots"}


@dataclass(frozen=True)
class PluginInfo:
    name: str
    group: str
    target: str        # "module:attr"
    distribution: str  # the distribution that declares it


def available(group: str) -> dict[str, PluginInfo]:
    """Every plugin declared in ``group``, without importing any of them."""
    found: dict[str, PluginInfo] = {}
    for ep in metadata.entry_points(group=group):
        dist = getattr(ep, "dist", None)
        found[ep.name] = PluginInfo(ep.name, group, ep.value, dist.name if dist else "?")
    return found


def _load(group: str, kind: str, name: str) -> Any:
    eps = {ep.name: ep for ep in metadata.entry_points(group=group)}
    if name not in eps:
        raise PluginError(f"unknown {kind} {name!r}: {did_you_mean(name, eps)}")
    ep = eps[name]
    try:
        return ep.load()
    except ModuleNotFoundError as exc:
        missing = (exc.name or "").split(".")[0]
        extra = _EXTRAS.get(missing)
        hint = (f"install it with: pip install 'skelcsp[{extra}]'" if extra
                else f"install the package that provides {missing!r}")
        raise PluginError(f"{kind} {name!r} needs the Python module {missing!r}, "
                          f"which is not installed; {hint}") from None
    except Exception as exc:  # a broken plugin must say so, not vanish
        raise PluginError(f"{kind} {name!r} ({ep.value}) failed to load: "
                          f"{type(exc).__name__}: {exc}") from exc


def load_backend(name: str):
    """The backend class registered as ``name``, checked against the contract."""
    from skelcsp.backends.protocol import Backend

    cls = _load(BACKENDS, "backend", name)
    hooks = [h for h in vars(Backend) if not h.startswith("_") and callable(getattr(Backend, h))]
    missing = [h for h in hooks if not callable(getattr(cls, h, None))]
    if missing:
        raise PluginError(f"backend {name!r} does not implement {', '.join(missing)}")
    return cls


def load_robot(name: str):
    """The robot description registered as ``name``."""
    from skelcsp.schemas.robot import RobotDescription

    factory = _load(ROBOTS, "robot", name)
    try:
        desc = factory() if callable(factory) and not isinstance(factory, RobotDescription) else factory
    except PluginError:
        raise
    except Exception as exc:
        raise PluginError(f"robot {name!r} failed to describe itself: {type(exc).__name__}: {exc}") from exc
    if not isinstance(desc, RobotDescription):
        raise PluginError(f"robot {name!r} returned {type(desc).__name__}, expected a RobotDescription")
    return desc


@contextlib.contextmanager
def open_backend(name: str, scene, robots: dict, *, seed: int = 0, quiet_stdout: bool = False, **options):
    """A backend instance of plugin ``name`` on ``scene``, closed on leaving the block.

    ``options`` are keywords of the backend's constructor (``path_budget`` for
    :class:`~skelcsp.backends.geometric.GeometricBackend`); a backend that takes none of
    them is a :class:`PluginError`. ``quiet_stdout`` sends what the engine prints from C
    while it loads and works (PyBullet's build time, OMPL's log) to stderr, for commands
    whose stdout is JSON.
    """
    from skelcsp.backends.stdio import stdout_to_stderr

    cls = load_backend(name)
    if options:
        try:
            inspect.signature(cls).bind(scene, robots, seed=seed, **options)
        except TypeError as exc:
            raise PluginError(f"backend {name!r} does not take {', '.join(map(repr, options))}: {exc}") from None
    with stdout_to_stderr(quiet_stdout):
        backend = cls(scene, robots, seed=seed, **options)
        try:
            yield backend
        finally:
            backend.close()
