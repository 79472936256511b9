"""Pictures drawn with PyBullet's TinyRenderer: scenes, solutions, domains.

:class:`Studio` owns a DIRECT client built by :class:`PyBulletSimulator` (the very scene
the checks see: tables from boxes, objects, obstacles, the robot from its description),
colours it, adds a floor, frames a camera on what is drawn, and takes pictures of
:class:`State` s. Arm configurations come from a :class:`PyBulletBackend` of the same
scene and seed (:meth:`Studio.ik`), so an arm is drawn in the configuration the check
used, not in a fresh IK solution.

TinyRenderer draws no transparency (an ``rgbaColor`` alpha is ignored) and no debug
text, so ghosts and labels are drawn here: a ghost is the robot rendered in another state
on its own, its pixels (segmentation mask) blended over the base picture where its depth
is nearer; shapes are numpy on the picture, text is Pillow's (DejaVu Sans when the
system has it, for the Greek letters of candidate names; else Pillow's own font), and
Pillow writes the PNGs and GIFs.
"""

from __future__ import annotations

import functools
import math
import os
import secrets
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from skelcsp.backends.pybullet._sim import PyBulletSimulator
from skelcsp.backends.scene_model import PARKED_BELOW
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Scene

__all__ = ["Studio", "State", "Canvas", "Camera", "write_png", "write_gif", "PALETTE"]

#: Colours (RGB 0-255) of things drawn over scenes: ghosts and markers cycle through
#: ``ghosts``; domain views use kept / removed / rejected / chosen.
PALETTE = {
    "ghosts": [(31, 119, 230), (240, 120, 20), (150, 60, 200), (20, 160, 140), (200, 40, 120), (110, 110, 20)],
    "kept": (40, 170, 60),
    "removed": (220, 40, 40),
    "rejected": (245, 140, 20),
    "chosen": (31, 119, 230),
    "initial": (90, 90, 90),
    "text": (20, 20, 20),
}

_TABLE = (0.62, 0.45, 0.28, 1.0)
_OBSTACLE = (0.45, 0.48, 0.55, 1.0)
_OBJECTS = [(0.85, 0.2, 0.2, 1.0), (0.95, 0.75, 0.1, 1.0), (0.2, 0.65, 0.3, 1.0), (0.55, 0.3, 0.75, 1.0),
            (0.1, 0.6, 0.8, 1.0), (0.9, 0.45, 0.1, 1.0)]
_BASE_BOX = (0.32, 0.34, 0.38, 1.0)
_FLOOR = (219, 219, 212)
_GRID = (196, 196, 188)
_SKY = (236, 239, 243)
_GRID_STEP = 0.5  # metres between floor grid lines


# -- files ----------------------------------------------------------------------------------
def _atomic(path: str | os.PathLike, write) -> Path:
    """Call ``write(tmp)`` on a temporary file in the target folder, then rename it over
    ``path``: a reader never sees half a picture, and a failed write leaves nothing."""
    path = Path(path)
    # Opened by hand rather than with tempfile.mkstemp: mkstemp makes the file 0600,
    # and a picture should get the usual permissions (0666 less the umask).
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def _image(rgb: np.ndarray):
    from PIL import Image

    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"expected an (h, w, 3) RGB image, got shape {rgb.shape}")
    return Image.fromarray(rgb, "RGB")


def write_png(path: str | os.PathLike, rgb: np.ndarray) -> Path:
    """Write an (h, w, 3) uint8 image as a PNG, atomically."""
    image = _image(rgb)
    return _atomic(path, lambda f: image.save(f, format="PNG"))


