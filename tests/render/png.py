"""Read back the pictures skelcsp writes."""

import numpy as np
from PIL import Image


def read_png(path) -> np.ndarray:
    """An (h, w, 3) uint8 array of a PNG; fails on anything else."""
    with Image.open(path) as image:
        assert image.format == "PNG", f"not a PNG: {image.format}"
        assert image.mode == "RGB", f"expected an RGB picture, got {image.mode}"
        return np.asarray(image).copy()


def read_gif(path) -> list[np.ndarray]:
    """Every frame of a GIF, as (h, w, 3) uint8 arrays, and the GIF's frame durations (ms)."""
    frames, durations = [], []
    with Image.open(path) as image:
        assert image.format == "GIF", f"not a GIF: {image.format}"
        for i in range(image.n_frames):
            image.seek(i)
            frames.append(np.asarray(image.convert("RGB")).copy())
            durations.append(image.info.get("duration"))
    return frames, durations


def difference(a: np.ndarray, b: np.ndarray) -> float:
    """Share of pixels that differ noticeably."""
    return float((np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 24).mean())
