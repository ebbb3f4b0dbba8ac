"""The array forms of :mod:`eantlang.evaluation.fpmath` and its normal random numbers.

Each function applies the steps of its scalar form in :mod:`.fpmath` elementwise with
numpy (whose elementwise ``+ - * /`` are exact IEEE operations whatever SIMD kernel runs
them): the same bits as the scalar form on every CPU.  Normal random numbers
(:func:`standard_normal`, :func:`normal`) come from the generator's uniform doubles by Box
and Muller's transform with these functions, two uniforms per number, so a draw of
``a + b`` numbers equals a draw of ``a`` then one of ``b``.
"""

from __future__ import annotations

import math

import numpy as np

from .fpmath import (
    _C2,
    _C4,
    _C6,
    _C8,
    _C10,
    _C12,
    _C14,
    _C16,
    _C18,
    _E3,
    _E4,
    _E5,
    _E6,
    _E7,
    _E8,
    _E9,
    _E10,
    _E11,
    _E12,
    _E13,
    _EXP_MAX,
    _EXP_MIN,
    _INV_LN2,
    _L3,
    _L5,
    _L7,
    _L9,
    _L11,
    _L13,
    _L15,
    _L17,
    _L19,
    _L21,
    _L23,
    _LN2_HI,
    _LN2_LO,
    _PIO2_1,
    _PIO2_2,
    _PIO2_3,
    _PIO2_3T,
    _S3,
    _S5,
    _S7,
    _S9,
    _S11,
    _S13,
    _S15,
    _S17,
    _SINCOS,
    _SQRT_HALF,
    _TWO_OVER_PI,
    _TWO_PI,
)

__all__ = [
    "cos_array",
    "exp_array",
    "gauss_array",
    "log_array",
    "normal",
    "normals_from_uniforms",
    "sigmoid_array",
    "sin_array",
    "sincos_array",
    "standard_normal",
    "tanh_array",
]


# -- array forms (numpy, elementwise, the same steps) ------------------------------------


def _expm1_reduced_array(r: np.ndarray) -> np.ndarray:
    p = r * _E13
    for c in (_E12, _E11, _E10, _E9, _E8, _E7, _E6, _E5, _E4, _E3):
        p += c
        p *= r
    p += 0.5
    p *= r * r
    p += r
    return p


