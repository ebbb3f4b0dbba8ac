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
    """numpy's dispatch targets that this CPU supports (what numpy would pick)."""
    from numpy._core import _multiarray_umath as m  # numpy >= 2; 1.x: numpy.core

    targets = m.__cpu_dispatch__
    features = m.__cpu_features__
    info = getattr(m, "__cpu_targets_info__", {})
    have = []
    for t in targets:
        if t in features:
            if features[t]:
                have.append(t)
        else:  # a group name (X86_V3, X86_V4, AVX512_ICL ...): its own check
            have.append(t)
    return have if have else list(info)


def narrowed_env() -> dict[str, str]:
    env = dict(os.environ)
    env["NPY_DISABLE_CPU_FEATURES"] = " ".join(numpy_dispatch_targets())
    env["GLIBC_TUNABLES"] = "glibc.cpu.hwcaps=" + GLIBC_HWCAPS
    env["NUMBA_CPU_NAME"] = "generic"
    return env
