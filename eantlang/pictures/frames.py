"""What the Gymnasium environments' ``rgb_array`` frames share: one palette and the
rasterising of a thick segment (the crawler's arm and body edges, the double pole's poles).

Plain numpy on a pixel grid: no drawing library is needed to render a frame.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["BODY", "EDGE", "FAILED", "GROUND_MARK", "SKY", "segment_mask"]

#: Background.
SKY = np.array([250, 250, 246], dtype=np.uint8)
#: The ground's marks (crawler) and the track (double pole).
GROUND_MARK = np.array([120, 110, 95], dtype=np.uint8)
#: The crawler's body and the cart.
BODY = np.array([60, 110, 190], dtype=np.uint8)
#: Outlines and joints.
EDGE = np.array([25, 45, 80], dtype=np.uint8)
#: A touching tip (crawler), a failed state (double pole).
FAILED = np.array([220, 40, 40], dtype=np.uint8)


def segment_mask(
    px: np.ndarray, py: np.ndarray, a: Sequence[float], b: Sequence[float], r: float
) -> np.ndarray:
    """The pixels (coordinates ``px``, ``py``) within ``r`` of the segment a-b, all in
    pixel units; a point when ``a == b``."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = np.zeros_like(px) if length2 == 0 else ((px - a[0]) * dx + (py - a[1]) * dy) / length2
    t = np.clip(t, 0.0, 1.0)
    return (px - a[0] - t * dx) ** 2 + (py - a[1] - t * dy) ** 2 <= r * r
