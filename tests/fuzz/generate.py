"""Hostile inputs for every file kind and the command line, drawn from one ``random.Random``.

A :class:`Case` is a command line and the files it names. :func:`case` mutates one of
the shipped examples (a skeleton, plan text, scene, domain, catalogue, robot description,
PDDL domain or problem, saved result) the way a careless or hostile user would: a value
replaced by a number out of range or of the wrong type, a key dropped, misspelt or
bracketed, a list cut short, text cut, tokens spliced in, an alias bomb, deep nesting,
a file that is a FIFO or a device or a symbolic link loop; or it draws command-line
switches with bad values.

The tests in this folder draw the ``Random`` from hypothesis (``st.randoms``), so a
failure shrinks and replays; ``benchmarks/fuzz.py`` seeds one and draws ten thousand.
"""

from __future__ import annotations

import copy
import math
import os
import random
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from skelcsp.schemas.load import builtin, load_yaml

__all__ = ["Case", "KINDS", "case", "materialise"]

HERE = Path(__file__).parent
EXAMPLES = builtin("examples")


def _robot_files() -> list[Path]:
    from importlib.resources import files

    return sorted(Path(str(files("skelcsp.plugins.robots"))).glob("*.yaml"))


#: Valid files each kind starts from.
SEEDS: dict[str, list[Path]] = {
    "skeleton": [EXAMPLES / "table2.yaml", EXAMPLES / "p2.yaml"],
    "plan-text": [EXAMPLES / "table2.txt", EXAMPLES / "table2-pr2.txt"],
    "scene": [EXAMPLES / n for n in ("table2-scene.yaml", "table2-O2.yaml", "table2-O3.yaml",
                                      "table2-blocked.yaml", "table2-pr2.yaml", "table3-infeasible.yaml")],
    "domain": [builtin("pick-place.yaml")],
    "catalogue": [builtin("predicates.yaml")],
    "robot": _robot_files(),
    "pddl-domain": [builtin("pddl/pick-place.pddl")],
    "pddl-problem": [builtin("pddl/table2.pddl"), builtin("pddl/table3-blocked.pddl")],
    "result": [HERE / "data" / "table2-result.json"],
    "trajectories": [HERE / "data" / "table2-trajectories.json"],
    "jobs": [HERE / "data" / "jobs.jsonl"],
}
KINDS = tuple(SEEDS)
#: How often :func:`case` draws each kind, with "flags" (bad switches) and "faults" (paths
#: that are not plain files). Planning runs cost seconds each, so they are drawn less.
WEIGHTS = {"skeleton": 12, "plan-text": 8, "scene": 20, "domain": 12, "catalogue": 12, "robot": 10,
           "pddl-domain": 2, "pddl-problem": 2, "result": 6, "trajectories": 4, "jobs": 2, "flags": 8,
           "faults": 8}

# -- hostile values ------------------------------------------------------------------------


@dataclass(frozen=True)
class Raw:
    """A scalar written into YAML as is (an integer of thousands of digits, ``.nan``)."""

    text: str


NUMBERS = [math.nan, math.inf, -math.inf, 0, -0.0, -1, 1e-320, 1e-9, 1e308, -1e308, 10**6, 10**9,
           2**31, 2**31 - 1, 2**63, 100000, 0.5, 3.5, 7.0, -7.0, 1e-3, Raw("1" * 4400), Raw("0x1F"),
           Raw("1_000"), Raw(".NaN"), Raw("-.inf"), Raw("1e400"), Raw("0o17")]
STRINGS = ["", " ", "x" * 300, "table01", "Binit", "Hinit", "robot", "gripper", "object03", "a\nb",
           "\x1b[31mred", "key[0]", "[key]", "__init__", "close", "seed", "name", "reachable_base_pose",
           "valid_base_path", "graspable_hand_pose", "tuck", "é中", "D3", "box", "cylinder", "pose",
           "state", "path", "base_pose", "hand_pose", "object_pose", "robotAt(robot, x)",
           "not empty(hand)", "f(", "(a b)", "..", "~", "null", "2001-02-30"]
OTHERS = [None, True, False, [], {}, [1], [1, 2, 3, 4, 5], [[1, 2]], {"a": 1}, [math.nan, 0, 0]]
KEYS = ["x", "x[0]", "planes[0]", "a\x1b[31mb", "line\nfake: ok", "__init__", "", "0", "<<", "robts",
        "pose_ref", "skeleton", "actions", "predicates", "robots", "urdf", "hands", "k" * 200]

