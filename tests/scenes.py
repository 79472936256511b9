"""Shipped scenes changed for a test, written to a temporary folder."""

from pathlib import Path

from skelcsp.schemas.load import builtin

NARROW = "object03: {shape: box, size: [0.05, 0.05, 0.12]"


def too_wide_to_grasp(tmp_path: Path, scene: str = "examples/table2-scene.yaml") -> Path:
    """The shipped ``scene`` with object03 a 12 cm cube: wider than the gripper opens
    (8 cm), so no grasp of it can be sampled."""
    text = builtin(scene).read_text()
    assert NARROW in text, f"{scene} no longer has the 5 cm object03 this helper widens"
    path = tmp_path / "scene.yaml"
    path.write_text(text.replace(NARROW, "object03: {shape: box, size: [0.12, 0.12, 0.12]"))
    return path