def exp_array(x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """:func:`exp` elementwise (into ``out`` if given, which may be ``x``)."""
    x = np.asarray(x, dtype=np.float64)
    with np.errstate(all="ignore"):
        xc = np.clip(x, _EXP_MIN, _EXP_MAX)  # NaN stays NaN
        k = np.floor(xc * _INV_LN2 + 0.5)
        r = (xc - k * _LN2_HI) - k * _LN2_LO
        y = _expm1_reduced_array(r)
        y += 1.0
        ik = np.asarray(k).astype(np.int64)
        big = ik > 1023
        if np.any(big):
            y = np.where(big, np.ldexp(y, ik - 1) * 2.0, np.ldexp(y, np.minimum(ik, 1023)))
        else:
            y = np.ldexp(y, ik)
        y = np.where(x > _EXP_MAX, np.inf, y)
        y = np.where(x < _EXP_MIN, 0.0, y)
    if out is None:
        return y
    out[...] = y
    return out


def _expm1_positive_array(x: np.ndarray) -> np.ndarray:
    k = np.floor(x * _INV_LN2 + 0.5)
    small = x <= 0.34657359027997264
    k[small] = 0.0
    r = np.where(small, x, (x - k * _LN2_HI) - k * _LN2_LO)
    ik = k.astype(np.int64)
    return np.ldexp(_expm1_reduced_array(r), ik) + (np.ldexp(1.0, ik) - 1.0)


def tanh_array(x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """:func:`tanh` elementwise (into ``out`` if given, which may be ``x``)."""
    x = np.asarray(x, dtype=np.float64)
    with np.errstate(all="ignore"):
        a = np.abs(x)
        e = _expm1_positive_array(np.minimum(a, 22.0) * 2.0)
        t = e / (e + 2.0)
        t[a > 22.0] = 1.0
        t = np.where(x < 0.0, -t, t)
        t = np.where((x == 0.0) | (x != x), x, t)  # ±0 and NaN as they are
    if out is None:
        return t
    out[...] = t
    return out


def sigmoid_array(s: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """:func:`sigmoid` elementwise (into ``out`` if given, which may be ``s``)."""
    s = np.asarray(s, dtype=np.float64)
    with np.errstate(all="ignore"):
        pos = s >= 0.0
        e = exp_array(np.where(pos, -s, s))
        d = 1.0 + e
        y = np.where(pos, 1.0 / d, e / d)
    if out is None:
        return y
    out[...] = y
    return out


def gauss_array(s: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """:func:`gauss` elementwise (into ``out`` if given, which may be ``s``)."""
    s = np.asarray(s, dtype=np.float64)
    return exp_array(-(s * s), out=out)


def _sin_reduced_array(r: np.ndarray, z: np.ndarray) -> np.ndarray:
    p = z * _S17
    for c in (_S15, _S13, _S11, _S9, _S7, _S5):
        p += c
        p *= z
    p += _S3
    return r + r * z * p


def _cos_reduced_array(z: np.ndarray) -> np.ndarray:
    p = z * _C18
    for c in (_C16, _C14, _C12, _C10, _C8, _C6, _C4):
        p += c
        p *= z
    p += _C2
    return 1.0 + z * p


def sincos_array(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(:func:`sin`, :func:`cos`) elementwise, with one argument reduction for both."""
    x = np.asarray(x, dtype=np.float64)
    with np.errstate(all="ignore"):
        finite = np.abs(x) <= 1e15  # False for NaN and the infinities
        xf = np.where(finite, x, 0.0)
        k = np.floor(xf * _TWO_OVER_PI + 0.5)
        t = xf - k * _PIO2_1
        w = k * _PIO2_2
        r = t - w
        r += ((t - r) - w) - (k * _PIO2_3 + k * _PIO2_3T)
        q = (k - 4.0 * np.floor(k * 0.25)).astype(np.int64)
        z = r * r
        # Both polynomials at once, as in _sin_reduced and _cos_reduced (sin's starts with a
        # 0·z + S17, exact); rows: sin's nest of z, cos's.
        zz = np.broadcast_to(z, (2, *z.shape))
        steps = _SINCOS.reshape(8, 2, *(1,) * z.ndim)
        p = zz * steps[0]
        for coefficient in steps[1:]:
            p += coefficient
            p *= zz
        p[0] += _S3
        p[1] += _C2
        s = r + r * z * p[0]
        c = 1.0 + z * p[1]
        odd = (q & 1) != 0
        sin_x = np.where(odd, c, s)
        cos_x = np.where(odd, s, c)
        np.negative(sin_x, out=sin_x, where=(q & 2) != 0)  # quadrants 2, 3
        np.negative(cos_x, out=cos_x, where=((q + 1) & 2) != 0)  # quadrants 1, 2
        sin_x[~finite] = np.nan
        cos_x[~finite] = np.nan
        return sin_x, cos_x


def sin_array(x: np.ndarray) -> np.ndarray:
    """:func:`sin` elementwise."""
    return sincos_array(x)[0]


def cos_array(x: np.ndarray) -> np.ndarray:
    """:func:`cos` elementwise."""
    return sincos_array(x)[1]


def log_array(x: np.ndarray) -> np.ndarray:
    """:func:`log` elementwise."""
    x = np.asarray(x, dtype=np.float64)
    with np.errstate(all="ignore"):
        m, e = np.frexp(x)
        low = m < _SQRT_HALF
        m = np.where(low, m + m, m)
        fe = (e - low).astype(np.float64)
        s = (m - 1.0) / (m + 1.0)
        z = s * s
        p = z * _L23
        for c in (_L21, _L19, _L17, _L15, _L13, _L11, _L9, _L7, _L5):
            p += c
            p *= z
        p += _L3
        lm = 2.0 * s + 2.0 * s * z * p
        y = fe * _LN2_HI + (lm + fe * _LN2_LO)
        y = np.where(x == np.inf, np.inf, y)
        y = np.where(x == 0.0, -np.inf, y)
        return np.where((x < 0.0) | (x != x), np.nan, y)


# -- normal random numbers -----------------------------------------------------------------


def normals_from_uniforms(u: np.ndarray) -> np.ndarray:
    """Standard normal numbers from uniform doubles in [0, 1), two per number:
    ``√(−2 ln(1 − u[2i])) · cos(2π u[2i+1])`` (Box and Muller)."""
    u = np.asarray(u, dtype=np.float64).reshape(-1, 2)
    radius = np.sqrt(-2.0 * log_array(1.0 - u[:, 0]))
    return radius * cos_array(_TWO_PI * u[:, 1])


def standard_normal(
    rng: np.random.Generator,
    size: int | tuple[int, ...] | None = None,
    out: np.ndarray | None = None,
) -> np.ndarray | float:
    """``size`` standard normal numbers from ``rng`` (a float for ``size`` None; into
    ``out``, a float64 array, if given), the same on every CPU."""
    if out is not None:
        out[...] = normals_from_uniforms(rng.random(2 * out.size)).reshape(out.shape)
        return out
    if size is None:
        return float(normals_from_uniforms(rng.random(2))[0])
    shape = (size,) if isinstance(size, int | np.integer) else tuple(size)
    n = math.prod(shape)
    return normals_from_uniforms(rng.random(2 * n)).reshape(shape)


def normal(
    rng: np.random.Generator,
    loc: float = 0.0,
    scale: float = 1.0,
    size: int | tuple[int, ...] | None = None,
) -> np.ndarray | float:
    """``loc + scale · z``, ``z`` from :func:`standard_normal` (``rng.normal``'s arguments)."""
    z = standard_normal(rng, size)
    return loc + scale * z