TOKENS = ["[", "]", "{", "}", ":", ": ", "- ", ",", "&a ", "*a", "!!python/object:os.system ",
          "!!binary ", "!!set ", "? ", "|", ">", "'", '"', "#", "\t", "\x00", "\x1b", "\r", "\ufeff",
          "\u2028", "é", "  ", "\n", "\n  ", "(", ")", ";", "?", "-", "=", ".nan", ".inf", "1e999",
          "9" * 50, "<<: *a", "%YAML 1.1\n---\n", "...\n", "---\n"]


def _alias_bomb(levels: int = 9) -> str:
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


#: Whole-file replacements: what the reader must refuse.
SPECIAL_TEXTS = {
    "recursive alias": "robots: &r [*r]\n",
    "recursive alias in a mapping": "robots: &r {a: *r}\n",
    "alias bomb": _alias_bomb(),
    "deep flow nesting": "robots: " + "[" * 700 + "]" * 700 + "\n",
    "very deep flow nesting": "robots: " + "[" * 100_000 + "]" * 100_000 + "\n",
    "deep block nesting": "".join("  " * i + f"k{i}:\n" for i in range(200)) + "  " * 200 + "v\n",
    "huge integer": "robots: {r: {plugin: mobile-panda, base: [" + "7" * 5000 + ", 0, 0]}}\n",
    "big file": "# " + "x" * (1 << 20) + "\n",
    "empty": "",
    "only a comment": "# nothing\n",
    "a list": "- 1\n- 2\n",
    "a scalar": "hello\n",
    "python tag": "robots: !!python/object/apply:os.system ['true']\n",
    "binary tag": "robots: !!binary aGVsbG8=\n",
    "set tag": "robots: !!set {a, b}\n",
    "timestamp": "robots: 2001-02-30\n",
    "complex key": "? [a, b]\n: 1\n",
    "merge key": "base: &b {plugin: mobile-panda}\nrobots: {r: {<<: *b}}\n",
    "control key": "robots: {r: {plugin: mobile-panda}}\n\"x\\e[31m\\nfake: ok\": 1\n",
    "bracket key": "robots: {r: {plugin: mobile-panda}}\nplanes[0]: {}\n",
    "nested bracket key": "robots: {r: {plugin: mobile-panda}}\nplanes: {\"table01[0]\": {}}\n",
    "not utf-8": b"robots: \xff\xfe\n",
    "nul bytes": "robots:\x00\x00\n",
    "many documents": "a: 1\n---\nb: 2\n",
}

#: Paths that are not plain files.
FAULTS = ("missing", "folder", "fifo", "device", "symlink loop", "long name", "empty name")

# -- the case ----------------------------------------------------------------------------


@dataclass
class Case:
    """A command line; ``{name}`` in an argument is the path of ``files[name]`` once
    materialised. A file is bytes or one of :data:`FAULTS`."""

    argv: list[str]
    files: dict[str, bytes | str] = field(default_factory=dict)
    label: str = ""
    #: --timeout given, seconds (the bound the command must keep), or None.
    timeout: float | None = None


def materialise(c: Case, folder: Path) -> list[str]:
    """Write ``c``'s files into ``folder``; the command line with their paths."""
    paths = {}
    for name, content in c.files.items():
        path = folder / name
        if content == "missing":
            pass
        elif content == "folder":
            path.mkdir(exist_ok=True)
        elif content == "fifo":
            if not path.exists():
                os.mkfifo(path)
        elif content == "device":
            path = Path("/dev/zero")
        elif content == "symlink loop":
            other = folder / (name + ".loop")
            for a, b in ((path, other), (other, path)):
                if not a.is_symlink():
                    a.symlink_to(b)
        elif content == "long name":
            path = folder / ("n" * 300 + ".yaml")
        elif content == "empty name":
            path = Path("")
        else:
            path.write_bytes(content)
        paths["{" + name + "}"] = "" if content == "empty name" else str(path)
    return [paths.get(a, a) for a in c.argv]


# -- mutations -------------------------------------------------------------------------------


def _hostile_value(rng: random.Random, old, strings: list[str]):
    if isinstance(old, (int, float)) and not isinstance(old, bool) and rng.random() < 0.5:
        return rng.choice([old * 1e6, -old, old + 0.5, old * 1e-9, old * 10**rng.randint(1, 12), old + 2 * math.pi])
    pool = rng.choice([NUMBERS, STRINGS, OTHERS, strings or STRINGS])
    return copy.deepcopy(rng.choice(pool))


def _paths(data, prefix=()) -> list[tuple]:
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _paths(v, prefix + (i,))
    return out


