"""A side view (x–z) of one robot as an RGB frame, drawn without a display: the frame behind
``render_mode="rgb_array"`` (so ``gymnasium.wrappers.RecordVideo`` works).

The camera looks at the robot's right side (from −y, so that x runs to the right), follows its
COM in x and keeps the surface of ground and water (z = 0) at a fixed height in the frame.
Drawn with Pillow, back to front: sky, the terrain strip (ground brown, water blue) with a tick
every 0.1 m and a label every 0.5 m, the track's end, the left legs (behind the body, paler),
the tail, the body box (the outline of its eight corners), the right legs, then the ground
(red) and water (blue) forces as arrows. Pads in the water are drawn cyan.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from PIL import Image, ImageDraw

__all__ = ["SideView", "rotation_matrix"]

SKY = (214, 232, 245)
GROUND = (139, 101, 62)
GROUND_TOP = (104, 74, 44)
WATER = (64, 132, 204)
WATER_TOP = (170, 210, 240)
BODY = (70, 70, 78)
BODY_EDGE = (25, 25, 30)
LINK = (40, 40, 40)
LINK_BACK = (125, 125, 130)
PAD = (232, 120, 40)
PAD_BACK = (200, 160, 120)
PAD_WET = (30, 190, 190)
TAIL = (60, 60, 60)
CONTACT = (200, 30, 30)
WATER_FORCE = (20, 70, 200)
TEXT = (20, 20, 20)

#: Legs drawn behind the body (the left ones, y > 0, far from the camera) and in front of it.
_BACK_LEGS = (0, 2)
_FRONT_LEGS = (1, 3)


def rotation_matrix(q: Sequence[float] | np.ndarray) -> np.ndarray:
    """The rotation matrix (body to world) of a unit quaternion ``[x, y, z, w]``; a stack of
    quaternions ``(..., 4)`` gives ``(..., 3, 3)``."""
    q = np.asarray(q, dtype=np.float64)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    r = np.empty(q.shape[:-1] + (3, 3))
    r[..., 0, 0] = 1 - 2 * (y * y + z * z)
    r[..., 0, 1] = 2 * (x * y - z * w)
    r[..., 0, 2] = 2 * (x * z + y * w)
    r[..., 1, 0] = 2 * (x * y + z * w)
    r[..., 1, 1] = 1 - 2 * (x * x + z * z)
    r[..., 1, 2] = 2 * (y * z - x * w)
    r[..., 2, 0] = 2 * (x * z - y * w)
    r[..., 2, 1] = 2 * (y * z + x * w)
    r[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def box_corners(state: Mapping[str, Any]) -> np.ndarray:
    """The body box's eight corners (world, ``(8, 3)``) from a render state."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    rot = rotation_matrix(state["quaternion"])
    return state["body_center"] + (signs * state["body_half_size"]) @ rot.T


