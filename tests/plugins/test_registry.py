"""The entry-point registry: lazy, checked on load, explicit about failures."""

import subprocess
import sys
from importlib import metadata

import pytest

from skelcsp.schemas.errors import PluginError
from skelcsp.plugins import available, load_backend, load_robot


def test_builtins_are_declared_without_importing_them():
    code = ("import sys; from skelcsp.plugins import available; "
            "b = available('skelcsp.backends'); r = available('skelcsp.robots'); "
            "print(sorted(b), sorted(r), 'pybullet' in sys.modules, 'dartpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['dart', 'pybullet'] ['mobile-panda', 'pr2', 'tiago'] False False"


def test_unknown_name_suggests_the_closest():
    with pytest.raises(PluginError, match="did you mean 'pybullet'"):
        load_backend("pybulet")
    with pytest.raises(PluginError, match="did you mean 'mobile-panda'"):
        load_robot("mobile_panda")


def test_missing_optional_dependency_names_the_extra():
    code = ("import sys; sys.modules['dartpy'] = None\n"
            "from skelcsp.plugins import load_backend\n"
            "try:\n    load_backend('dart')\nexcept Exception as e:\n    print(type(e).__name__, e)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.startswith("PluginError") and "pip install 'skelcsp[dart]'" in out


class _FakeEntryPoint:
    def __init__(self, name, value, loader):
        self.name, self.value, self._loader, self.dist = name, value, loader, None

    def load(self):
        return self._loader()


def test_a_broken_plugin_is_reported_not_skipped(monkeypatch):
    def boom():
        raise RuntimeError("URDF not found")

    eps = [_FakeEntryPoint("broken", "pkg:thing", boom)]
    real = metadata.entry_points
    monkeypatch.setattr(metadata, "entry_points",
                        lambda group=None: eps if group == "skelcsp.robots" else real(group=group))
    with pytest.raises(PluginError, match="robot 'broken' .*failed to load: RuntimeError: URDF not found"):
        load_robot("broken")
    assert "broken" in available("skelcsp.robots")


def test_a_backend_missing_hooks_is_refused(monkeypatch):
    class Half:
        name = "half"

        def close(self):
            pass

    eps = [_FakeEntryPoint("half", "pkg:Half", lambda: Half)]
    real = metadata.entry_points
    monkeypatch.setattr(metadata, "entry_points",
                        lambda group=None: eps if group == "skelcsp.backends" else real(group=group))
    with pytest.raises(PluginError, match="does not implement .*valid_base_path"):
        load_backend("half")


def test_a_robot_plugin_must_return_a_description(monkeypatch):
    eps = [_FakeEntryPoint("odd", "pkg:odd", lambda: (lambda: {"name": "odd"}))]
    real = metadata.entry_points
    monkeypatch.setattr(metadata, "entry_points",
                        lambda group=None: eps if group == "skelcsp.robots" else real(group=group))
    with pytest.raises(PluginError, match="expected a RobotDescription"):
        load_robot("odd")


def test_backend_options_reach_the_constructor(monkeypatch):
    import skelcsp.plugins as plugins
    from skelcsp.plugins import open_backend

    seen = {}

    class Takes:
        def __init__(self, scene, robots, seed=0, path_budget=None):
            seen["path_budget"] = path_budget

        def close(self):
            pass

    class Refuses(Takes):
        def __init__(self, scene, robots, seed=0):
            pass

    monkeypatch.setattr(plugins, "load_backend", {"takes": Takes, "refuses": Refuses}.get)
    with open_backend("takes", None, {}, path_budget=7):
        pass
    assert seen == {"path_budget": 7}
    with pytest.raises(PluginError, match="backend 'refuses' does not take 'path_budget'"):
        with open_backend("refuses", None, {}, path_budget=7):
            pass
    with open_backend("refuses", None, {}):
        pass
