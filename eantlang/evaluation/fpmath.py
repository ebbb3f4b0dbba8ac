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
- the array functions (:mod:`.fpmath_arrays`: ``exp_array``, ``tanh_array``, ...) apply
  the same steps elementwise with numpy, whose elementwise ``+ - * /`` are exact IEEE
  operations whatever SIMD kernel runs them.

The tests compare the three forms bit for bit, and the suite runs a second time with
numpy's, the C library's and numba's CPU dispatch narrowed to give the same files.

Accuracy: within 1–2 ulp of the true value over the whole range (checked against
``math``'s functions in the tests; ``sin``/``cos`` for |x| < 8·10^5, beyond which the
argument reduction is coarser but still deterministic).  Range reduction: ``exp`` by
ln 2 and ``sin``/``cos`` by π/2 in Cody and Waite's manner (the multiple of the constant
split into parts whose products are exact), then Taylor polynomials of enough terms for
double precision on the reduced interval; ``log`` through ``atanh`` of ``(m−1)/(m+1)``.

Normal random numbers (:mod:`.fpmath_arrays`: ``standard_normal``, ``normal``) come from
the generator's uniform doubles (exact integer arithmetic) by Box and Muller's transform with these
functions, two uniforms per number, so a draw of ``a + b`` numbers equals a draw of ``a``
then one of ``b``.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

__all__ = [
    "cos",
    "exp",
    "gauss",
    "log",
    "sigmoid",
    "sin",
    "tanh",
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