def _hull(points: np.ndarray) -> list[tuple[float, float]]:
    """Convex hull (monotone chain) of 2-D points, counter-clockwise."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) <= 2:
        return pts

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0:
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return lower[:-1] + upper[:-1]


@dataclass
class SideView:
    """Draws side-view frames of ``height`` × ``width`` pixels, ``metres_wide`` of track across.

    ``surface_row`` is where z = 0 sits, as a fraction of the height from the top;
    ``force_scale`` is the arrow length per newton (m/N).
    """

    height: int = 480
    width: int = 640
    metres_wide: float = 0.7
    surface_row: float = 0.66
    force_scale: float = 0.05

    def __post_init__(self) -> None:
        if self.height < 16 or self.width < 16:
            raise ValueError(
                f"a frame needs at least 16 x 16 pixels, got {self.height} x {self.width}"
            )
        self.scale = self.width / self.metres_wide
        self._line = max(1, round(self.width / 320))

    def _px(self, x: np.ndarray | float, z: np.ndarray | float, x0: float) -> Any:
        """World (x, z) to pixel (column, row) for a camera centred on x0."""
        col = (np.asarray(x) - x0) * self.scale + 0.5 * self.width
        row = self.surface_row * self.height - np.asarray(z) * self.scale
        return col, row

    def _points(self, pts: np.ndarray, x0: float) -> list[tuple[float, float]]:
        col, row = self._px(pts[..., 0], pts[..., 2], x0)
        return list(zip(np.atleast_1d(col).tolist(), np.atleast_1d(row).tolist(), strict=True))

    def render(
        self, state: Mapping[str, Any], track: Sequence[tuple[str, float, float]]
    ) -> np.ndarray:
        """The frame of one render state (``Batch.render_state``) on ``track``
        (``Batch.track``): a fresh ``(height, width, 3)`` uint8 array."""
        img = Image.new("RGB", (self.width, self.height), SKY)
        draw = ImageDraw.Draw(img)
        x0 = float(state["position"][0])
        self._terrain(draw, track, x0)
        for leg in _BACK_LEGS:
            self._leg(draw, state, leg, x0, back=True)
        self._tail(draw, state, x0)
        hull = _hull(np.array(self._points(box_corners(state), x0)))
        draw.polygon(hull, fill=BODY, outline=BODY_EDGE, width=self._line)
        for leg in _FRONT_LEGS:
            self._leg(draw, state, leg, x0, back=False)
        self._forces(draw, state, x0)
        t, x = float(state["t"]), x0
        draw.text((8, 6), f"t = {t:5.2f} s   x = {x:5.2f} m", fill=TEXT)
        return np.asarray(img, dtype=np.uint8).copy()

    def _terrain(
        self, draw: ImageDraw.ImageDraw, track: Sequence[tuple[str, float, float]], x0: float
    ) -> None:
        half = 0.5 * self.metres_wide
        lo, hi = x0 - half - 0.05, x0 + half + 0.05
        _, surface = self._px(0.0, 0.0, x0)
        top = max(2, round(0.006 * self.scale))
        for i, (kind, start, end) in enumerate(track):
            start = -math.inf if i == 0 else start
            a, b = max(start, lo), min(end, hi)
            if a >= b:
                continue
            (ca, cb), _ = self._px(np.array([a, b]), 0.0, x0)
            water = kind == "water"
            fill, edge = (WATER, WATER_TOP) if water else (GROUND, GROUND_TOP)
            draw.rectangle([ca, surface, cb, self.height], fill=fill)
            draw.rectangle([ca, surface, cb, surface + top], fill=edge)
        # Ticks every 0.1 m, labels every 0.5 m, so that the following camera shows motion.
        for k in range(math.floor(lo * 10), math.ceil(hi * 10) + 1):
            (c,), _ = self._px(np.array([k / 10]), 0.0, x0)
            long = k % 5 == 0
            draw.line([(c, surface), (c, surface + (14 if long else 7))], fill=TEXT, width=1)
            if long:
                draw.text((c + 3, surface + 14), f"{k / 10:g} m", fill=TEXT)
        end = track[-1][2] if track else math.inf
        if math.isfinite(end) and lo <= end <= hi:
            (c,), _ = self._px(np.array([end]), 0.0, x0)
            for r0 in range(0, round(surface), 12):
                draw.line([(c, r0), (c, r0 + 6)], fill=TEXT, width=self._line)
            draw.text((c + 4, 24), "end", fill=TEXT)

    def _leg(
        self, draw: ImageDraw.ImageDraw, state: Mapping[str, Any], leg: int, x0: float, back: bool
    ) -> None:
        o2, a, b, o4, p = (state[k][leg] for k in ("o2", "a", "b", "o4", "foot"))
        link = LINK_BACK if back else LINK
        w = self._line * 2
        for seg in ((o2, a), (o4, b), (b, a, p)):
            draw.line(self._points(np.array(seg), x0), fill=link, width=w, joint="curve")
        wet = state["cavity"][leg] != 0
        pad = PAD_WET if wet else (PAD_BACK if back else PAD)
        draw.line(self._points(state["pad"][leg], x0), fill=pad, width=w * 2, joint="curve")
        for joint in (o2, o4):
            ((c, r),) = self._points(np.array([joint]), x0)
            draw.ellipse([c - w, r - w, c + w, r + w], fill=link)

    def _tail(self, draw: ImageDraw.ImageDraw, state: Mapping[str, Any], x0: float) -> None:
        tail = np.asarray(state["tail"])
        draw.line(self._points(tail, x0), fill=TAIL, width=self._line * 2)
        ((c, r),) = self._points(tail[1:], x0)
        rx, ry = float(state["tail_radius"]) * self.scale, max(2.0, 0.004 * self.scale)
        wet = state["cavity"][-1] != 0
        draw.ellipse([c - rx, r - ry, c + rx, r + ry], fill=PAD_WET if wet else TAIL)

    def _forces(self, draw: ImageDraw.ImageDraw, state: Mapping[str, Any], x0: float) -> None:
        for name, colour in (("contact", CONTACT), ("water", WATER_FORCE)):
            for point, force in zip(state[f"{name}_point"], state[f"{name}_force"], strict=True):
                if not force.any():
                    continue
                tip = point + force * self.force_scale
                (c0, r0), (c1, r1) = self._points(np.array([point, tip]), x0)
                if math.hypot(c1 - c0, r1 - r0) < 2:
                    continue
                draw.line([(c0, r0), (c1, r1)], fill=colour, width=self._line * 2)
                ang = math.atan2(r1 - r0, c1 - c0)
                head = 4.0 * self._line + 2
                left = (c1 - head * math.cos(ang - 0.5), r1 - head * math.sin(ang - 0.5))
                right = (c1 - head * math.cos(ang + 0.5), r1 - head * math.sin(ang + 0.5))
                draw.polygon([(c1, r1), left, right], fill=colour)
