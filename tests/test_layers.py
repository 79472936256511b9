"""The layering rule of docs/architecture.md, read from the imports of every module."""

import ast
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAYERS = {"schemas": 0, "backends": 1, "plugins": 2, "compiler": 3}   # then applications, then cli
SIMULATORS = {"pybullet", "pybullet_data", "dartpy", "ompl"}


def _modules() -> dict[str, Path]:
    dirs = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-dir"]
    mods = {}
    for package, folder in dirs.items():
        for f in (ROOT / folder).rglob("*.py"):
            parts = [p for p in f.relative_to(ROOT / folder).with_suffix("").parts if p != "__init__"]
            mods.setdefault(".".join([package, *parts]), f)
    return mods


def _imports(name: str, path: Path):
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[: len(package) - node.level + 1] + ([base] if base else []))
            yield base
            yield from (f"{base}.{a.name}" for a in node.names)


def _rank(module: str) -> int:
    layer = (module.split(".") + [""])[1]
    return LAYERS.get(layer, 5 if layer == "cli" else 4)


def _violations(mods: dict[str, Path]) -> list[str]:
    found = []
    for name, path in sorted(mods.items()):
        here = _rank(name)
        for target in _imports(name, path):
            top = target.split(".")[0]
            if top in SIMULATORS and here in (LAYERS["schemas"], LAYERS["plugins"], LAYERS["compiler"]):
                found.append(f"{name} imports the simulator {target}")
            if not target.startswith("skelcsp.") or target not in mods:
                continue
            if _rank(target) > here and name != "skelcsp.__main__":
                found.append(f"{name} imports upward: {target}")
            private = [p for p in target.split(".")[2:] if p.startswith("_") and not p.startswith("__")]
            if private and target.split(".")[:2] != name.split(".")[:2]:
                found.append(f"{name} imports the private module {target}")
    return found


def test_every_module_imports_only_downward_and_no_private_module_of_another_package():
    assert _violations(_modules()) == []


def test_the_rule_sees_each_kind_of_violation(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("import pybullet\nfrom skelcsp.cli import main\nfrom skelcsp.compiler._solver import X\n")
    mods = {**_modules(), "skelcsp.schemas.bad": bad}
    assert sorted(_violations(mods)) == [
        "skelcsp.schemas.bad imports the private module skelcsp.compiler._solver",
        "skelcsp.schemas.bad imports the simulator pybullet",
        "skelcsp.schemas.bad imports upward: skelcsp.cli",
        "skelcsp.schemas.bad imports upward: skelcsp.compiler._solver",
    ]