def _strings(data) -> list[str]:
    found = []
    if isinstance(data, dict):
        for k, v in data.items():
            found += [k] if isinstance(k, str) else []
            found += _strings(v)
    elif isinstance(data, list):
        for v in data:
            found += _strings(v)
    elif isinstance(data, str):
        found.append(data)
    return found


def _misspell(rng: random.Random, word: str) -> str:
    if len(word) < 2:
        return word + "x"
    i = rng.randrange(len(word) - 1)
    return rng.choice([word[:i] + word[i + 1:], word[:i] + word[i + 1] + word[i] + word[i + 2:],
                       word[:i] + rng.choice("aeiouxz") + word[i + 1:], word.upper(), word + "s"])


def _mutate_data(rng: random.Random, data):
    """One structural change of parsed YAML data, in place (a new root if it is the root)."""
    strings = _strings(data)
    path = rng.choice(_paths(data))
    parent = data
    for part in path[:-1]:
        parent = parent[part]
    target = parent[path[-1]] if path else data
    op = rng.choice(["value", "value", "value", "drop", "add-key", "rename", "shorten", "lengthen",
                     "swap", "type"])
    if not path:
        return _hostile_value(rng, data, strings) if op == "type" else data
    key = path[-1]
    if op == "value":
        parent[key] = _hostile_value(rng, target, strings)
    elif op == "drop":
        del parent[key]
    elif op == "add-key" and isinstance(target, dict):
        target[rng.choice(KEYS + [_misspell(rng, rng.choice(strings or ["k"]))])] = _hostile_value(rng, None, strings)
    elif op == "rename" and isinstance(parent, dict):
        parent[_misspell(rng, str(key)) if rng.random() < 0.7 else rng.choice(KEYS)] = parent.pop(key)
    elif op == "shorten" and isinstance(target, list) and target:
        del target[rng.randrange(len(target)):]
    elif op == "lengthen" and isinstance(target, list):
        target.extend(copy.deepcopy(rng.choice(target)) if target else 0 for _ in range(rng.choice([1, 2, 50])))
    elif op == "swap" and isinstance(parent, dict) and len(parent) > 1:
        other = rng.choice([k for k in parent if k != key])
        parent[key], parent[other] = parent[other], parent[key]
    elif op == "type":
        parent[key] = rng.choice(OTHERS + [str(target), [target], {"x": target}])
    return data


class _Dumper(yaml.SafeDumper):
    pass


# A Raw scalar is written plain, so the reader resolves it as it would in a user's file.
_Dumper.add_representer(Raw, lambda d, v: d.represent_scalar(d.resolve(yaml.ScalarNode, v.text, (True, False)),
                                                              v.text))


def _mutate_text(rng: random.Random, text: str) -> str:
    op = rng.choice(["insert", "insert", "delete", "duplicate-line", "drop-line", "truncate", "number",
                     "name", "case"])
    n = len(text)
    at = rng.randrange(n + 1)
    if op == "insert":
        token = rng.choice(TOKENS)
        return text[:at] + token * rng.choice([1, 1, 1, 3, 200]) + text[at:]
    if op == "delete":
        return text[:at] + text[at + rng.randint(1, 40):]
    lines = text.splitlines(keepends=True) or [""]
    i = rng.randrange(len(lines))
    if op == "duplicate-line":
        return "".join(lines[:i + 1] + [lines[i]] * rng.choice([1, 2, 300]) + lines[i + 1:])
    if op == "drop-line":
        return "".join(lines[:i] + lines[i + 1:])
    if op == "truncate":
        return text[:at]
    # Sorted: a set of strings iterates in a per-process order (hash randomisation).
    words = sorted({w for w in text.replace("(", " ").replace(")", " ").replace(",", " ").split() if w})
    if op == "number":
        digits = [w for w in words if w.replace(".", "", 1).replace("-", "", 1).isdigit()]
        if digits:
            old = rng.choice(digits)
            new = rng.choice(["nan", "inf", "-1", "1e308", "1e-320", "0", "9" * 400, "2147483648", "-0"])
            return text.replace(old, new, rng.choice([1, -1]))
        return text
    if op == "name" and len(words) > 1:
        old, new = rng.sample(words, 2)
        return text.replace(old, rng.choice([new, _misspell(rng, old)]), rng.choice([1, -1]))
    if op == "case" and words:
        old = rng.choice(words)
        return text.replace(old, old.swapcase())
    return text