def write_gif(path: str | os.PathLike, frames: Sequence[np.ndarray], durations: Sequence[float]) -> Path:
    """Write (h, w, 3) uint8 frames as a looping GIF animation, atomically; frame ``i``
    shows for ``durations[i]`` seconds (GIF counts in hundredths, at least 2)."""
    if not frames:
        raise ValueError("an animation needs at least one frame")
    from PIL import Image

    # One palette for every frame, so that colours do not flicker from frame to frame,
    # made from a strip of frames spread over the animation (what moves, and the
    # traces drawn as it goes, are in the later ones).
    picks = sorted({round(i * (len(frames) - 1) / 7) for i in range(8)})
    strip = _image(np.concatenate([frames[i] for i in picks], axis=0))
    palette = strip.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    images = [_image(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    ms = [max(20, int(round(d * 100)) * 10) for d in durations]
    return _atomic(path, lambda f: images[0].save(f, format="GIF", save_all=True, append_images=images[1:],
                                                  duration=ms, loop=0, disposal=1))


# -- text ----------------------------------------------------------------------------------
_FONT_PX = 10  # font size at scale 1, pixels


@functools.lru_cache(maxsize=None)
def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.truetype("DejaVuSans.ttf", size)
    except OSError:
        return ImageFont.load_default(size=size)


# -- canvas ----------------------------------------------------------------------------------
class Canvas:
    """An RGB picture with the few 2-D drawing primitives labels need."""

    def __init__(self, rgb: np.ndarray, scale: int = 1):
        self.rgb = np.array(rgb, dtype=np.uint8)
        self.h, self.w = self.rgb.shape[:2]
        self.scale = max(1, int(scale))
        self._boxes: list[tuple[int, int, int, int]] = []   # placed labels, for layout

    # sizes
    @property
    def font(self):
        """The Pillow font text is drawn in, sized for the scale."""
        return _font(_FONT_PX * self.scale)

    def text_size(self, text: str) -> tuple[int, int]:
        """Width and height of ``text`` as :meth:`text` draws it."""
        ascent, descent = self.font.getmetrics()
        return (int(math.ceil(self.font.getlength(text))), ascent + descent)

    def _blend(self, ys, xs, colour, alpha: float) -> None:
        ok = (ys >= 0) & (ys < self.h) & (xs >= 0) & (xs < self.w)
        ys, xs = ys[ok], xs[ok]
        if alpha >= 1.0:
            self.rgb[ys, xs] = colour
        else:
            cur = self.rgb[ys, xs].astype(float)
            self.rgb[ys, xs] = np.clip(cur * (1 - alpha) + np.asarray(colour, float) * alpha, 0, 255).astype(np.uint8)

    def rect(self, x0: int, y0: int, x1: int, y1: int, colour, alpha: float = 1.0) -> None:
        """Fill the rectangle [x0, x1) x [y0, y1)."""
        x0, x1 = max(0, int(x0)), min(self.w, int(x1))
        y0, y1 = max(0, int(y0)), min(self.h, int(y1))
        if x0 >= x1 or y0 >= y1:
            return
        ys, xs = np.mgrid[y0:y1, x0:x1]
        self._blend(ys.ravel(), xs.ravel(), colour, alpha)

    def frame(self, x0: int, y0: int, x1: int, y1: int, colour) -> None:
        """Outline the rectangle [x0, x1) x [y0, y1) one pixel wide."""
        self.rect(x0, y0, x1, y0 + 1, colour)
        self.rect(x0, y1 - 1, x1, y1, colour)
        self.rect(x0, y0, x0 + 1, y1, colour)
        self.rect(x1 - 1, y0, x1, y1, colour)

    def line(self, a, b, colour, width: int = 1, alpha: float = 1.0) -> None:
        """A straight segment from pixel ``a`` to pixel ``b``."""
        (x0, y0), (x1, y1) = a, b
        n = int(max(abs(x1 - x0), abs(y1 - y0))) + 1
        xs = np.round(np.linspace(x0, x1, n)).astype(int)
        ys = np.round(np.linspace(y0, y1, n)).astype(int)
        if width > 1:
            off = np.arange(width) - width // 2
            xs = (xs[:, None] + off[None, :]).ravel()
            ys = np.repeat(ys, width)
            ys2 = (np.round(np.linspace(y0, y1, n)).astype(int)[:, None] + off[None, :]).ravel()
            xs2 = np.repeat(np.round(np.linspace(x0, x1, n)).astype(int), width)
            xs, ys = np.concatenate([xs, xs2]), np.concatenate([ys, ys2])
        pts = np.unique(np.stack([ys, xs], 1), axis=0)
        self._blend(pts[:, 0], pts[:, 1], colour, alpha)

    def polyline(self, points, colour, width: int = 1, alpha: float = 1.0, scene_depth=None) -> None:
        """Straight segments through ``points`` in order, blended once (where segments
        meet, the ink is not laid twice). Points are pixels (u, v), or (u, v, depth) with
        ``scene_depth`` the picture's camera depths: then what lies behind the scene's
        surfaces is hidden."""
        if len(points) < 2:
            return
        pts = np.asarray(points, float)
        layer = np.zeros((self.h, self.w), bool)
        for a, b in zip(pts, pts[1:]):
            n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) + 1
            if n > 4 * (self.w + self.h):   # a point far off the picture: skip the segment
                continue
            f = np.linspace(0.0, 1.0, n)
            xs = np.round(a[0] + (b[0] - a[0]) * f).astype(int)
            ys = np.round(a[1] + (b[1] - a[1]) * f).astype(int)
            zs = a[2] + (b[2] - a[2]) * f if scene_depth is not None else None
            for dx in range(-(width // 2), width - width // 2):
                for dy in range(-(width // 2), width - width // 2):
                    x, y = xs + dx, ys + dy
                    ok = (x >= 0) & (x < self.w) & (y >= 0) & (y < self.h)
                    if zs is not None:
                        ok[ok] &= zs[ok] <= scene_depth[y[ok], x[ok]] * 1.002 + 0.005
                    layer[y[ok], x[ok]] = True
        ys, xs = np.nonzero(layer)
        self._blend(ys, xs, colour, alpha)

    def disc(self, centre, radius: float, colour, alpha: float = 1.0) -> None:
        """A filled circle."""
        cx, cy = centre
        r = int(math.ceil(radius))
        ys, xs = np.mgrid[int(cy) - r:int(cy) + r + 1, int(cx) - r:int(cx) + r + 1]
        inside = (xs - cx) ** 2 + (ys - cy) ** 2 <= radius * radius
        self._blend(ys[inside], xs[inside], colour, alpha)

    def text(self, x: int, y: int, text: str, colour=PALETTE["text"]) -> None:
        """Draw ``text`` with its top-left corner at (x, y)."""
        from PIL import Image, ImageDraw

        tw, th = self.text_size(text)
        x0, y0 = max(0, int(x)), max(0, int(y))
        x1, y1 = min(self.w, int(x) + tw + 1), min(self.h, int(y) + th + 1)
        if x0 >= x1 or y0 >= y1:
            return
        # Only the patch under the text goes through Pillow.
        patch = Image.fromarray(np.ascontiguousarray(self.rgb[y0:y1, x0:x1]), "RGB")
        ImageDraw.Draw(patch).text((int(x) - x0, int(y) - y0), text, fill=tuple(int(c) for c in colour),
                                   font=self.font)
        self.rgb[y0:y1, x0:x1] = np.asarray(patch)

    def tag(self, x: int, y: int, text: str, colour, border=None) -> tuple[int, int, int, int]:
        """Text on a light box with a coloured border; returns the box."""
        tw, th = self.text_size(text)
        pad = 2 * self.scale
        box = (int(x), int(y), int(x) + tw + 2 * pad, int(y) + th + 2 * pad)
        self.rect(*box, (255, 255, 255), 0.82)
        self.frame(*box, border or colour)
        self.text(box[0] + pad, box[1] + pad, text, colour)
        return box

    # layout
    def label(self, anchor, text: str, colour, dot: bool = True) -> tuple[int, int, int, int] | None:
        """A tag near the pixel ``anchor``, moved out of the way of earlier labels (with a
        leader line when it had to move); None when the anchor is off the picture."""
        ax, ay = anchor
        if not (0 <= ax < self.w and 0 <= ay < self.h):
            return None
        tw, th = self.text_size(text)
        pad = 2 * self.scale
        bw, bh = tw + 2 * pad, th + 2 * pad
        gap = 4 * self.scale
        best = None
        # Candidate spots on rings of growing radius around the anchor, up-right first;
        # the box grows away from the anchor. The first free spot wins, so labels stay as
        # near their points as they can.
        for radius in (0, 8, 16, 26, 38, 52, 70, 92):
            for k in range(1 if radius == 0 else 12):
                ang = math.pi / 4 + 2 * math.pi * k / 12
                dx = (gap + radius * self.scale) * math.cos(ang)
                dy = -(gap + radius * self.scale) * math.sin(ang)
                x0 = ax + dx if math.cos(ang) >= -1e-9 else ax + dx - bw
                y0 = ay + dy - bh if math.sin(ang) >= -1e-9 else ay + dy
                x0 = int(min(max(x0, 0), self.w - bw))
                y0 = int(min(max(y0, 0), self.h - bh))
                box = (x0, y0, x0 + bw, y0 + bh)
                if not any(_overlap(box, b) for b in self._boxes):
                    best = box
                    break
            if best is not None:
                break
        if best is None:  # everything is taken: stack at the anchor rather than vanish
            x0 = min(max(int(ax) + gap, 0), self.w - bw)
            y0 = min(max(int(ay) - bh, 0), self.h - bh)
            best = (x0, y0, x0 + bw, y0 + bh)
        cx = min(max(ax, best[0]), best[2] - 1)
        cy = min(max(ay, best[1]), best[3] - 1)
        if math.hypot(cx - ax, cy - ay) > gap + 2:
            self.line((ax, ay), (cx, cy), colour)
        if dot:
            self.disc((ax, ay), 2.5 * self.scale, colour)
        self.tag(best[0], best[1], text, colour)
        self._boxes.append(best)
        return best

    def key(self, entries: Sequence[tuple[str, tuple[int, int, int]]], corner: str = "bottom-left") -> None:
        """A legend panel: a colour swatch and a line of text per entry."""
        if not entries:
            return
        s = self.scale
        th = self.text_size("Hg")[1]
        line_h = th + 2 * s
        width = max(self.text_size(t)[0] for t, _ in entries) + 20 * s
        height = line_h * len(entries) + 6 * s
        x0 = 6 * s if "left" in corner else self.w - width - 6 * s
        y0 = self.h - height - 6 * s if "bottom" in corner else 6 * s
        box = (x0, y0, x0 + width, y0 + height)
        self.rect(*box, (255, 255, 255), 0.85)
        self.frame(*box, (120, 120, 120))
        for i, (text, colour) in enumerate(entries):
            y = y0 + 3 * s + i * line_h
            top = y + (th - 8 * s) // 2
            self.rect(x0 + 4 * s, top, x0 + 12 * s, top + 8 * s, colour)
            self.text(x0 + 16 * s, y, text)
        self._boxes.append(box)

    def caption(self, text: str) -> None:
        """A line of text along the top edge."""
        s = self.scale
        tw, th = self.text_size(text)
        if tw > self.w - 12 * s:
            while len(text) > 4 and self.text_size(text + "...")[0] > self.w - 12 * s:
                text = text[:-1]
            text += "..."
            tw, th = self.text_size(text)
        box = (0, 0, min(self.w, tw + 12 * s), th + 8 * s)
        self.rect(*box, (255, 255, 255), 0.85)
        self.text(6 * s, 4 * s, text)
        self._boxes.append(box)


def _overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


# -- camera ----------------------------------------------------------------------------------
@dataclass
class Camera:
    """A perspective camera looking at ``target`` from ``distance`` along the direction
    given by ``azimuth`` (degrees around world z from +x) and ``elevation`` (degrees up)."""

    width: int
    height: int
    target: np.ndarray
    distance: float
    azimuth: float = -70.0
    elevation: float = 45.0
    fov: float = 40.0   # vertical, degrees

    def axes(self):
        az, el = math.radians(self.azimuth), math.radians(self.elevation)
        back = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        forward = -back
        right = np.cross(forward, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        return forward, right, up

    @property
    def eye(self) -> np.ndarray:
        forward, _, _ = self.axes()
        return self.target - forward * self.distance

    @property
    def clip(self) -> tuple[float, float]:
        """Near and far clipping distances."""
        return max(0.02, self.distance * 0.02), self.distance * 4 + 10.0

    def matrices(self, pb) -> tuple[list, list]:
        _, _, up = self.axes()
        view = pb.computeViewMatrix(self.eye.tolist(), self.target.tolist(), up.tolist())
        near, far = self.clip
        proj = pb.computeProjectionMatrixFOV(self.fov, self.width / self.height, near, far)
        return view, proj

    def distances(self, depth: np.ndarray) -> np.ndarray:
        """A picture's depth buffer (0..1, as the renderer writes it) as camera depths,
        the units of :meth:`project`'s third column."""
        near, far = self.clip
        return far * near / (far - (far - near) * depth.astype(float))

    def project(self, points) -> np.ndarray:
        """Pixel coordinates (u, v) and camera depth of world points, shape (n, 3)."""
        pts = np.atleast_2d(np.asarray(points, float))
        forward, right, up = self.axes()
        rel = pts - self.eye
        z = rel @ forward
        tan_v = math.tan(math.radians(self.fov) / 2)
        tan_h = tan_v * self.width / self.height
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (rel @ right) / (z * tan_h)
            y = (rel @ up) / (z * tan_v)
        u = (x + 1) / 2 * self.width
        v = (1 - y) / 2 * self.height
        return np.stack([u, v, z], axis=1)

    @classmethod
    def framing(cls, points, width: int, height: int, azimuth: float = -70.0, elevation: float = 45.0,
                fov: float = 40.0, margin: float = 0.9) -> "Camera":
        """The camera that shows every point, centred, filling ``margin`` of the picture."""
        pts = np.atleast_2d(np.asarray(points, float))
        cam = cls(width, height, pts.mean(axis=0), 1.0, azimuth, elevation, fov)
        forward, right, up = cam.axes()
        tan_v = math.tan(math.radians(fov) / 2) * margin
        tan_h = tan_v * width / height
        # Distance so every point fits, then shift the target by the centre of the
        # projected extent; a few rounds converge (perspective couples the two).
        for _ in range(4):
            q = pts - cam.target
            x, y, f = q @ right, q @ up, q @ forward
            cam.distance = float(max(np.max(np.abs(x) / tan_h - f), np.max(np.abs(y) / tan_v - f), 0.5))
            z = f + cam.distance
            xn, yn = x / (z * tan_h), y / (z * tan_v)
            mx, my = (xn.max() + xn.min()) / 2, (yn.max() + yn.min()) / 2
            cam.target = cam.target + right * mx * cam.distance * tan_h + up * my * cam.distance * tan_v
        q = pts - cam.target
        x, y, f = q @ right, q @ up, q @ forward
        cam.distance = float(max(np.max(np.abs(x) / tan_h - f), np.max(np.abs(y) / tan_v - f), 0.5))
        return cam


# -- studio ----------------------------------------------------------------------------------
@dataclass
class State:
    """Everything a picture shows that can move: base and arm of each robot, where each
    object is (None: absent), and which objects ride in which hand."""

    bases: dict[str, Pose] = field(default_factory=dict)                  # robot -> base
    arms: dict[tuple[str, str], tuple] = field(default_factory=dict)       # (robot, hand) -> q
    objects: dict[str, Pose | None] = field(default_factory=dict)         # resting objects
    held: list[tuple[str, str, str, Pose]] = field(default_factory=list)  # robot, hand, obj, grasp


@dataclass
class Snapshot:
    rgb: np.ndarray
    depth: np.ndarray
    seg: np.ndarray


class Studio:
    """A scene in a PyBullet client, coloured, on a floor, ready to be photographed.

    ``Studio(scene, robots, seed=0)``; :meth:`ik` for the checks' arm configurations,
    :meth:`show` to put a :class:`State` in place, :meth:`bounds` of what is shown,
    :meth:`frame` a camera, :meth:`snap` a picture, :meth:`ghost` to blend another state
    over it. Close it (or use it as a context manager) to free both clients.
    """

    def __init__(self, scene: Scene, robots: dict[str, RobotDescription], seed: int = 0):
        self.scene = scene
        self.robots = robots
        self.seed = int(seed)
        self.sim = PyBulletSimulator(visual=True)
        self.sim.load(scene, robots)
        self.pb = self.sim.pybullet
        self.cid = self.sim.client
        self.uids: dict[str, int] = self.sim.body_uids()
        self.robot_uids: dict[str, list[int]] = {r: self.sim.robot_uids(r) for r in scene.robots}
        self._backend = None
        self._markers: list[int] = []
        self._marker_points: list[np.ndarray] = []
        self.camera: Camera | None = None
        self._colour()
        self.show(self.initial_state())

    # -- lifecycle -------------------------------------------------------------------------
    def close(self) -> None:
        """Free the drawing client and the IK backend. Idempotent."""
        self.sim.close()
        if self._backend is not None:
            self._backend.close()
            self._backend = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- looks -----------------------------------------------------------------------------
    def _paint(self, uid: int, rgba, links: Iterable[int] | None = None) -> None:
        pb = self.pb
        if links is None:
            links = range(-1, pb.getNumJoints(uid, physicsClientId=self.cid))
        for link in links:
            pb.changeVisualShape(uid, link, rgbaColor=list(rgba), physicsClientId=self.cid)

    def colour_of(self, name: str) -> tuple[float, float, float, float]:
        """The RGBA (0-1) a scene body is drawn in."""
        if name in self.scene.planes:
            return _TABLE
        body = self.scene.objects.get(name) or self.scene.obstacles.get(name)
        if body is not None and body.color is not None:
            return tuple(body.color)
        if name in self.scene.objects:
            return _OBJECTS[list(self.scene.objects).index(name) % len(_OBJECTS)]
        return _OBSTACLE

    def _colour(self) -> None:
        for name, uid in self.uids.items():
            self._paint(uid, self.colour_of(name))
        for r in self.scene.robots:
            box = self.sim.base_box_uid(r)
            if box is not None:
                self._paint(box, _BASE_BOX)

    # -- state -----------------------------------------------------------------------------
    def initial_state(self) -> State:
        """Robots at their scene poses with arms tucked, objects where the scene puts them."""
        st = State()
        for r, rs in self.scene.robots.items():
            st.bases[r] = Pose.from_xy_yaw(*rs.base)
            for hand, h in self.robots[r].hands.items():
                st.arms[(r, hand)] = tuple(h.tuck)
        for name, body in self.scene.objects.items():
            st.objects[name] = Pose.from_xy_yaw(*self.scene.body_center(name)[:2], body.yaw,
                                                z=self.scene.body_center(name)[2])
        return st

    def tuck(self, robot: str, hand: str) -> tuple:
        """The tuck configuration of a hand's arm."""
        return tuple(self.robots[robot].hands[hand].tuck)

    def ik(self, robot: str, hand: str, base: Pose, hand_pose: Pose | str):
        """The arm configuration the checks use for ``hand_pose`` at ``base`` (the
        backend's memoized, seeded IK), the tuck for :data:`TUCK`, or None."""
        if isinstance(hand_pose, str):
            return self.tuck(robot, hand)
        if self._backend is None:
            # Imported here: the backend pulls in OMPL, which a plain scene picture
            # does not need.
            from skelcsp.backends.pybullet import PyBulletBackend

            self._backend = PyBulletBackend(self.scene, self.robots, seed=self.seed)
        return self._backend.arm_ik(robot, hand, base, hand_pose)

    def show(self, state: State) -> None:
        """Put every body where ``state`` says (robots it does not name stay put)."""
        sim = self.sim
        for r, base in state.bases.items():
            sim.set_base(r, base)
        for (r, hand), q in state.arms.items():
            sim.set_arm(r, hand, q)
        # TinyRenderer draws links where the last forward kinematics left them, and
        # resetJointState does not run it: run it for every robot link now.
        pb = self.pb
        for r in state.bases.keys() | {r for r, _ in state.arms}:
            for uid in self.robot_uids[r]:
                links = list(range(pb.getNumJoints(uid, physicsClientId=self.cid)))
                if links:
                    pb.getLinkStates(uid, links, computeForwardKinematics=True, physicsClientId=self.cid)
        held = {obj for _, _, obj, _ in state.held}
        for name in self.scene.objects:
            if name not in held:
                sim.set_object_pose(name, state.objects.get(name))
        for r, hand, obj, grasp in state.held:
            sim.set_object_pose(obj, sim.end_effector(r, hand) * grasp.inverse())

    def object_pose(self, name: str) -> Pose:
        """Where an object is now (after :meth:`show`)."""
        return self.sim.object_pose(name)

    def label_point(self, name: str) -> tuple[float, float, float] | None:
        """Where the name tag of a scene body or a robot goes: the middle of the top of
        its (root link's) box, the base box for a robot that has one; None when the body
        is parked out of the picture."""
        if name in self.uids:
            uid = self.uids[name]
        else:
            uid = self.sim.base_box_uid(name)
            uid = self.robot_uids[name][0] if uid is None else uid
        lo, hi = self.pb.getAABB(uid, -1, physicsClientId=self.cid)
        if hi[2] < PARKED_BELOW:
            return None
        return ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2])

    def end_effector(self, robot: str, hand: str) -> Pose:
        """Where a hand is now (after :meth:`show`)."""
        return self.sim.end_effector(robot, hand)

    def hand_at(self, robot: str, hand: str, base: Pose, q) -> Pose:
        """Forward kinematics: where the hand is with the base at ``base`` and its arm at
        ``q``. Moves the robot: :meth:`show` a state afterwards."""
        self.sim.set_base(robot, base)
        self.sim.set_arm(robot, hand, q)
        return self.sim.end_effector(robot, hand)

    def bounds(self) -> np.ndarray:
        """Corners of the axis-aligned boxes of every body shown now, and of the markers."""
        pb, cid = self.pb, self.cid
        pts = []
        uids = list(self.uids.values()) + [u for us in self.robot_uids.values() for u in us]
        for uid in uids:
            for link in range(-1, pb.getNumJoints(uid, physicsClientId=cid)):
                lo, hi = pb.getAABB(uid, link, physicsClientId=cid)
                if hi[2] < PARKED_BELOW:
                    continue
                for c in range(8):
                    pts.append([(hi if c & 1 << k else lo)[k] for k in range(3)])
        pts += self._marker_points
        return np.asarray(pts, float)

    def robot_mask(self, seg: np.ndarray, robot: str, extra: Sequence[str] = ()) -> np.ndarray:
        """Pixels of a picture's segmentation that show ``robot`` (or the named objects)."""
        ids = list(self.robot_uids[robot]) + [self.uids[o] for o in extra]
        return np.isin(seg, ids)

    def object_mask(self, seg: np.ndarray, names: Sequence[str]) -> np.ndarray:
        """Pixels that show the named scene bodies."""
        return np.isin(seg, [self.uids[n] for n in names])

    # -- markers ---------------------------------------------------------------------------
    def _marker(self, shapes: list[tuple], pose: Pose, colour) -> int:
        """A visual-only body of boxes/cylinders/spheres (kind, size, local xyz, local
        quat) in ``colour`` (RGB 0-255) at ``pose``."""
        pb, cid = self.pb, self.cid
        kinds = {"box": pb.GEOM_BOX, "cylinder": pb.GEOM_CYLINDER, "sphere": pb.GEOM_SPHERE}
        rgba = [c / 255 for c in colour] + [1.0]
        types, halves, radii, lengths, pos, orn = [], [], [], [], [], []
        for kind, size, xyz, quat in shapes:
            types.append(kinds[kind])
            halves.append([s / 2 for s in size] if kind == "box" else [0.01, 0.01, 0.01])
            radii.append(size[0] if kind != "box" else 0.01)
            lengths.append(size[1] if kind == "cylinder" else 0.01)
            pos.append(list(xyz))
            orn.append(list(quat))
        vs = pb.createVisualShapeArray(types, halfExtents=halves, radii=radii, lengths=lengths,
                                       visualFramePositions=pos, visualFrameOrientations=orn,
                                       rgbaColors=[rgba] * len(types), physicsClientId=cid)
        uid = pb.createMultiBody(0, -1, vs, list(pose.xyz), list(pose.quat), physicsClientId=cid)
        self._markers.append(uid)
        # Framing sees each shape as the cube around its centre that holds it.
        for kind, size, xyz, _ in shapes:
            c = np.asarray((pose * Pose(tuple(xyz))).xyz)
            r = max(size) / 2 if kind == "box" else size[0]
            for dx in (-r, r):
                for dy in (-r, r):
                    for dz in (-r, r):
                        self._marker_points.append(c + (dx, dy, dz))
        return uid

    def base_marker(self, base: Pose, colour) -> int:
        """A flat square on the floor with an arrow along the base's heading.

        Boxes only: TinyRenderer draws a visual cylinder as a dome.
        """
        return self._marker([("box", (0.09, 0.09, 0.012), (0, 0, 0.006), (0, 0, 0, 1)),
                             ("box", (0.14, 0.03, 0.012), (0.11, 0, 0.006), (0, 0, 0, 1)),
                             ("box", (0.04, 0.08, 0.012), (0.18, 0, 0.006), (0, 0, 0, 1))], base, colour)

    def hand_marker(self, hand_pose: Pose, colour) -> int:
        """A small fork at a hand pose: a dot at the pose, two finger stubs either side of
        it along the closing axis (y), a palm and a wrist stick behind it along the
        approach axis (z). About 4 cm long, so candidates 5 cm apart stay apart."""
        return self._marker([("sphere", (0.007,), (0, 0, 0), (0, 0, 0, 1)),
                             ("box", (0.006, 0.006, 0.016), (0, 0.013, -0.004), (0, 0, 0, 1)),
                             ("box", (0.006, 0.006, 0.016), (0, -0.013, -0.004), (0, 0, 0, 1)),
                             ("box", (0.006, 0.032, 0.006), (0, 0, -0.013), (0, 0, 0, 1)),
                             ("box", (0.006, 0.006, 0.024), (0, 0, -0.027), (0, 0, 0, 1))], hand_pose, colour)

    def footprint_marker(self, obj: str, pose: Pose, colour) -> int:
        """A thin slab the size of the object's footprint at the bottom of the object at
        ``pose`` (a square for a cylinder: TinyRenderer draws cylinders as domes)."""
        body = self.scene.objects[obj]
        sx, sy = (body.size[0], body.size[1]) if body.shape == "box" else (body.size[0], body.size[0])
        bottom = -body.height / 2
        return self._marker([("box", (sx + 0.01, sy + 0.01, 0.006), (0, 0, bottom + 0.003), (0, 0, 0, 1))],
                            pose, colour)

    def marker_bounds(self) -> np.ndarray:
        """Points that enclose every marker, shape (n, 3)."""
        return np.asarray(self._marker_points, float).reshape(-1, 3)

    def body_bounds(self, names: Iterable[str]) -> np.ndarray:
        """Corners of the boxes around the named scene bodies as they are now."""
        pb, cid = self.pb, self.cid
        pts = []
        for name in names:
            uid = self.uids[name]
            for link in range(-1, pb.getNumJoints(uid, physicsClientId=cid)):
                lo, hi = pb.getAABB(uid, link, physicsClientId=cid)
                if hi[2] >= PARKED_BELOW:
                    pts += [lo, hi]
        return np.asarray(pts, float).reshape(-1, 3)

    # -- pictures ----------------------------------------------------------------------------
    def frame(self, width: int, height: int, points=None, azimuth: float = -70.0,
              elevation: float = 45.0) -> Camera:
        """Aim the camera at ``points`` (default: :meth:`bounds` now)."""
        pts = self.bounds() if points is None else np.asarray(points, float)
        self.camera = Camera.framing(pts, width, height, azimuth, elevation)
        self._ground = None
        return self.camera

    def snap(self) -> Snapshot:
        """A picture of the state shown now, through the framed camera."""
        if self.camera is None:
            raise RuntimeError("frame() the camera before snap()")
        pb = self.pb
        view, proj = self.camera.matrices(pb)
        w, h, rgba, depth, seg = pb.getCameraImage(
            self.camera.width, self.camera.height, view, proj, renderer=pb.ER_TINY_RENDERER,
            lightDirection=[0.6, -0.9, 2.0], lightAmbientCoeff=0.55, lightDiffuseCoeff=0.5,
            lightSpecularCoeff=0.05, physicsClientId=self.cid)
        rgb = np.reshape(np.asarray(rgba, np.uint8), (h, w, 4))[:, :, :3].copy()
        seg = np.reshape(np.asarray(seg, np.int64), (h, w))
        empty = seg < 0
        rgb[empty] = self._background()[empty]
        return Snapshot(rgb, np.reshape(np.asarray(depth, np.float32), (h, w)), seg)

    def _background(self) -> np.ndarray:
        """The floor (z = 0) with a grid, and the sky above the horizon, as seen by the
        camera: painted where nothing was drawn. A floor body would cost TinyRenderer
        more than the rest of the scene (it fills most pixels); this costs one ray-plane
        intersection per pixel, once per camera."""
        if getattr(self, "_ground", None) is not None:
            return self._ground
        cam = self.camera
        w, h = cam.width, cam.height
        forward, right, up = cam.axes()
        tan_v = math.tan(math.radians(cam.fov) / 2)
        tan_h = tan_v * w / h
        u = ((np.arange(w) + 0.5) / w * 2 - 1) * tan_h
        v = (1 - (np.arange(h) + 0.5) / h * 2) * tan_v
        rays = forward[None, None, :] + u[None, :, None] * right[None, None, :] + v[:, None, None] * up[None, None, :]
        eye = cam.eye
        dz = rays[:, :, 2]
        ground = dz < -1e-9
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(ground, -eye[2] / dz, np.nan)
        gx = eye[0] + t * rays[:, :, 0]
        gy = eye[1] + t * rays[:, :, 1]
        cx, cy = np.floor(gx / _GRID_STEP), np.floor(gy / _GRID_STEP)
        line = np.zeros((h, w), bool)
        for c in (cx, cy):
            line[:, 1:] |= c[:, 1:] != c[:, :-1]
            line[1:, :] |= c[1:, :] != c[:-1, :]
        # Far away the grid would be noise: fade it out past a distance.
        far = t > cam.distance * 3.0
        img = np.empty((h, w, 3), np.uint8)
        img[:] = _SKY
        img[ground] = _FLOOR
        img[ground & line & ~far] = _GRID
        self._ground = img
        return img

    @staticmethod
    def ghost(base: Snapshot, layer: Snapshot, mask: np.ndarray, colour, alpha: float = 0.55,
              tint: float = 0.5) -> None:
        """Blend the ``mask`` pixels of ``layer`` over ``base`` where they are nearer the
        camera, tinted towards ``colour``, with a solid outline; updates ``base``."""
        front = mask & (layer.depth < base.depth + 1e-6)
        if not front.any():
            return
        col = np.asarray(colour, float)
        shaded = layer.rgb.astype(float) * (1 - tint) + col * tint
        out = base.rgb.astype(float)
        out[front] = out[front] * (1 - alpha) + shaded[front] * alpha
        # Outline: mask pixels with a 4-neighbour outside the mask.
        inner = mask.copy()
        inner[1:, :] &= mask[:-1, :]
        inner[:-1, :] &= mask[1:, :]
        inner[:, 1:] &= mask[:, :-1]
        inner[:, :-1] &= mask[:, 1:]
        edge = front & ~inner
        out[edge] = out[edge] * 0.2 + col * 0.8
        base.rgb[:] = np.clip(out, 0, 255).astype(np.uint8)
        # Later ghosts are tested against the nearest surface drawn so far.
        base.depth[front] = np.minimum(base.depth[front], layer.depth[front])

    def xray(self, base: Snapshot, alpha: float = 0.4) -> None:
        """Show markers hidden behind other bodies faintly through them (a base-pose
        candidate under a table is exactly the one that collides with it): a picture of
        the markers alone, blended where the base picture has something nearer."""
        if not self._markers:
            return
        pb, cid = self.pb, self.cid
        others = [u for u in range(pb.getNumBodies(physicsClientId=cid))]
        others = [pb.getBodyUniqueId(i, physicsClientId=cid) for i in others]
        others = [u for u in others if u not in set(self._markers)]
        saved = {u: pb.getBasePositionAndOrientation(u, physicsClientId=cid) for u in others}
        try:
            for k, u in enumerate(others):
                pb.resetBasePositionAndOrientation(u, [5000.0 + 10 * k, 5000.0, -5000.0], [0, 0, 0, 1],
                                                   physicsClientId=cid)
            alone = self.snap()
        finally:
            for u, (p, q) in saved.items():
                pb.resetBasePositionAndOrientation(u, p, q, physicsClientId=cid)
        mask = np.isin(alone.seg, self._markers)
        hidden = mask & (alone.depth > base.depth + 1e-6)
        if hidden.any():
            out = base.rgb.astype(float)
            out[hidden] = out[hidden] * (1 - alpha) + alone.rgb[hidden].astype(float) * alpha
            base.rgb[:] = np.clip(out, 0, 255).astype(np.uint8)

    def pixels(self, points) -> list[tuple[float, float, float] | None]:
        """Where many world points land in the picture, with their camera depth:
        ``(u, v, depth)`` each, None behind the camera."""
        if not len(points):
            return []
        return [(float(u), float(v), float(z)) if z > 0 else None for u, v, z in self.camera.project(points)]

    def pixel(self, xyz) -> tuple[float, float] | None:
        """Where a world point lands in the picture (None behind the camera)."""
        u, v, z = self.camera.project([xyz])[0]
        if not z > 0:
            return None
        return (float(u), float(v))
