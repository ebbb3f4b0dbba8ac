"""The activations of the language, one record each: name, scalar, vector and inline forms.

The language (``docs/language.md``, "Genes") names five activations:
``linear`` s, ``sigmoid`` 1/(1+e^-s), ``tanh``, ``relu`` max(0, s), ``gauss`` e^(-s^2).  Each
evaluator needs them in another form: the reference evaluator and :class:`Network`'s
one-row path call a function of one float, the generated straight-line code writes the
formula inline (a Python call costs more than the arithmetic), the numpy plan applies an
in-place array function.  One :class:`Activation` per name holds all of them, so that a new
activation is one record (and its name in :data:`eantlang.model.ACTIVATIONS`).

Numerics: ``sigmoid``, ``tanh`` and ``gauss`` are :mod:`.fpmath`'s, the same bits on every
CPU and in every form (scalar, numpy, compiled); ``sigmoid`` never overflows (two branches,
so that ``exp`` never sees a large positive argument); ``relu`` and ``sigmoid`` keep NaN as
NaN.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import ACTIVATIONS
from . import fpmath, fpmath_arrays

__all__ = ["ACTIVATION_TABLE", "Activation", "activation_function"]

Vector = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True, slots=True)
class Activation:
    """One activation of the language.

    ``scalar(s)`` is the function of one float; ``vector(s, out)`` writes it elementwise into
    ``out`` (which may be ``s``) and returns ``out`` (None: the identity, nothing to do);
    ``inline`` is the same formula as a Python expression over ``{v}`` for the generated code
    (None: the identity), calling only ``_sigmoid``, ``_tanh`` and ``_gauss`` (the scalar
    functions of :mod:`.fpmath`).  All forms give the same bits.
    """

    name: str
    scalar: Callable[[float], float]
    vector: Vector | None
    inline: str | None


def _linear(s: float) -> float:
    return s


def _relu(s: float) -> float:
    # ``max(0.0, s)`` would turn NaN into 0; NaN must propagate.
    return 0.0 if s <= 0.0 else s


def _v_relu(s: np.ndarray, out: np.ndarray) -> np.ndarray:
    return np.maximum(s, 0.0, out=out)  # NaN stays NaN


ACTIVATION_TABLE: dict[str, Activation] = {
    a.name: a
    for a in (
        Activation("linear", _linear, None, None),
        Activation("sigmoid", fpmath.sigmoid, fpmath_arrays.sigmoid_array, "_sigmoid({v})"),
        Activation("tanh", fpmath.tanh, fpmath_arrays.tanh_array, "_tanh({v})"),
        Activation("relu", _relu, _v_relu, "0.0 if {v} <= 0.0 else {v}"),
        Activation("gauss", fpmath.gauss, fpmath_arrays.gauss_array, "_gauss({v})"),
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
