"""The functions of :mod:`.fpmath` compiled by numba, for the compiled kernels.

numba compiles the very Python functions of :mod:`.fpmath` (their bytecode, with the
module's constants), each helper before its callers, so the compiled code performs the same
operations in the same order as the Python and numpy forms and gives the same bits (no
fast-math: no fused multiply-add, no reordering; the tests compare the forms).  Importing
this module imports numba: only the compiled backend does.
"""

from __future__ import annotations

import types

from numba import njit

from . import fpmath as _fp

__all__ = ["cos", "exp", "gauss", "log", "sigmoid", "sin", "tanh"]

#: The globals the compiled functions see: fpmath's constants and ``math``, then each
#: compiled function as it is made (a helper is compiled before the functions calling it).
_NAMESPACE = {k: v for k, v in vars(_fp).items() if not isinstance(v, types.FunctionType)}


def _compiled(name: str):
    f = getattr(_fp, name)
    g = types.FunctionType(f.__code__, _NAMESPACE, name, f.__defaults__)
    g.__qualname__ = f.__qualname__
    g.__module__ = f.__module__
    dispatcher = njit(cache=True, error_model="numpy")(g)
    _NAMESPACE[name] = dispatcher
    return dispatcher


_expm1_reduced = _compiled("_expm1_reduced")
exp = _compiled("exp")
_expm1_positive = _compiled("_expm1_positive")
tanh = _compiled("tanh")
sigmoid = _compiled("sigmoid")
gauss = _compiled("gauss")
_sin_reduced = _compiled("_sin_reduced")
_cos_reduced = _compiled("_cos_reduced")
_quadrant = _compiled("_quadrant")
sin = _compiled("sin")
cos = _compiled("cos")
_log_mantissa = _compiled("_log_mantissa")
log = _compiled("log")
