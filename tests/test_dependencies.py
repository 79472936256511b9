"""Every third-party module the package imports is declared in pyproject.toml.

A module imported anywhere in the core packages must come from a core dependency: even an
import inside a function (SciPy's, for a base path's explanation) runs on a plain
``pip install``. Only the places listed in ``OPTIONAL`` may import an extra's modules, and
that extra must name the distribution.
"""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from importlib.metadata import packages_distributions
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("schemas", "backends", "plugins", "compiler", "skelcsp")

#: module -> (extra, distribution, the files or folders that may import it)
OPTIONAL = {
    "dartpy": ("dart", "dartpy", ("backends/dart/",)),
    "matplotlib": ("plots", "matplotlib", ("skelcsp/cli/bench.py", "skelcsp/evaluation/plots.py")),
    "ray": ("ray", "ray", ("skelcsp/batch/", "skelcsp/evaluation/throughput.py")),
    "unified_planning": ("planning", "unified-planning", ("skelcsp/tamp/",)),
    "pytest": ("test", "pytest", ("plugins/testing.py",)),
}


def _name(requirement: str) -> str:
    return re.sub(r"[-_.]+", "-", re.match(r"[A-Za-z0-9._-]+", requirement).group(0)).lower()


def _imports() -> dict[str, set[str]]:
    """Top-level third-party module -> the files (relative to the root) importing it."""
    found: dict[str, set[str]] = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.Import):
                    names = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    names = [node.module]
                else:
                    continue
                for name in names:
                    top = name.split(".")[0]
                    if top not in sys.stdlib_module_names and top not in ("skelcsp", "__future__"):
                        found.setdefault(top, set()).add(path.relative_to(ROOT).as_posix())
    return found


def test_every_imported_module_is_a_declared_dependency():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    core = {_name(r) for r in project["dependencies"]}
    extras = {k: {_name(r) for r in v} for k, v in project["optional-dependencies"].items()}
    owners = packages_distributions()
    problems = []
    for module, files in sorted(_imports().items()):
        if module in OPTIONAL:
            extra, dist, allowed = OPTIONAL[module]
            if dist not in extras.get(extra, set()):
                problems.append(f"{module}: extra {extra!r} does not list {dist}")
            stray = sorted(f for f in files if not f.startswith(allowed))
            if stray:
                problems.append(f"{module} (extra {extra!r}) imported outside {allowed}: {stray}")
            continue
        dists = {_name(d) for d in owners.get(module, [])}
        if not dists:
            problems.append(f"{module}: imported by {sorted(files)} but installed by no distribution")
        elif not dists & core:
            problems.append(f"{module} ({', '.join(sorted(dists))}): imported by {sorted(files)}, "
                            f"not a core dependency")
    assert not problems, "\n".join(problems)
