"""Finding a robot description's files, shared by every simulator.

A :class:`~skelcsp.schemas.robot.UrdfSource` names a file inside a pip package's data
(``pybullet_data``, ``example-robot-data``) or on disk. Nothing here imports the package
that ships the files: ``importlib.util.find_spec`` locates a module without executing it
(so asking for ``pybullet_data`` never imports pybullet, and the DART backend stays free
of it), and distributions with no importable module at all -- ``example-robot-data`` 6.0
installs its robots under ``<site-packages>/cmeel.prefix/share/example-robot-data`` and
``import example_robot_data`` fails -- are found through their installed file list
(``importlib.metadata``).
"""

from __future__ import annotations

import importlib.util
import os
import re
import xml.etree.ElementTree as ET
from importlib import metadata
from pathlib import Path

from skelcsp.schemas.robot import RobotDescription, UrdfSource

__all__ = ["data_roots", "resolve_urdf", "resolve_file", "srdf_pairs", "allowed_pairs",
           "package_installed", "collision_meshes", "missing_meshes"]


def package_installed(package: str) -> bool:
    """Whether the distribution or module ``package`` is installed (nothing is imported)."""
    try:
        metadata.distribution(package)
        return True
    except metadata.PackageNotFoundError:
        pass
    try:
        return importlib.util.find_spec(package.replace("-", "_")) is not None
    except (ImportError, ValueError):
        return False


def data_roots(package: str) -> list[Path]:
    """Folders that may hold a pip package's data, most specific first.

    A module's folder (``find_spec``) comes first; then, for a distribution that installs
    data under ``<prefix>/share/<name>``, that folder (found in the distribution's file
    list), then the distribution's install root.
    """
    roots: list[Path] = []
    for module in dict.fromkeys((package, package.replace("-", "_"))):
        try:
            spec = importlib.util.find_spec(module)
        except (ImportError, ValueError):
            spec = None
        if spec is not None:
            if spec.submodule_search_locations:
                roots.extend(Path(p) for p in spec.submodule_search_locations)
            elif spec.origin:
                roots.append(Path(spec.origin).parent)
    try:
        dist = metadata.distribution(package)
    except metadata.PackageNotFoundError:
        dist = None
    if dist is not None:
        for f in dist.files or ():
            parts = f.parts
            if "share" in parts:
                i = parts.index("share")
                if i + 1 < len(parts) and parts[i + 1] == package:
                    roots.append(Path(dist.locate_file(Path(*parts[: i + 2]))))
                    break
        roots.append(Path(dist.locate_file("")))
    return list(dict.fromkeys(roots))


def _locate(source: UrdfSource, path: str, relative_to: str | None) -> tuple[Path, Path]:
    """(file, data root) of ``path`` looked up the way ``source`` says."""
    if source.package:
        roots = data_roots(source.package)
        if not roots:
            raise FileNotFoundError(f"package {source.package!r} (holding {path}) is not installed")
        # os.path.isfile: False, not OSError, for a name too long to exist.
        root = next((r for r in roots if os.path.isfile(r / path)), None)
        if root is None:
            raise FileNotFoundError(f"{path} not found in package {source.package!r} "
                                    f"(looked in {', '.join(map(str, roots))})")
        return (root / path).resolve(), root.resolve()
    found = Path(path)
    if not found.is_absolute() and relative_to:
        found = Path(relative_to).parent / found
    if not os.path.isfile(found):
        raise FileNotFoundError(f"{found} not found")
    return found.resolve(), found.parent.resolve()


def resolve_file(source: UrdfSource, path: str, relative_to: str | None = None) -> Path:
    """A file that ``source`` ships besides the URDF (an SRDF), looked up like its ``path``."""
    return _locate(source, path, relative_to)[0]


def resolve_urdf(source: UrdfSource, relative_to: str | None = None) -> tuple[Path, dict[str, Path]]:
    """The URDF file of ``source`` and the folder of every ``package://`` name it uses.

    ``relative_to`` is the description file a relative, package-less path is read
    against. Packages named in ``source.package_dirs`` are taken from there (relative to
    the package's data root); any other package is looked for next to the URDF and in
    its parent folders up to the data root.
    """
    urdf, root = _locate(source, source.path, relative_to)
    dirs = {name: (root / folder).resolve() for name, folder in source.package_dirs.items()}
    for name in re.findall(r"package://([^/\"']+)/", urdf.read_text(errors="replace")):
        if name in dirs:
            continue
        for folder in [urdf.parent, *urdf.parent.parents]:
            if (folder / name).is_dir():
                dirs[name] = folder / name
                break
            if folder.name == name:
                dirs[name] = folder
                break
            if folder == root:
                break
    return urdf, dirs


def collision_meshes(urdf: Path, package_dirs: dict[str, Path]):
    """(link, filename as written, resolved path or None) of every collision mesh of a
    URDF file; None when its ``package://`` name has no known folder."""
    for link in ET.parse(urdf).getroot().iter("link"):
        for mesh in link.iterfind("collision/geometry/mesh"):
            fn = mesh.get("filename", "")
            if fn.startswith("package://"):
                pkg, _, rest = fn[len("package://"):].partition("/")
                folder = package_dirs.get(pkg)
                yield link.get("name"), fn, (folder / rest) if folder is not None else None
            elif fn.startswith("file://"):
                yield link.get("name"), fn, Path(fn[len("file://"):])
            else:
                yield link.get("name"), fn, urdf.parent / fn


def missing_meshes(urdf: Path, package_dirs: dict[str, Path]) -> list[tuple[str, str]]:
    """(link, filename) of the collision meshes of a URDF file that are not on disk."""
    return [(link, fn) for link, fn, path in collision_meshes(urdf, package_dirs)
            if path is None or not os.path.isfile(path)]


def srdf_pairs(path: Path) -> list[tuple[str, str]]:
    """The ``<disable_collisions link1 link2>`` pairs of an SRDF file.

    MoveIt's setup assistant writes them for link pairs that are adjacent, touch in the
    default pose, or never touched in thousands of random configurations: collision
    checking skips them on the real robot, and so do the backends here.
    """
    root = ET.parse(path).getroot()
    return [(e.get("link1"), e.get("link2")) for e in root.iter("disable_collisions")
            if e.get("link1") and e.get("link2")]


def allowed_pairs(desc: RobotDescription) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """The allowed self-collision pairs of a description: its ``allowed_collisions``, and
    the pairs of its SRDF if it names one (empty otherwise).

    They come apart because they are checked apart: a link named in
    ``allowed_collisions`` must exist (a typo there would silently allow nothing), while
    an SRDF is often written for a fuller model than the URDF at hand, and its pairs of
    links the URDF lacks can never touch anyway.
    """
    srdf = srdf_pairs(resolve_file(desc.urdf, desc.urdf.srdf, desc.source)) if desc.urdf.srdf else []
    return list(desc.allowed_collisions), srdf
