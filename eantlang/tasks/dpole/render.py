"""A picture of the double pole (:mod:`eantlang.tasks.dpole.physics`): the cart on its track
and both poles, drawn with numpy (no plotting library), for the Gymnasium environment's
``rgb_array`` rendering (:mod:`eantlang.envs.dpole`) and ``eant trial dpole --animate``."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...pictures.frames import BODY, EDGE, FAILED, GROUND_MARK, SKY, segment_mask
from . import physics
from .spec import DoublePoleError

__all__ = ["render_frame"]

_LIMIT = np.array([200, 60, 60], dtype=np.uint8)
_POLE1 = np.array([40, 40, 40], dtype=np.uint8)
_POLE2 = np.array([230, 140, 30], dtype=np.uint8)


def render_frame(state: Any, *, width: int = 360, height: int = 200) -> np.ndarray:
    """A picture of the cart and poles in ``state`` (x, ẋ, θ1, θ̇1, θ2, θ̇2), shape
    ``(height, width, 3)`` uint8: the track between its limits ±2.4 m (red marks), the
    cart, the long pole (1 m) and the short one (0.1 m) at their angles, red once failed."""
    s = np.asarray(state, dtype=np.float64).reshape(-1)
    if s.shape != (6,):
        raise DoublePoleError(f"render_frame: expected a state of 6 values, got shape {s.shape}")
    span = 2 * physics.X_LIMIT + 0.6  # metres shown
    scale = width / span
    left = -span / 2
    track_y = height * 0.78
    cart_w, cart_h = 0.4 * scale, 0.2 * scale

    def px_of(x: float) -> float:
        return (x - left) * scale

    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    img = np.empty((height, width, 3), dtype=np.uint8)
    img[:] = SKY
    img[np.abs(py - track_y) <= 1.0] = GROUND_MARK
    for x_lim in (-physics.X_LIMIT, physics.X_LIMIT):
        img[(np.abs(px - px_of(x_lim)) <= 1.0) & (py >= track_y - 12) & (py <= track_y + 6)] = (
            _LIMIT
        )
    failed = bool(physics.failed(s.copy()))
    cx = px_of(float(s[0])) if math.isfinite(s[0]) else width / 2
    top = track_y - cart_h
    inside = (np.abs(px - cx) <= cart_w / 2) & (py >= top) & (py <= track_y)
    img[inside] = FAILED if failed else BODY
    edge = inside & ~((np.abs(px - cx) <= cart_w / 2 - 1) & (py >= top + 1) & (py <= track_y - 1))
    img[edge] = EDGE
    pivot = (cx, top)
    for theta, half, colour, r in (
        (s[2], physics.LENGTH_1, _POLE1, max(1.5, 0.02 * scale)),
        (s[4], physics.LENGTH_2, _POLE2, max(1.5, 0.02 * scale)),
    ):
        th = float(theta) if math.isfinite(theta) else 0.0
        length = 2 * half * scale
        tip = (pivot[0] + length * math.sin(th), pivot[1] - length * math.cos(th))
        img[segment_mask(px, py, pivot, tip, r)] = FAILED if failed else colour
    img[segment_mask(px, py, pivot, pivot, 2.5)] = EDGE
    return img
