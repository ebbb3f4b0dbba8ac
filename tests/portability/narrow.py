"""The environment that narrows every CPU dispatcher on a result path to its baseline.

numpy's SIMD kernels (``NPY_DISABLE_CPU_FEATURES``: every dispatch target this CPU has),
the C library's variants (``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX`` and the
AVX-512 ones) and numba's target (``NUMBA_CPU_NAME=generic``).  OpenBLAS's kernel
(``OPENBLAS_CORETYPE``) is left alone: nothing on a result path calls BLAS (a test checks),
and this machine sets it on purpose.
"""

from __future__ import annotations

import os

GLIBC_HWCAPS = (
    "-AVX2,-FMA,-AVX,-AVX512F,-AVX512CD,-AVX512BW,-AVX512DQ,-AVX512VL,-AVX512_FP16,-AVX_VNNI"
)


def numpy_dispatch_targets() -> list[str]:
    """The dispatch targets numpy runs on this CPU (the ``current`` kernel of each of its
    dispatched functions, the baseline left out): what ``NPY_DISABLE_CPU_FEATURES`` names."""
    try:
        from numpy._core import _multiarray_umath as m
    except ImportError:  # numpy 1.x
        from numpy.core import _multiarray_umath as m

    info = getattr(m, "__cpu_targets_info__", None)
    if not info:  # numpy 1.x: the dispatch targets the CPU has
        return [t for t in m.__cpu_dispatch__ if m.__cpu_features__.get(t)]
    current: set[str] = set()

    def walk(node) -> None:
        if isinstance(node, dict):
            if isinstance(node.get("current"), str):
                current.add(node["current"])
            for value in node.values():
                walk(value)

    walk(info)
    return sorted(t for t in current if not t.startswith("baseline"))


def narrowed_env() -> dict[str, str]:
    env = dict(os.environ)
    env["NPY_DISABLE_CPU_FEATURES"] = " ".join(numpy_dispatch_targets())
    env["GLIBC_TUNABLES"] = "glibc.cpu.hwcaps=" + GLIBC_HWCAPS
    env["NUMBA_CPU_NAME"] = "generic"
    return env
