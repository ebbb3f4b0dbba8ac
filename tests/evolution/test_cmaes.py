"""The project's CMA-ES (eantlang.evolution.strategies.cmaes): the same bytes for the same
seed, in a process whose numpy, C library and numba are narrowed to other CPU kernels too,
no BLAS or LAPACK call, its numpy and numba eigendecompositions giving the same run,
convergence on the classic test functions in the literature's numbers of evaluations, the
stop criteria, NaN fitness, one weight, and its state (JSON and pickle) continuing bit for
bit.  The eigendecomposition itself: test_eigen.py."""

from __future__ import annotations

import ast
import functools
import hashlib
import json
import math
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eantlang.evolution import EvolutionConfig, seeding
from eantlang.evolution.strategies import cmaes as cmaes_module
from eantlang.evolution.strategies import cmaes_lambda, eigen
from eantlang.evolution.strategies.carried import CarriedCMAES
from eantlang.evolution.strategies.cmaes import CMAES, default_popsize

ROOT = Path(__file__).resolve().parents[2]
STRATEGIES = ROOT / "eantlang" / "evolution" / "strategies"

#: numpy's SIMD kernels, the C library's FMA variants and numba's target narrowed to the
#: baseline (OPENBLAS_* stay as this machine sets them: the module calls no BLAS, below).
NARROW = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL",
    "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX,-AVX512F",
    "NUMBA_CPU_NAME": "generic",
}


def sphere(x: np.ndarray) -> np.ndarray:
    return np.sum(x * x, axis=1)


def ellipsoid(x: np.ndarray) -> np.ndarray:
    n = x.shape[1]
    c = np.array([10.0 ** (6.0 * i / (n - 1)) for i in range(n)])  # condition 10^6
    return np.sum(c * x * x, axis=1)


def rosenbrock(x: np.ndarray) -> np.ndarray:
    a, b = x[:, :-1], x[:, 1:]
    return np.sum(100.0 * (b - a * a) ** 2 + (1.0 - a) ** 2, axis=1)


def minimise(f, x0, sigma0, seed, *, target=1e-10, budget=50_000, **kw) -> int | None:
    """Evaluations until a candidate's f is below ``target`` (None: not within budget)."""
    es = CMAES(np.asarray(x0, dtype=float), sigma0, np.random.default_rng(seed), **kw)
    used = 0
    while used < budget:
        x = es.ask()
        v = f(x)
        used += len(x)
        if v.min() < target:
            return used
        es.tell(-v)  # CMA-ES maximises fitness
    return None


def digest(es: CMAES, generations: int, f=sphere) -> str:
    """The SHA-256 of every candidate asked and the final state of ``generations``."""
    h = hashlib.sha256()
    for _ in range(generations):
        x = es.ask()
        h.update(x.tobytes())
        es.tell(-f(x - 1.0))
    for a in (es.mean, es.C, es.B, es.D, es.pc, es.ps, np.array([es.sigma])):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


# -- bit for bit ---------------------------------------------------------------------------

_DIGEST_SCRIPT = """
import sys, functools, hashlib
import numpy as np
sys.path.insert(0, {tests!r})
from test_cmaes import digest
from eantlang.evolution.strategies import cmaes, eigen
from eantlang.evolution.strategies.cmaes import CMAES
out = []
for compiled in (False, True):
    cmaes.symmetric_eigen = functools.partial(eigen.symmetric_eigen, compiled=compiled)
    es = CMAES(np.zeros(12), 0.5, np.random.default_rng(2024))
    out.append(digest(es, 60))
print(" ".join(out))
"""


def _digests_in_subprocess(extra_env: dict[str, str]) -> list[str]:
    env = {k: v for k, v in os.environ.items() if k not in NARROW} | extra_env
    script = _DIGEST_SCRIPT.format(tests=str(Path(__file__).parent))
    out = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
    )
    return out.stdout.split()


