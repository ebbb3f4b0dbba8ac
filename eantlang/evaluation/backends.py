"""The evaluation backends: ``"compiled"`` (the numba kernel, the default) and ``"numpy"``.

The numpy backend is the fallback and the oracle the compiled one is tested against; where
the two can differ (the last bit of ``exp``/``tanh``) is documented in
:mod:`eantlang.evaluation.kernel`.  Choosing a backend imports nothing: numba is imported
only when the compiled backend first evaluates something.
"""

from __future__ import annotations

from ..errors import EantError

__all__ = ["BACKENDS", "DEFAULT_BACKEND", "BackendError", "check_backend"]

#: The backends, the default first.
BACKENDS: tuple[str, ...] = ("compiled", "numpy")

#: The backend used when none is named.
DEFAULT_BACKEND = "compiled"


class BackendError(EantError, ValueError):
    """An unknown backend name."""


def check_backend(backend: object, where: str = "backend") -> str:
    """``backend`` if it names a backend, else :class:`BackendError`."""
    if backend not in BACKENDS:
        raise BackendError(
            f"{where}: unknown backend {backend!r}; expected one of {', '.join(BACKENDS)}"
        )
    return backend  # type: ignore[return-value]