def mutated(rng: random.Random, kind: str) -> bytes:
    """A mutant of one seed file of ``kind``: structural (YAML), textual or special."""
    seed = rng.choice(SEEDS[kind])
    text = seed.read_text(encoding="utf-8")
    roll = rng.random()
    if kind == "jobs":
        return _jobs(rng, text)
    if roll < 0.08 and kind not in ("pddl-domain", "pddl-problem", "plan-text", "result", "trajectories"):
        special = SPECIAL_TEXTS[rng.choice(sorted(SPECIAL_TEXTS))]
        return special if isinstance(special, bytes) else special.encode()
    if roll < 0.6 and seed.suffix in (".yaml", ".json"):
        # skelcsp's own reader: PyYAML's safe_load would make the key `on` True.
        data = load_yaml(seed).data if seed.suffix == ".yaml" else _json(text)
        for _ in range(rng.choice([1, 1, 1, 2, 3])):
            data = _mutate_data(rng, data)
        if seed.suffix == ".json":
            import json

            return json.dumps(data, default=str).encode()
        try:
            return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=rng.random() < 0.5,
                             default_flow_style=rng.choice([None, False, True])).encode()
        except yaml.YAMLError:
            return text.encode()
    for _ in range(rng.choice([1, 1, 2, 4])):
        text = _mutate_text(rng, text)
    return text.encode("utf-8", "surrogatepass")


def _jobs(rng: random.Random, text: str) -> bytes:
    """A jobs file of ``skelcsp batch``: the seed's lines with ``{examples}`` made absolute,
    one of them mutated as data, then maybe as text."""
    import json

    lines = [json.loads(line.replace("{examples}", str(EXAMPLES))) for line in text.splitlines() if line.strip()]
    i = rng.randrange(len(lines))
    lines[i] = _mutate_data(rng, lines[i])
    out = "\n".join(json.dumps(line, default=str) for line in lines) + "\n"
    return (_mutate_text(rng, out) if rng.random() < 0.3 else out).encode("utf-8", "surrogatepass")


def _json(text: str):
    import json

    return json.loads(text)


# -- command lines -----------------------------------------------------------------------

FLAG_VALUES = {
    "--timeout": ["nan", "-1", "0", "inf", "1e308", "abc", "", "0.001", "0.5", "2", "1e-300"],
    "--seed": ["-1", "x", "99999999999999999999999999", "1" * 5000, "0", "7"],
    "--preset": ["paper", "bogus", "lozano-perez", ""],
    "--ordering": ["random", "mrv", "nope"],
    "--propagation": ["ac", "fc", "none", "x"],
    "--backend": ["pybullet", "pybulet", "", "dart\n"],
    "--size": ["0x0", "99999x99999", "x", "64x48", "-5x5", "nanxnan", "1e9x1"],
    "--camera": ["nan,nan", "0,90", "1,2,3", "inf,0", "-70,45"],
    "--max-plans": ["0", "-1", "1000000000", "x", "1"],
    "--planner-timeout": ["nan", "-1", "0", "2"],
    "--jobs": ["0", "-3", "1000", "x"],
    "--seeds": ["", "x", "-1", "1,,2"],
    "--skeletons": ["P3", "", ","],
    "--figures": ["8", "x"],
}


