"""The crawling robot's physics: parameters, state and the vectorised step (seed paper
section 3, figure 8; equations 1 and 2; ``docs/crawler.md``).

A rectangular body with a two-link arm at its upper right corner and a touch sensor at the
arm's tip (after Kimura & Kobayashi).  When the tip rests on the ground, moving the arm
drags the body along.  This module holds :class:`CrawlerParams` (frozen, hashable,
validated), the pure step over a batch of robots (:func:`arm_vector`, :func:`touching`,
:func:`observe`, :func:`joint_changes`, :func:`step_deltas`, :func:`step`) and
:func:`robot_points`, the one geometry that the plots and the Gymnasium renderer of
:mod:`eantlang.envs` draw.  Angles are in degrees everywhere.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ...errors import EantError
from ...evaluation import fpmath, fpmath_arrays
from ...limits import MAX_STEPS

__all__ = [
    "DEFAULT_PARAMS",
    "INPUTS",
    "TOUCH_TOLERANCE",
    "CrawlerError",
    "CrawlerParams",
    "CrawlerState",
    "arm_vector",
    "initial_state",
    "joint_changes",
    "observe",
    "robot_points",
    "step",
    "step_deltas",
    "touching",
]

#: The names of the observation's components, in order: what a genome's inputs may read.
INPUTS: tuple[str, ...] = ("theta1", "theta2", "touch")

#: Slack (cm) of the touch comparison -dy >= H.  The contract says "at or below the
#: ground"; a tip exactly on the ground (say theta1 = 90 with cos computed as 6e-17) must
#: count as touching, so rounding noise of the trigonometry may not push it above.  Far
#: below any distance the 1 degree grid or a controller can resolve.
TOUCH_TOLERANCE: float = 1e-9


class CrawlerError(EantError, ValueError):
    """Bad crawler parameters, or a genome that does not fit the crawler (its input names,
    its number of outputs)."""


# -- parameters --------------------------------------------------------------------------


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise CrawlerError(f"CrawlerParams: expected a number but got {name}={value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise CrawlerError(f"CrawlerParams: expected a finite number but got {name}={value!r}")
    return x


def _pair(name: str, value: object) -> tuple[float, float]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence | np.ndarray):
        raise CrawlerError(f"CrawlerParams: expected a pair of numbers but got {name}={value!r}")
    items = tuple(value)
    if len(items) != 2:
        raise CrawlerError(f"CrawlerParams: expected a pair of numbers but got {name}={value!r}")
    return (_number(name, items[0]), _number(name, items[1]))


@dataclass(frozen=True, slots=True)
class CrawlerParams:
    """The parameters of the crawler task; the defaults are the contract's.

    ``l1``, ``l2``: link lengths (cm); ``H``: body height (cm), where the first joint rests;
    ``theta1_range``, ``theta2_range``: joint limits (degrees from the vertical);
    ``theta0``: the start pose (degrees); ``delta_max``: the largest joint change per step
    (degrees); ``steps``: N, time steps per trial; ``width``: body width (cm, drawing only).

    Frozen and hashable (the optimum is cached per parameters); numbers are stored as
    floats, ``steps`` as an int.  Bad values raise :class:`CrawlerError` naming the argument.
    """

    l1: float = 34.0
    l2: float = 20.0
    H: float = 18.0
    theta1_range: tuple[float, float] = (55.0, 94.0)
    theta2_range: tuple[float, float] = (-34.0, 135.0)
    theta0: tuple[float, float] = (75.0, 50.0)
    delta_max: float = 10.0
    steps: int = 50
    width: float = 32.0

    def __post_init__(self) -> None:
        def put(name: str, value: object) -> None:
            object.__setattr__(self, name, value)

        for name in ("l1", "l2", "H", "delta_max", "width"):
            x = _number(name, getattr(self, name))
            if x <= 0:
                raise CrawlerError(
                    f"CrawlerParams: {name} must be positive but got {name}={getattr(self, name)!r}"
                )
            put(name, x)
        for name in ("theta1_range", "theta2_range"):
            lo, hi = _pair(name, getattr(self, name))
            if not lo < hi:
                raise CrawlerError(
                    f"CrawlerParams: {name} must be (low, high) with low < high but got "
                    f"{name}={getattr(self, name)!r}"
                )
            put(name, (lo, hi))
        t1, t2 = _pair("theta0", self.theta0)
        for value, (lo, hi), joint in ((t1, self.theta1_range, 1), (t2, self.theta2_range, 2)):
            if not lo <= value <= hi:
                raise CrawlerError(
                    f"CrawlerParams: theta0 must lie in the joint ranges but joint {joint} is "
                    f"{value:g}, outside [{lo:g}, {hi:g}] (theta0={self.theta0!r})"
                )
        put("theta0", (t1, t2))
        steps = self.steps
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)):
            raise CrawlerError(f"CrawlerParams: expected an int but got steps={steps!r}")
        if steps < 1:
            raise CrawlerError(f"CrawlerParams: steps must be at least 1 but got steps={steps!r}")
        if steps > MAX_STEPS:
            raise CrawlerError(
                f"CrawlerParams: steps must be at most {MAX_STEPS:,} (a trial's arrays grow "
                f"with it) but got steps={steps!r}"
            )
        put("steps", int(steps))

    @property
    def N(self) -> int:
        """The number of time steps per trial (the paper's N)."""
        return self.steps


#: The contract's parameters, ``CrawlerParams()``: the default of every function here.
DEFAULT_PARAMS = CrawlerParams()


# -- the step ------------------------------------------------------------------------------


class CrawlerState(NamedTuple):
    """The state of a batch of robots: arrays of shape (B,).  Angles in degrees; the first
    joint (the body's upper right corner) at (x0, y0)."""

    theta1: np.ndarray
    theta2: np.ndarray
    x0: np.ndarray
    y0: np.ndarray


def arm_vector(
    theta1: np.ndarray, theta2: np.ndarray, params: CrawlerParams
) -> tuple[np.ndarray, np.ndarray]:
    """``(dx, dy)``: the vector from the first joint to the tip,
    ``dx = l1 sin θ1 + l2 sin θ2``, ``dy = l1 cos θ1 − l2 cos θ2`` (angles in degrees)."""
    sin, cos = fpmath_arrays.sincos_array(np.radians(np.stack((theta1, theta2))))
    dx = params.l1 * sin[0] + params.l2 * sin[1]
    dy = params.l1 * cos[0] - params.l2 * cos[1]
    return dx, dy


def touching(theta1: np.ndarray, theta2: np.ndarray, params: CrawlerParams) -> np.ndarray:
    """φ(θ) as a bool array: resting on its body, the tip is at or below the ground
    (``−dy(θ) ≥ H``, up to :data:`TOUCH_TOLERANCE`)."""
    _, dy = arm_vector(theta1, theta2, params)
    return -dy >= params.H - TOUCH_TOLERANCE


def observe(theta1: np.ndarray, theta2: np.ndarray, params: CrawlerParams) -> np.ndarray:
    """The observation of each robot, shape (B, 3): the angles scaled to [0, 1] by the joint
    ranges (defaults: ``(θ1 − 55)/39``, ``(θ2 + 34)/169``) and the touch sensor (0 or 1)."""
    (lo1, hi1), (lo2, hi2) = params.theta1_range, params.theta2_range
    t1 = np.asarray(theta1, dtype=np.float64)
    t2 = np.asarray(theta2, dtype=np.float64)
    return np.stack(
        [(t1 - lo1) / (hi1 - lo1), (t2 - lo2) / (hi2 - lo2), touching(t1, t2, params)],
        axis=-1,
    ).astype(np.float64)


def joint_changes(outputs: np.ndarray, params: CrawlerParams) -> np.ndarray:
    """The joint changes δ (degrees) for network outputs of shape (B, 2):
    ``δmax · clip(o, −1, 1)``, NaN counting as 0 and ±inf as ±1."""
    o = np.asarray(outputs, dtype=np.float64)
    o = np.nan_to_num(o, nan=0.0, posinf=1.0, neginf=-1.0)
    return params.delta_max * np.clip(o, -1.0, 1.0)


def initial_state(params: CrawlerParams, batch: int = 1) -> CrawlerState:
    """``batch`` robots in the start pose θ(0), the body at x0 = 0, y0 = H."""
    full = functools.partial(np.full, batch, dtype=np.float64)
    return CrawlerState(full(params.theta0[0]), full(params.theta0[1]), full(0.0), full(params.H))


def step_deltas(
    state: CrawlerState, deltas: np.ndarray, params: CrawlerParams
) -> tuple[CrawlerState, np.ndarray]:
    """One time step with the joint changes ``deltas`` (B, 2) in degrees; returns the new
    state and the reward ``x0(t+1) − x0(t)`` of each robot.

    The joints move by δ and stop at their limits.  Not touching (φ(t) = 0), the body stays
    (equation 1); touching, the tip stays and the body is dragged (equation 2):
    ``x0(t+1) = x0(t) + dx(θ(t)) − dx(θ(t+1))``, ``y0(t+1) = max(H, −dy(θ(t+1)))``.
    """
    d = np.asarray(deltas, dtype=np.float64)
    (lo1, hi1), (lo2, hi2) = params.theta1_range, params.theta2_range
    t1 = np.clip(state.theta1 + d[..., 0], lo1, hi1)
    t2 = np.clip(state.theta2 + d[..., 1], lo2, hi2)
    dx_old, dy_old = arm_vector(state.theta1, state.theta2, params)
    dx_new, dy_new = arm_vector(t1, t2, params)
    # The touch of the pose the move starts from decides which equation applies.
    touch = -dy_old >= params.H - TOUCH_TOLERANCE
    x0 = np.where(touch, state.x0 + dx_old - dx_new, state.x0)
    y0 = np.where(touch, np.maximum(params.H, -dy_new), state.y0)
    return CrawlerState(t1, t2, x0, y0), x0 - state.x0


def step(
    state: CrawlerState, outputs: np.ndarray, params: CrawlerParams
) -> tuple[CrawlerState, np.ndarray]:
    """One time step driven by network outputs (B, 2): :func:`joint_changes`, then
    :func:`step_deltas`."""
    return step_deltas(state, joint_changes(outputs, params), params)


def robot_points(
    theta1: float, theta2: float, x0: float, y0: float, params: CrawlerParams
) -> dict[str, np.ndarray]:
    """The geometry of one robot for drawing (cm): ``body`` (4, 2) the rectangle's corners,
    ``arm`` (3, 2) the first joint, the second joint and the tip."""
    a1, a2 = math.radians(theta1), math.radians(theta2)
    x1 = x0 + params.l1 * fpmath.sin(a1)
    y1 = y0 + params.l1 * fpmath.cos(a1)
    x2 = x1 + params.l2 * fpmath.sin(a2)
    y2 = y1 - params.l2 * fpmath.cos(a2)
    w, h = params.width, params.H
    body = np.array([[x0 - w, y0 - h], [x0, y0 - h], [x0, y0], [x0 - w, y0]])
    return {"body": body, "arm": np.array([[x0, y0], [x1, y1], [x2, y2]])}