#: The digest of :data:`_DIGEST_SCRIPT`'s run (12 weights, 60 generations, seed 2024): the
#: same on every x86-64 machine, so a machine that computes another one breaks the promise;
#: it changes only with the algorithm (then set it anew).
GOLDEN = "274bb04e083d247cf5eb44d71157a690773ddb8ba37c330eee24f45632d11bb0"


def test_the_same_seed_gives_the_same_bytes():
    a = digest(CMAES(np.zeros(7), 1.0, np.random.default_rng(5), popsize=12), 40)
    b = digest(CMAES(np.zeros(7), 1.0, np.random.default_rng(5), popsize=12), 40)
    c = digest(CMAES(np.zeros(7), 1.0, np.random.default_rng(6), popsize=12), 40)
    assert a == b != c


def test_a_cma_es_run_is_the_same_bytes_under_narrowed_cpu_dispatch():
    plain = _digests_in_subprocess({})
    narrowed = _digests_in_subprocess(NARROW)
    assert len(plain) == 2 and plain[0] == plain[1]  # the numpy and numba Jacobi agree
    assert narrowed == plain
    assert plain[0] == GOLDEN  # and this machine computes what every other one does


def test_the_numpy_and_numba_eigen_forms_give_the_same_bits_in_a_run(monkeypatch):
    pytest.importorskip("numba")
    runs = []
    for compiled in (False, True):
        form = functools.partial(eigen.symmetric_eigen, compiled=compiled)
        monkeypatch.setattr(cmaes_module, "symmetric_eigen", form)
        runs.append(digest(CMAES(np.zeros(20), 0.3, np.random.default_rng(1)), 30, rosenbrock))
    assert runs[0] == runs[1]


_FORBIDDEN_NAMES = {"dot", "vdot", "matmul", "linalg", "einsum", "tensordot", "inner", "kron"}
# Transcendentals and normal samplers that are not fpmath's or fpmath_arrays' (CPU-dependent bits).
_FORBIDDEN_CALLS = {
    "exp", "expm1", "log", "log1p", "log2", "log10", "power", "pow", "tanh", "sin", "cos",
    "standard_normal", "normal", "multivariate_normal",
}  # fmt: skip


@pytest.mark.parametrize("name", ["cmaes.py", "eigen.py"])
def test_the_module_calls_no_blas_and_no_cpu_dependent_function(name):
    tree = ast.parse((STRATEGIES / name).read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.MatMult | ast.Pow):
            found.append(f"line {node.lineno}: {type(node.op).__name__}")
        if isinstance(node, ast.AugAssign) and isinstance(node.op, ast.MatMult | ast.Pow):
            found.append(f"line {node.lineno}: {type(node.op).__name__}=")
        if isinstance(node, ast.Attribute | ast.Name):
            ident = node.attr if isinstance(node, ast.Attribute) else node.id
            if ident in _FORBIDDEN_NAMES:
                found.append(f"line {node.lineno}: {ident}")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            owner = node.func.value
            if node.func.attr in _FORBIDDEN_CALLS and not (
                isinstance(owner, ast.Name) and owner.id in ("fpmath", "fpmath_arrays")
            ):
                found.append(f"line {node.lineno}: {ast.unparse(node.func)}")
    assert not found, f"{name}: {found}"


