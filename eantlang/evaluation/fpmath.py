"""The transcendental functions of every result path, with the same bits on every CPU.

numpy picks its SIMD kernels for ``exp``, ``tanh``, ``log`` ... by the CPU it runs on
(AVX-512, AVX2 or the baseline), the C library picks its ``exp``, ``log``, ``sin``, ``cos``,
``expm1`` (behind ``tanh``) by CPU feature too (glibc's FMA variants), and numpy's normal
sampler calls the C library's ``log1p`` and ``exp``.  Measured on one machine over two
million random arguments, the C library's variants differ in the last bit for 0.03–0.07 %
of them (``tanh``, ``exp``, ``sin``, ``log1p``), numpy's kernels for ``exp`` and ``tanh`` for
5 % and 19 %.  Any such bit changes an evolution run from then on.

The functions here use nothing but IEEE-754 double arithmetic — ``+ - * /``, comparisons,
``floor`` and exact scaling by powers of two (``ldexp``/``frexp``), all of which every
x86-64 CPU (and every IEEE machine without extended precision) computes to the same bits —
so each gives the same result everywhere.  Each exists in three forms with one algorithm:

- the scalar functions (:func:`exp`, :func:`tanh`, :func:`sigmoid`, :func:`gauss`,
  :func:`sin`, :func:`cos`, :func:`log`) are plain Python, and are also what the compiled
  kernels compile (numba compiles these very functions: no fast-math, so no fused
  multiply-add and no reordering);
- the array functions (:func:`exp_array`, :func:`tanh_array`, ...) apply the same steps
  elementwise with numpy, whose elementwise ``+ - * /`` are exact IEEE operations whatever
  SIMD kernel runs them.

The tests compare the three forms bit for bit, and the suite runs a second time with
numpy's, the C library's and numba's CPU dispatch narrowed to give the same files.

Accuracy: within 1–2 ulp of the true value over the whole range (checked against
``math``'s functions in the tests; ``sin``/``cos`` for |x| < 8·10^5, beyond which the
argument reduction is coarser but still deterministic).  Range reduction: ``exp`` by
ln 2 and ``sin``/``cos`` by π/2 in Cody and Waite's manner (the multiple of the constant
split into parts whose products are exact), then Taylor polynomials of enough terms for
double precision on the reduced interval; ``log`` through ``atanh`` of ``(m−1)/(m+1)``.

Normal random numbers (:func:`standard_normal`, :func:`normal`) come from the generator's
uniform doubles (exact integer arithmetic) by Box and Muller's transform with these
functions, two uniforms per number, so a draw of ``a + b`` numbers equals a draw of ``a``
then one of ``b``.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

__all__ = [
    "cos",
    "cos_array",
    "exp",
    "exp_array",
    "gauss",
    "gauss_array",
    "log",
    "log_array",
    "normal",
    "normals_from_uniforms",
    "sigmoid",
    "sigmoid_array",
    "sin",
    "sin_array",
    "sincos_array",
    "standard_normal",
    "tanh",
    "tanh_array",
]


def _inverse_factorial(n: int) -> float:
    return float(Fraction(1, math.factorial(n)))  # correctly rounded


# exp: x = k·ln2 + r, |r| <= ln2/2; ln2 = LN2_HI + LN2_LO with LN2_HI of 32 significant
# bits, so k·LN2_HI is exact for |k| < 2^21.
_INV_LN2 = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_EXP_MAX = 709.782712893384  # above: overflow
_EXP_MIN = -745.1332191019412  # below: underflow to 0
# expm1(r) = r + r²/2! + ... + r^13/13!  (|r| <= 0.347: the next term is below 2^-56·r)
_E2, _E3, _E4, _E5, _E6, _E7, _E8, _E9, _E10, _E11, _E12, _E13 = (
    _inverse_factorial(n) for n in range(2, 14)
)

# sin/cos: x = k·π/2 + r, |r| <= π/4; π/2 = P1 + P2 + P3 + P3T, the first three of 33 bits
# (k·P is exact for |k| < 2^20).
_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624871116645580e-21
_PIO2_3T = 8.47842766036889956997e-32
# sin r = r + r·z·(S3 + z·(S5 + ...)), cos r = 1 + z·(C2 + z·(C4 + ...)), z = r², to r^17/r^18.
_S3, _S5, _S7, _S9, _S11, _S13, _S15, _S17 = (
    (-1.0 if (n // 2) % 2 else 1.0) * _inverse_factorial(n) for n in range(3, 18, 2)
)
_C2, _C4, _C6, _C8, _C10, _C12, _C14, _C16, _C18 = (
    (-1.0 if (n // 2) % 2 else 1.0) * _inverse_factorial(n) for n in range(2, 19, 2)
)

# log: x = 2^e·m, m in [√2/2, √2); log m = 2·atanh(s), s = (m−1)/(m+1), |s| <= 0.1716:
# 2s·(1 + s²/3 + s⁴/5 + ... + s^22/23).
_SQRT_HALF = 0.7071067811865476
_L3, _L5, _L7, _L9, _L11, _L13, _L15, _L17, _L19, _L21, _L23 = (
    float(Fraction(1, n)) for n in range(3, 24, 2)
)

_TWO_PI = 6.283185307179586
# The two nests of sincos_array side by side (a column per step), sin's led by a 0.
_SINCOS = np.array(
    [[0.0, _S17, _S15, _S13, _S11, _S9, _S7, _S5], [_C18, _C16, _C14, _C12, _C10, _C8, _C6, _C4]]
).T


# -- scalar forms (also compiled by numba) -----------------------------------------------


def _expm1_reduced(r: float) -> float:
    return r + r * r * (
        0.5
        + r
        * (
            _E3
            + r
            * (
                _E4
                + r
                * (
                    _E5
                    + r
                    * (
                        _E6
                        + r
                        * (
                            _E7
                            + r
                            * (_E8 + r * (_E9 + r * (_E10 + r * (_E11 + r * (_E12 + r * _E13)))))
                        )
                    )
                )
            )
        )
    )


def exp(x: float) -> float:
    """e^x: 0 below −745.13, ``inf`` above 709.78, NaN for NaN."""
    if x != x:
        return x
    if x > _EXP_MAX:
        return math.inf
    if x < _EXP_MIN:
        return 0.0
    k = math.floor(x * _INV_LN2 + 0.5)
    r = (x - k * _LN2_HI) - k * _LN2_LO
    y = 1.0 + _expm1_reduced(r)
    ik = int(k)
    if ik > 1023:
        return math.ldexp(y, ik - 1) * 2.0
    return math.ldexp(y, ik)


def _expm1_positive(x: float) -> float:
    """e^x − 1 for 0 <= x <= 44 (tanh's argument), accurate near 0."""
    if x <= 0.34657359027997264:
        return _expm1_reduced(x)
    k = math.floor(x * _INV_LN2 + 0.5)
    r = (x - k * _LN2_HI) - k * _LN2_LO
    ik = int(k)
    return math.ldexp(_expm1_reduced(r), ik) + (math.ldexp(1.0, ik) - 1.0)


def tanh(x: float) -> float:
    """tanh x = E/(E + 2), E = e^(2|x|) − 1, with the sign of x (±1 beyond |x| > 22)."""
    if x != x or x == 0.0:
        return x
    a = -x if x < 0.0 else x
    if a > 22.0:
        t = 1.0
    else:
        e = _expm1_positive(a + a)
        t = e / (e + 2.0)
    return -t if x < 0.0 else t


def sigmoid(s: float) -> float:
    """1/(1 + e^−s), as 1/(1 + e) for s >= 0 and e/(1 + e) below, e = e^−|s| (no overflow;
    NaN stays NaN)."""
    e = exp(-s if s >= 0.0 else s)
    if s >= 0.0:
        return 1.0 / (1.0 + e)
    return e / (1.0 + e)


def gauss(s: float) -> float:
    """e^(−s²)."""
    return exp(-(s * s))


def _sin_reduced(r: float) -> float:
    z = r * r
    return r + r * z * (
        _S3 + z * (_S5 + z * (_S7 + z * (_S9 + z * (_S11 + z * (_S13 + z * (_S15 + z * _S17))))))
    )


def _cos_reduced(r: float) -> float:
    z = r * r
    return 1.0 + z * (
        _C2
        + z
        * (
            _C4
            + z * (_C6 + z * (_C8 + z * (_C10 + z * (_C12 + z * (_C14 + z * (_C16 + z * _C18))))))
        )
    )


def _quadrant(x: float) -> tuple[int, float]:
    k = math.floor(x * _TWO_OVER_PI + 0.5)
    t = x - k * _PIO2_1  # exact
    w = k * _PIO2_2  # exact
    r = t - w
    r = r + (((t - r) - w) - (k * _PIO2_3 + k * _PIO2_3T))  # the rounding of t − w kept
    return int(k - 4.0 * math.floor(k * 0.25)), r


def sin(x: float) -> float:
    """sin x (NaN for NaN, infinities and |x| > 10^15)."""
    if not -1e15 <= x <= 1e15:
        return math.nan
    q, r = _quadrant(x)
    if q == 0:
        return _sin_reduced(r)
    if q == 1:
        return _cos_reduced(r)
    if q == 2:
        return -_sin_reduced(r)
    return -_cos_reduced(r)


def cos(x: float) -> float:
    """cos x (NaN for NaN, infinities and |x| > 10^15)."""
    if not -1e15 <= x <= 1e15:
        return math.nan
    q, r = _quadrant(x)
    if q == 0:
        return _cos_reduced(r)
    if q == 1:
        return -_sin_reduced(r)
    if q == 2:
        return -_cos_reduced(r)
    return _sin_reduced(r)


def _log_mantissa(m: float) -> float:
    s = (m - 1.0) / (m + 1.0)
    z = s * s
    return 2.0 * s + 2.0 * s * z * (
        _L3
        + z
        * (
            _L5
            + z
            * (
                _L7
                + z
                * (
                    _L9
                    + z
                    * (
                        _L11
                        + z * (_L13 + z * (_L15 + z * (_L17 + z * (_L19 + z * (_L21 + z * _L23)))))
                    )
                )
            )
        )
    )


def log(x: float) -> float:
    """ln x: −inf at 0, NaN below 0 and for NaN, ``inf`` at ``inf``."""
    if x != x or x < 0.0:
        return math.nan
    if x == 0.0:
        return -math.inf
    if x == math.inf:
        return x
    m, e = math.frexp(x)  # m in [0.5, 1)
    if m < _SQRT_HALF:
        m = m + m
        e -= 1
    fe = float(e)
    return fe * _LN2_HI + (_log_mantissa(m) + fe * _LN2_LO)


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
        ik = k.astype(np.int64) if k.ndim else np.int64(k)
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
