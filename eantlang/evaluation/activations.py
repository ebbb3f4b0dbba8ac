"""The activations of the language, one record each: name, scalar, vector and inline forms.

The language (``docs/language.md``, "Genes") names five activations:
``linear`` s, ``sigmoid`` 1/(1+e^-s), ``tanh``, ``relu`` max(0, s), ``gauss`` e^(-s^2).  Each
evaluator needs them in another form: the reference evaluator and :class:`Network`'s
one-row path call a function of one float, the generated straight-line code writes the
formula inline (a Python call costs more than the arithmetic), the numpy plan applies an
in-place array function.  One :class:`Activation` per name holds all of them, so that a new
activation is one record (and its name in :data:`eantlang.model.ACTIVATIONS`).

Numerics: ``sigmoid`` never overflows in the scalar and inline forms (two branches, so that
``exp`` never sees a large positive argument); ``relu`` and ``sigmoid`` keep NaN as NaN.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import ACTIVATIONS

__all__ = ["ACTIVATION_TABLE", "Activation", "activation_function"]

Vector = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True, slots=True)
class Activation:
    """One activation of the language.

    ``scalar(s)`` is the function of one float; ``vector(s, out)`` writes it elementwise into
    ``out`` (which may be ``s``) and returns ``out`` (None: the identity, nothing to do);
    ``inline`` is the same formula as a Python expression over ``{v}`` for the generated code
    (None: the identity), using only ``_exp`` and ``_tanh`` (``math.exp``, ``math.tanh``).
    The scalar and inline forms give the same bits.
    """

    name: str
    scalar: Callable[[float], float]
    vector: Vector | None
    inline: str | None


def _linear(s: float) -> float:
    return s


def _sigmoid(s: float) -> float:
    # Two branches so that exp never sees a large positive argument (no OverflowError).
    if s >= 0.0:
        return 1.0 / (1.0 + math.exp(-s))
    e = math.exp(s)  # NaN lands here and stays NaN
    return e / (1.0 + e)


def _relu(s: float) -> float:
    # ``max(0.0, s)`` would turn NaN into 0; NaN must propagate.
    return 0.0 if s <= 0.0 else s


def _gauss(s: float) -> float:
    return math.exp(-(s * s))


def _v_sigmoid(s: np.ndarray, out: np.ndarray) -> np.ndarray:
    # 1/(1+e^-s) throughout: for s < -709, e^-s overflows to inf (silently, the plan runs
    # under errstate) and the result is exactly 0, as it should be.  Within an ulp or two of
    # the scalar form, in four numpy calls instead of seven.
    t = np.negative(s)
    np.exp(t, out=t)
    t += 1.0
    return np.divide(1.0, t, out=out)


def _v_tanh(s: np.ndarray, out: np.ndarray) -> np.ndarray:
    return np.tanh(s, out=out)


def _v_relu(s: np.ndarray, out: np.ndarray) -> np.ndarray:
    return np.maximum(s, 0.0, out=out)  # NaN stays NaN


def _v_gauss(s: np.ndarray, out: np.ndarray) -> np.ndarray:
    np.multiply(s, s, out=out)
    np.negative(out, out=out)
    return np.exp(out, out=out)


ACTIVATION_TABLE: dict[str, Activation] = {
    a.name: a
    for a in (
        Activation("linear", _linear, None, None),
        Activation(
            "sigmoid",
            _sigmoid,
            _v_sigmoid,
            "1.0 / (1.0 + _exp(-{v})) if {v} >= 0.0 else (_e := _exp({v})) / (1.0 + _e)",
        ),
        Activation("tanh", math.tanh, _v_tanh, "_tanh({v})"),
        Activation("relu", _relu, _v_relu, "0.0 if {v} <= 0.0 else {v}"),
        Activation("gauss", _gauss, _v_gauss, "_exp(-({v} * {v}))"),
    )
}
"""Every activation of the language by name, in the order of :data:`eantlang.model.ACTIVATIONS`."""

if tuple(ACTIVATION_TABLE) != ACTIVATIONS:  # pragma: no cover - a developer's slip
    raise ImportError("eantlang.evaluation.activations: the table must follow model.ACTIVATIONS")


def activation_function(name: str) -> Callable[[float], float]:
    """The activation ``name`` of the language as a function of one float.

    ``sigmoid`` never overflows, ``relu`` and ``sigmoid`` keep NaN as NaN.
    """
    try:
        return ACTIVATION_TABLE[name].scalar
    except KeyError:
        raise ValueError(
            f"activation_function: unknown activation {name!r}; expected one of "
            + ", ".join(ACTIVATION_TABLE)
        ) from None