def test_a_run_calls_no_blas(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("BLAS or LAPACK called")

    for owner, attr in (
        (np, "dot"),
        (np, "matmul"),
        (np, "einsum"),
        (np, "inner"),
        (np, "tensordot"),
        (np, "vdot"),
        (np.linalg, "eigh"),
        (np.linalg, "eig"),
        (np.linalg, "svd"),
        (np.linalg, "cholesky"),
        (np.linalg, "inv"),
        (np.linalg, "solve"),
    ):
        monkeypatch.setattr(owner, attr, refuse)
    for compiled in (False, True):
        form = functools.partial(eigen.symmetric_eigen, compiled=compiled)
        monkeypatch.setattr(cmaes_module, "symmetric_eigen", form)
        assert minimise(ellipsoid, np.full(6, 2.0), 1.0, 0, target=1e-8) is not None


# -- convergence ------------------------------------------------------------------------------
# In 10-D to f < 1e-10 with the default population of 10, pycma 4.6 (means of 20 runs,
# docs/evolution.md, "The CMA-ES"): sphere 1,780, ellipsoid (condition 10^6) 4,421,
# Rosenbrock 5,449; without active CMA 1,762, 6,050 and 6,178.  Hansen's tutorial's figures
# are of the same size.


@pytest.mark.parametrize(
    ("f", "x0", "sigma0", "active", "most"),
    [
        (sphere, 3.0, 1.0, True, 2_000),
        (ellipsoid, 3.0, 1.0, True, 5_000),
        (rosenbrock, 0.0, 0.5, True, 6_200),
        (ellipsoid, 3.0, 1.0, False, 6_800),
    ],
    ids=["sphere", "ellipsoid", "rosenbrock", "ellipsoid-passive"],
)
def test_it_converges_in_the_literatures_numbers_of_evaluations(f, x0, sigma0, active, most):
    used = [minimise(f, np.full(10, x0), sigma0, seed, active=active) for seed in range(4)]
    assert None not in used, used
    assert np.mean(used) <= most, used


def test_one_weight_is_a_cma_es_too():
    es = CMAES(np.array([5.0]), 1.0, np.random.default_rng(0))
    assert es.popsize == 4 and es.n == 1
    assert minimise(sphere, [5.0], 1.0, 0, target=1e-12) < 400


# -- stop criteria, NaN, bad input ----------------------------------------------------------


def _run_until_stopped(es: CMAES, f, generations: int = 5_000) -> int:
    for g in range(generations):
        if es.stopped():
            return g
        x = es.ask()
        es.tell(-f(x))
    return generations


def test_stopping_on_a_solved_sphere_stops_by_tolfun_or_tolx():
    es = CMAES(np.full(5, 2.0), 1.0, np.random.default_rng(3), stopping=True)
    g = _run_until_stopped(es, sphere)
    assert es.stop_reason in {"tolfun", "tolx"} and g < 2_000
    assert np.abs(es.mean).max() < 1e-5


def test_flat_fitness_stops_a_stopping_run_only():
    def flat(x):
        return np.zeros(len(x))

    es = CMAES(np.zeros(4), 1.0, np.random.default_rng(0), stopping=True)
    assert _run_until_stopped(es, flat) == 2 and es.stop_reason == "tolflatfitness"
    endless = CMAES(np.zeros(4), 1.0, np.random.default_rng(0))
    assert _run_until_stopped(endless, flat, 50) == 50 and endless.stop_reason is not None


def test_an_ill_conditioned_covariance_stops_a_stopping_run_and_is_lifted():
    es = CMAES(np.zeros(3), 1.0, np.random.default_rng(0), stopping=True)
    es.C = np.diag([1.0, 1e-16, 1e-3])
    es._decompose()
    assert es.stop_reason == "tolconditioncov" and es.stopped()
    assert es.D.min() ** 2 >= 0.99e-14 and np.isfinite(es.C).all()
    x = es.ask()
    es.tell(-sphere(x))
    assert np.isfinite(es.C).all()


def test_without_stopping_nothing_stops_a_run():
    es = CMAES(np.full(3, 1.0), 1.0, np.random.default_rng(1))
    assert _run_until_stopped(es, sphere, 400) == 400
    assert es.stop_reason in {"tolfun", "tolx", "noeffectcoord", "tolconditioncov"}


def test_nan_fitness_is_the_worst():
    es = CMAES(np.zeros(4), 1.0, np.random.default_rng(0), popsize=8)
    x = es.ask()
    f = -sphere(x - 1.0)
    f[::2] = np.nan  # half the candidates are broken controllers
    es.tell(f)
    other = CMAES(np.zeros(4), 1.0, np.random.default_rng(0), popsize=8)
    same = other.ask()
    g = f.copy()
    g[::2] = -1e300  # worse than every finite value: the same ranking
    other.tell(g)
    assert np.array_equal(same, x) and np.array_equal(es.mean, other.mean)
    assert np.array_equal(es.C, other.C) and es.sigma == other.sigma
    es.ask()
    es.tell(np.full(8, np.nan))  # all broken: still a finite state
    assert np.isfinite(es.mean).all() and np.isfinite(es.C).all() and es.sigma > 0


@pytest.mark.parametrize(
    ("args", "kwargs", "says"),
    [
        ((np.zeros(0), 1.0), {}, "non-empty"),
        ((np.array([np.nan, 0.0]), 1.0), {}, "finite"),
        ((np.zeros(2), 0.0), {}, "sigma0"),
        ((np.zeros(2), math.inf), {}, "sigma0"),
        ((np.zeros(2), 1.0), {"popsize": 1}, "population"),
    ],
)
def test_bad_arguments_are_refused(args, kwargs, says):
    with pytest.raises(ValueError, match=says):
        CMAES(*args, np.random.default_rng(0), **kwargs)


def test_tell_wants_one_value_per_candidate():
    es = CMAES(np.zeros(3), 1.0, np.random.default_rng(0))
    with pytest.raises(AssertionError, match="before ask"):
        es.tell(np.zeros(es.popsize))
    es.ask()
    with pytest.raises(ValueError, match="expected"):
        es.tell(np.zeros(es.popsize + 1))


def test_the_default_population_is_the_configs():
    config = EvolutionConfig()
    assert [default_popsize(n) for n in range(1, 300)] == [
        cmaes_lambda(config, n) for n in range(1, 300)
    ]


# -- state ----------------------------------------------------------------------------------


def test_its_json_state_continues_bit_for_bit():
    es = CMAES(np.zeros(6), 0.7, np.random.default_rng(9), popsize=9, stopping=True)
    for _ in range(25):
        x = es.ask()
        es.tell(-rosenbrock(x))
    text = json.dumps(es.to_json(), allow_nan=False)
    again = CMAES.from_json(json.loads(text), np.random.default_rng(10))
    es.rebind(np.random.default_rng(10))
    assert digest(again, 20) == digest(es, 20)
    fresh = CMAES.from_json({"mean": [1.0, 2.0], "sigma": 0.5}, np.random.default_rng(0))
    assert fresh.mean.tolist() == [1.0, 2.0] and fresh.sigma == 0.5 and fresh.generation == 0
    with pytest.raises(ValueError, match="sigma"):
        CMAES.from_json({"mean": [1.0], "sigma": -1.0}, np.random.default_rng(0))
    bad = json.loads(text) | {"D": [1.0]}
    with pytest.raises(ValueError, match="D"):
        CMAES.from_json(bad, np.random.default_rng(0))
    partial = {k: v for k, v in json.loads(text).items() if k != "ps"}
    with pytest.raises(ValueError, match="ps missing"):
        CMAES.from_json(partial, np.random.default_rng(0))


def test_a_pickled_cma_es_continues_bit_for_bit():
    es = CMAES(np.zeros(5), 1.0, np.random.default_rng(4))
    for _ in range(10):
        x = es.ask()
        es.tell(-sphere(x))
    twin = pickle.loads(pickle.dumps(es))
    assert digest(twin, 10) == digest(es, 10)


def test_a_carried_cma_es_of_one_weight_replays():
    carried = CarriedCMAES(np.array([0.5]), 1.0, 4)
    s = carried.strategy((1, 0, 0, 0), seeding.generator((1, 0, 0, 0), 0))
    for _ in range(3):
        x = s.ask()
        s.tell(-sphere(x - 2.0))
    rebuilt = CarriedCMAES.from_json(json.loads(json.dumps(carried.to_json())))
    nxt = carried.strategy((1, 0, 1, 0), seeding.generator((1, 0, 1, 0), 0)).ask()
    again = rebuilt.strategy((1, 0, 1, 0), seeding.generator((1, 0, 1, 0), 0)).ask()
    assert np.array_equal(nxt, again)
