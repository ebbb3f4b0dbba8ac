"""The same bytes with every CPU dispatcher narrowed: numpy's SIMD kernels, the C library's
variants and numba's target (see :mod:`tests.portability.narrow`).

Each test runs the same computation in two subprocesses, one in this machine's environment
and one narrowed, and compares the bytes.  A first test checks that the narrowing takes
effect (numpy's and the C library's ``tanh`` change their bits), so that the comparisons
can fail.
"""

from __future__ import annotations

import hashlib
import subprocess
import sys
from pathlib import Path

import pytest

from .narrow import narrowed_env, numpy_dispatch_targets

ROOT = Path(__file__).resolve().parents[2]
# Files that hold measurements rather than results.
MEASURED = {"timings.csv", "timings.json"}

PLATFORM_TANH = """
import hashlib, math, numpy as np
x = np.random.default_rng(0).standard_normal(100_000) * 3
print(hashlib.sha256(np.tanh(x).tobytes()).hexdigest())
print(hashlib.sha256(np.array([math.tanh(v) for v in x]).tobytes()).hexdigest())
"""

FPMATH = """
import hashlib, numpy as np
from eantlang.evaluation import fpmath, fpmath_arrays, fpmath_jit
rng = np.random.default_rng(0)
x = np.concatenate([rng.standard_normal(20_000) * 3, rng.uniform(-745, 710, 2_000)])
for name in ("exp", "tanh", "sigmoid", "gauss", "sin", "cos", "log"):
    arg = np.abs(x) if name == "log" else x
    a = getattr(fpmath_arrays, name + "_array")(arg)
    s = np.array([getattr(fpmath, name)(float(v)) for v in arg])
    j = np.array([getattr(fpmath_jit, name)(float(v)) for v in arg])
    for v in (a, s, j):
        v[np.isnan(v)] = np.nan
    print(name, *(hashlib.sha256(v.tobytes()).hexdigest()[:16] for v in (a, s, j)))
z = fpmath_arrays.standard_normal(np.random.default_rng(1), 100_000)
print("normal", hashlib.sha256(z.tobytes()).hexdigest()[:16])
"""


def _python(code: str, env: dict[str, str] | None = None) -> str:
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_the_narrowing_takes_effect():
    if not numpy_dispatch_targets():
        pytest.skip("this CPU has no SIMD kernels above numpy's baseline to narrow")
    here = _python(PLATFORM_TANH).split()
    narrowed = _python(PLATFORM_TANH, narrowed_env()).split()
    assert here[0] != narrowed[0], "NPY_DISABLE_CPU_FEATURES changed nothing"
    assert here[1] != narrowed[1], "GLIBC_TUNABLES changed nothing"


def test_fpmath_gives_the_same_bits_narrowed():
    here = _python(FPMATH)
    assert here == _python(FPMATH, narrowed_env())
    for line in here.splitlines()[:-1]:  # the three forms agree
        _, a, s, j = line.split()
        assert a == s == j, line


def _files(out: Path) -> dict[str, str]:
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(out.iterdir())
        if p.is_file() and p.name not in MEASURED
    }


RUNS = {
    "crawler": ["crawler", "--seed", "3", "--budget", "3000"],
    "crawler-numpy": ["crawler", "--seed", "4", "--budget", "1500", "--backend", "numpy"],
    "xor": ["xor", "--seed", "1", "--budget", "3000"],
    "dpole": ["dpole", "--seed", "0", "--budget", "3000"],
    "dpole-nv": ["dpole-nv", "--seed", "0", "--budget", "3000"],
}


@pytest.mark.parametrize("name", list(RUNS))
def test_a_run_writes_the_same_files_narrowed(tmp_path, name):
    outs = []
    for label, env in (("here", None), ("narrowed", narrowed_env())):
        out = tmp_path / label
        done = subprocess.run(
            [sys.executable, "-m", "eantlang", "evolve", *RUNS[name], "--out", str(out), "--quiet"],
            capture_output=True,
            text=True,
            env=env,
            cwd=ROOT,
        )
        assert done.returncode == 0, done.stderr
        outs.append((done.stdout.replace(str(out), "OUT"), _files(out)))
    assert outs[0][1] and outs[0] == outs[1]