def case(rng: random.Random, kind: str | None = None, *, solve: bool = True, command: str | None = None) -> Case:
    """One hostile case. ``kind`` picks the mutated file's kind (default: any, or a
    command line of bad switches); ``solve=False`` keeps to commands that do not start a
    backend or a planner (validate, compile); ``command`` (validate, compile or check)
    fixes the command for a skeleton, plan text, scene, domain or catalogue."""
    kind = kind or rng.choices(list(WEIGHTS), weights=list(WEIGHTS.values()))[0]
    timeout = rng.choice([1.0, 2.0])
    solving = command == "check" or (command is None and solve and rng.random() < 0.35)
    check = ["check", "--timeout", str(timeout)] if solving else [command or rng.choice(["validate", "compile"])]
    if kind == "flags":
        return _flags(rng, solve)
    if kind == "faults":
        fault = rng.choice(FAULTS)
        commands = ["validate {f.yaml}", "compile --scene {f.yaml}", "compile --domain {f.yaml}", "compile {f.yaml}"]
        if solve:
            commands += ["check {f.yaml} --timeout 1", "render --result {f.yaml} --out {out.png}",
                         "robot-check {f.yaml}", "plan {f.yaml} {f.yaml}"]
        where = rng.choice(commands)
        return Case(where.split(), {"f.yaml": fault, "out.png": b""}, f"fault {fault}: {where.split()[0]}",
                    1.0 if "--timeout" in where else None)
    content = mutated(rng, kind)
    label = f"{kind}: {check[0]}"
    given = timeout if solving else None
    if kind in ("skeleton", "plan-text"):
        name = "skeleton.yaml" if kind == "skeleton" else "plan.txt"
        return Case(check + ["{" + name + "}"], {name: content}, label, given)
    if kind == "scene":
        argv = ["validate", "{scene.yaml}"] if check[0] == "validate" else check + ["--scene", "{scene.yaml}"]
        return Case(argv, {"scene.yaml": content}, label, given)
    if kind == "domain":
        argv = ["validate", "{domain.yaml}"] if check[0] == "validate" else check + ["--domain", "{domain.yaml}"]
        return Case(argv, {"domain.yaml": content, "predicates.yaml": builtin("predicates.yaml").read_bytes()},
                    label, given)
    if kind == "catalogue":
        domain = builtin("pick-place.yaml").read_text(encoding="utf-8")
        domain = domain.replace("catalogue: predicates.yaml", "catalogue: catalogue.yaml")
        if "catalogue: catalogue.yaml" not in domain:
            domain = "catalogue: catalogue.yaml\n" + domain
        argv = ["validate", "{domain.yaml}"] if check[0] == "validate" else check + ["--domain", "{domain.yaml}"]
        return Case(argv, {"catalogue.yaml": content, "domain.yaml": domain.encode()}, label, given)
    if kind == "robot":
        if solve and rng.random() < 0.3:
            return Case(["robot-check", "{robot.yaml}", "--backend", "pybullet"], {"robot.yaml": content},
                        "robot: robot-check")
        return Case(["validate", "{robot.yaml}"], {"robot.yaml": content}, "robot: validate")
    if kind in ("pddl-domain", "pddl-problem"):
        if not solve:   # nothing to check without the planner
            return case(rng, "plan-text", solve=False)
        files = {"domain.pddl": builtin("pddl/pick-place.pddl").read_bytes(),
                 "problem.pddl": builtin("pddl/table2.pddl").read_bytes()}
        files["domain.pddl" if kind == "pddl-domain" else "problem.pddl"] = content
        mapping = builtin("pddl/pick-place.mapping.yaml").read_text(encoding="utf-8")
        files["mapping.yaml"] = mapping.replace("domain: ../pick-place.yaml",
                                                f"domain: {builtin('pick-place.yaml')}").encode()
        return Case(["plan", "{domain.pddl}", "{problem.pddl}", "--mapping", "{mapping.yaml}", "--max-plans",
                     "1", "--planner-timeout", "5", "--timeout", "2"], files, kind + ": plan")
    if kind == "trajectories":
        if not solve:
            return case(rng, "scene", solve=False)
        return Case(["verify", "{plan.json}", "--replay", "--against", "pybullet", "--timeout", "5"],
                    {"plan.json": content}, "trajectories: verify --replay", 5.0)
    if kind == "jobs":
        if not solve:
            return case(rng, "skeleton", solve=False)
        return Case(["batch", "{jobs.jsonl}", "--out", "{out.jsonl}", "--workers", "1", "--grace", "5"],
                    {"jobs.jsonl": content}, "jobs: batch")
    if kind == "result":
        if not solve:
            return case(rng, "scene", solve=False)
        return Case(["render", "--result", "{result.json}", "--out", "{out.png}", "--size", "64x48"],
                    {"result.json": content, "out.png": b""}, "result: render")
    raise ValueError(f"unknown kind {kind!r}")


def _flags(rng: random.Random, solve: bool) -> Case:
    command = rng.choice(["check", "compile", "validate", "render", "plan", "bench", "verify"] if solve
                         else ["compile", "validate"])
    argv = [command]
    flags = rng.sample(sorted(FLAG_VALUES), rng.randint(1, 3))
    for flag in flags:
        argv += [flag, rng.choice(FLAG_VALUES[flag])]
    if command == "validate":
        argv.append(str(EXAMPLES / "table2.yaml"))
    if command == "plan":
        argv[1:1] = [str(builtin("pddl/pick-place.pddl")), str(builtin("pddl/table2.pddl"))]
    timeout = None
    if "--timeout" in argv:
        try:
            value = float(argv[argv.index("--timeout") + 1])
            timeout = value if 0 < value < 100 else None
        except ValueError:
            pass
    if command in ("check", "verify", "render", "bench", "plan") and timeout is None:
        argv += ["--timeout", "2"]
        timeout = 2.0
    if command not in ("check", "verify", "render"):
        timeout = None   # plan's --timeout is per motion check, bench's per run
    if command == "render":
        argv += ["--out", "{out.png}"]
    if command == "bench":
        argv += ["--skeletons", "P9"]   # bad switches only: never a whole grid
    return Case(argv, {"out.png": b""}, "flags: " + " ".join(argv[:1] + flags), timeout)
