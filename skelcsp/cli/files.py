"""``skelcsp validate`` and ``skelcsp schema``: the input files themselves."""

from __future__ import annotations

import difflib
import json
from pathlib import Path

from skelcsp.schemas.errors import InputError, Diagnostic, printable

__all__ = ["register"]


def register(sub) -> None:
    """Add ``validate`` and ``schema`` to the ``skelcsp`` parser."""
    p = sub.add_parser("validate", help="validate YAML and plan files")
    p.add_argument("files", nargs="+")
    p.add_argument("--scene", help="scene to check skeletons against")
    p.add_argument("--domain", help="domain to check skeletons against")
    p.set_defaults(run=_validate)

    p = sub.add_parser("schema", help="write the JSON Schema of each file kind")
    p.add_argument("--out", default="schemas/json", help="folder to write to (default: schemas/json)")
    p.set_defaults(run=_schema)


#: The keys that say what a YAML file is, tried in this order.
_SIGNATURES = (("actions", "domain"), ("predicates", "catalogue"), ("robots", "scene"),
               ("urdf", "robot"), ("hands", "robot"))


def _kind_of(path: Path) -> str:
    """``domain``, ``catalogue``, ``scene``, ``robot`` or ``skeleton``: by the name's
    ending, then by the keys; a misspelt key (``robts``) still tells, and validating the
    file as that kind then names the key and its spelling."""
    if not path.name.endswith((".yaml", ".yml")):
        return "skeleton"
    from skelcsp.schemas.load import load_yaml

    data = load_yaml(path).data
    if isinstance(data, list) or (isinstance(data, dict) and "skeleton" in data):
        return "skeleton"
    if isinstance(data, dict):
        for key, kind in _SIGNATURES:
            if key in data:
                return kind
        keys = [k for k in data if isinstance(k, str)]
        for key, kind in _SIGNATURES + (("skeleton", "skeleton"),):
            if difflib.get_close_matches(key, keys, n=1, cutoff=0.75):
                return kind
    raise InputError([Diagnostic(
        str(path), 1, 1, "", "cannot tell what kind of file this is",
        "a domain has `actions`, a catalogue `predicates`, a scene `robots`, "
        "a skeleton is a list or has `skeleton`, a robot description has `urdf`")])


def _validate(args) -> int:
    from skelcsp.compiler import check_scene, compile_skeleton, load_catalogue, load_domain, load_robots
    from skelcsp.schemas import RobotDescription
    from skelcsp.schemas.load import load_scene

    problems = []
    for name in args.files:
        path = Path(name)
        try:
            kind = _kind_of(path)
            if kind == "domain":
                load_domain(path)
            elif kind == "catalogue":
                load_catalogue(path)
            elif kind == "scene":
                scene = load_scene(path)
                check_scene(scene, load_robots(scene))
            elif kind == "robot":
                RobotDescription.from_yaml(path)
            else:
                compile_skeleton(path, scene=args.scene, domain=args.domain)
            print(f"{printable(name)}: ok ({kind})")
        except InputError as exc:
            problems += exc.problems
    if problems:
        raise InputError(problems)
    return 0


def _schema(args) -> int:
    from skelcsp.schemas import RobotDescription, Scene
    from skelcsp.schemas.domain import Catalogue, Domain

    out = Path(args.out)
    skeleton = {
        "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "Skeleton",
        "description": "A task plan skeleton: ground actions in order.",
        "oneOf": [{"$ref": "#/$defs/steps"},
                  {"type": "object", "properties": {"skeleton": {"$ref": "#/$defs/steps"}},
                   "required": ["skeleton"], "additionalProperties": False}],
        "$defs": {"steps": {"type": "array", "minItems": 1, "items": {"oneOf": [
            {"type": "string", "description": "'(action arg ...)' or 'Action(arg, ...)'"},
            {"type": "object", "properties": {"action": {"type": "string"},
                                              "args": {"type": "array", "items": {"type": "string"}}},
             "required": ["action"], "additionalProperties": False}]}}},
    }
    from skelcsp.compiler import TRAJECTORY_SCHEMA

    schemas = {"domain": Domain.model_json_schema(), "catalogue": Catalogue.model_json_schema(),
               "scene": Scene.model_json_schema(), "robot": RobotDescription.model_json_schema(),
               "skeleton": skeleton, "trajectories": TRAJECTORY_SCHEMA}
    rendered = {k: json.dumps(v, indent=2) + "\n" for k, v in schemas.items()}
    out.mkdir(parents=True, exist_ok=True)
    for kind, text in rendered.items():
        (out / f"{kind}.schema.json").write_text(text, encoding="utf-8")
        print(out / f"{kind}.schema.json")
    return 0
