"""CMA-ES, the project's own: EANT2's exploitation (Siebel & Sommer 2007, §5.2), the same
bytes on every x86-64 CPU.

The (μ/μ_w, λ)-CMA-ES of Hansen's tutorial (N. Hansen, "The CMA Evolution Strategy: A
Tutorial", arXiv:1604.00772, 2016/2023) with its default parameters, written from the
algorithm.  For ``n`` weights and population ``λ`` (default ``4 + ⌊3 ln n⌋``):

- weights: ``μ = ⌊λ/2⌋``, ``w'_i = ln((λ+1)/2) − ln i`` for the ranks ``i = 1 … λ``;
  the μ best get ``w_i = w'_i/Σ_{j≤μ} w'_j`` (summing to 1), ``μ_eff = (Σw'⁺)²/Σw'⁺²``;
  the others (active CMA) ``w_i = α·w'_i/Σ_{j>μ}|w'_j|`` with
  ``α = min(1 + c_1/c_μ, 1 + 2μ_eff⁻/(μ_eff + 2), (1 − c_1 − c_μ)/(n·c_μ))``
  (``μ_eff⁻`` as ``μ_eff`` over the negative ones), or 0 with ``active=False``;
- step size: ``c_σ = (μ_eff + 2)/(n + μ_eff + 5)``,
  ``d_σ = 1 + 2·max(0, √((μ_eff − 1)/(n + 1)) − 1) + c_σ``;
- covariance: ``c_c = (4 + μ_eff/n)/(n + 4 + 2μ_eff/n)``, ``c_1 = 2/((n + 1.3)² + μ_eff)``,
  ``c_μ = min(1 − c_1, 2(1/4 + μ_eff + 1/μ_eff − 2)/((n + 2)² + μ_eff))``, learning rate
  of the mean ``c_m = 1``;
- a generation samples ``z_k ~ N(0, I)``, ``y_k = B·D·z_k``, ``x_k = m + σ·y_k``; after the
  ranking (higher fitness first, NaN the worst, ties in sampling order),
  ``⟨y⟩ = Σ_{i≤μ} w_i y_i:λ``; ``m ← m + σ⟨y⟩``;
  ``p_σ ← (1 − c_σ)p_σ + √(c_σ(2 − c_σ)μ_eff)·B⟨z⟩`` (``B⟨z⟩ = C^(−1/2)⟨y⟩``);
  ``h_σ = [‖p_σ‖/√(1 − (1 − c_σ)^(2(g+1))) < (1.4 + 2/(n + 1))·E‖N(0, I)‖]``,
  ``E‖N(0, I)‖ ≈ √n·(1 − 1/(4n) + 1/(21n²))``;
  ``p_c ← (1 − c_c)p_c + h_σ√(c_c(2 − c_c)μ_eff)·⟨y⟩``;
  ``C ← (1 + c_1δ(h_σ) − c_1 − c_μ Σ_{i≤λ} w_i)·C + c_1 p_c p_cᵀ + c_μ Σ_{i≤λ} w°_i y_i:λ
  y_i:λᵀ``, ``w°_i = w_i`` for ``w_i ≥ 0``, else ``w_i·n/‖C^(−1/2) y_i:λ‖²``
  (``= w_i·n/‖z_i:λ‖²``), ``δ(h_σ) = (1 − h_σ)c_c(2 − c_c)``;
  ``σ ← σ·exp((c_σ/d_σ)(‖p_σ‖/E‖N(0, I)‖ − 1))``;
- the eigendecomposition ``C = B·D²·Bᵀ`` is updated lazily, when more than
  ``λ/((c_1 + c_μ)·n·10)`` evaluations have passed since the last one (every generation
  for small n), by the project's own cyclic Jacobi routine (:mod:`.eigen`).

Every number comes from IEEE-754 ``+ − × ÷`` and ``√`` alone, which every x86-64 CPU rounds
the same: exp and log through :mod:`eantlang.evaluation.fpmath`, the normal samples from
the job's own ``numpy.random.Generator`` through :func:`~eantlang.evaluation.fpmath.
standard_normal` (Box–Muller from its uniform doubles), matrix–vector and matrix–matrix
products as elementwise products summed along an axis with ``np.sum`` (pairwise, in an
order fixed by the shapes) or in a Python loop in index order, and no BLAS or LAPACK call
(``@``, ``np.dot``, ``np.linalg``), whose kernels are picked by the CPU.  So a run is the
same bit for bit in threads, processes, any number of workers and on any machine.

Not done (pycma does): boundary and noise handling, mirrored sampling, restarts
(IPOP/BIPOP: the callers restart), separable or diagonal variants, and pycma 4.6's own
departures from the tutorial: its ``c_σ = (μ_eff + 2)/(n + μ_eff + 3)`` and a larger ``d_σ``
for a large population (μ_eff of the order of n; a slower step-size change).

``stopping=True`` keeps these stop criteria, checked after each :meth:`CMAES.tell`
(pycma's of the same names and defaults; :attr:`CMAES.stop_reason` names the first met):

- ``tolx``: every ``σ·√C_ii`` and every ``σ·|p_c,i|`` below 1e-11;
- ``tolfun``: the best fitness of each of the last ``10 + ⌈30n/λ⌉`` generations and all of
  the last generation's within a range below 1e-11;
- ``tolflatfitness``: two generations in a row whose best fitness equals the one at three
  quarters of the ranking (NaN equals NaN here);
- ``tolconditioncov``: the condition number of C above 1e14;
- ``tolupsigma``: ``σ·√(largest eigenvalue of C)`` above 1e20·σ0 (divergence);
- ``noeffectcoord``: a coordinate of the mean unchanged by adding ``0.2σ√C_ii``;
- ``numerical``: C is no longer finite.

pycma's ``tolstagnation``, ``tolfacupx``, ``noeffectaxis`` and ``maxiter`` are not kept: the
callers' budgets and restart windows end a stuck run.  Without ``stopping`` nothing stops a
run (the engine's schedule ends a phase).  An ill-conditioned C (condition above 1e14) gets
``(λ_max/1e14 − λ_min)`` added to its diagonal, so that a run goes on with a usable one.

State (:meth:`CMAES.to_json`, between a tell and the next ask): everything — mean, step
size, covariance, its eigendecomposition, the paths, the counters and the stop criteria's
history — so :meth:`CMAES.from_json` continues bit for bit; a dict with only ``mean`` and
``sigma`` starts afresh there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...evaluation import fpmath, fpmath_arrays
from ...limits import MAX_STEP_SIZE
from ..checks import STEP_BOUND, Flag, Int, Number, check_fields, fail, param
from ..trials import rank
from .base import Config, Strategy, as_matrix
from .eigen import symmetric_eigen
from .side_by_side import SideBySide

__all__ = ["CMAES", "CMAESParameters", "default_popsize"]


@dataclass(frozen=True, slots=True)
class CMAESParameters:
    """CMA-ES' parameters in EANT2 (Siebel & Sommer §5.2), fields of ``EvolutionConfig``.

    - ``cmaes_popsize``: offspring per generation; None: the task's choice, else CMA-ES'
      default ``4 + 3 ln n``.
    - ``cmaes_sigma0``: the initial step size of each exploitation phase (None: the task's
      choice, else its weight scale; the grids are in ``docs/evolution.md``).
    - ``cmaes_runs``: CMA-ES instances per structure and exploitation phase, run as one:
      the first from the structure's weights, the others from them plus ``N(0,
      cmaes_sigma0²)`` noise; every generation asks each for its population (the trials in
      run order) and the structure keeps the best weights of all.  Default 1.
    - ``cmaes_carry``: a structure's CMA-ES carries on from phase to phase (and a child that
      copies its parent's structure continues a copy of it) instead of starting afresh from
      its weights (:mod:`eantlang.evolution.strategies.carried`); needs ``cmaes_runs`` 1.
      None: the task's choice, else False.
    """

    cmaes_popsize: int | None = param(None, Int(2), generation=True, task=None)
    cmaes_sigma0: float | None = param(
        None, Number(high=MAX_STEP_SIZE, why=STEP_BOUND), scale=1.0, task=None
    )
    cmaes_runs: int = param(1, Int(1))
    cmaes_carry: bool | None = param(None, Flag(), task=False)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.cmaes_carry and self.cmaes_runs > 1:
            raise fail(
                "cmaes_carry true needs cmaes_runs 1 "
                f"(got cmaes_carry={self.cmaes_carry!r}, cmaes_runs={self.cmaes_runs!r})"
            )

TOLX = 1e-11
TOLFUN = 1e-11
TOLCONDITION = 1e14
TOLUPSIGMA = 1e20
#: Flat generations in a row that stop a run (``tolflatfitness``).
FLAT_GENERATIONS = 2
#: The keys of a whole state (:meth:`CMAES.to_json`) beyond a restart point's.
_STATE = (
    "C", "B", "D", "pc", "ps", "generation", "eigen_at", "decay", "best", "flat", "stop_reason",
)  # fmt: skip


def default_popsize(n: int) -> int:
    """CMA-ES' default population for ``n`` weights: ``4 + ⌊3 ln n⌋``."""
    return 4 + math.floor(3.0 * fpmath.log(float(max(n, 1))))


def _weighted_rows(w: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``Σ_i w_i·rows_i``, added in row order."""
    total = w[0] * rows[0]
    for i in range(1, len(w)):
        total = total + w[i] * rows[i]
    return total


def cmaes_lambda(config: Config, n: int) -> int:
    """The CMA-ES population for ``n`` weights under ``config``: its ``cmaes_popsize`` or
    ``4 + ⌊3 ln n⌋``."""
    if config.cmaes_popsize is not None:
        return config.cmaes_popsize
    return 4 + int(3 * fpmath.log(max(n, 1)))


class CMAES(Strategy):
    """CMA-ES from ``x0`` with step size ``sigma0``, drawing from ``rng``; ``popsize`` None
    for ``4 + ⌊3 ln n⌋``; ``stopping``: stop criteria on (:meth:`stopped`), else none;
    ``active``: negative weights for the worse half (active CMA, the tutorial's default),
    else the μ best only."""

    name = "cmaes"
    parameters = CMAESParameters

    def __init__(
        self,
        x0: np.ndarray,
        sigma0: float,
        rng: np.random.Generator,
        *,
        popsize: int | None = None,
        stopping: bool = False,
        active: bool = True,
    ) -> None:
        mean = np.array(x0, dtype=np.float64).reshape(-1)
        n = mean.size
        if n < 1 or not np.isfinite(mean).all():
            raise ValueError("CMAES: the start point must be a non-empty finite vector")
        sigma0 = float(sigma0)
        if not (math.isfinite(sigma0) and sigma0 > 0):
            raise ValueError(f"CMAES: sigma0 must be a finite number > 0, got {sigma0!r}")
        lam = default_popsize(n) if popsize is None else int(popsize)
        if lam < 2:
            raise ValueError(f"CMAES: the population must be at least 2, got {lam}")
        self.rng, self.stopping, self.active = rng, bool(stopping), bool(active)
        self.n, self.popsize = n, lam
        self._parameters()
        self.sigma0 = self.sigma = sigma0
        self.mean = mean
        self.C = np.eye(n)
        self.B = np.eye(n)
        self.D = np.ones(n)
        self.pc = np.zeros(n)
        self.ps = np.zeros(n)
        #: Generations told; the generation of the last eigendecomposition.
        self.generation = self._eigen_at = 0
        self._decay = 1.0  # (1 − c_σ)^(2g)
        self._best: list[float] = []  # the best fitness of the last generations (tolfun)
        self._flat = 0  # flat generations in a row
        #: The first stop criterion met (``stopping`` or not), else None.
        self.stop_reason: str | None = None
        self._z: np.ndarray | None = None
        self._y: np.ndarray | None = None

    def _parameters(self) -> None:
        """The strategy parameters for ``n`` and ``λ`` (Hansen's tutorial's defaults)."""
        n, lam = float(self.n), self.popsize
        self.mu = mu = lam // 2
        base = fpmath.log((lam + 1) / 2.0)
        raw = np.array([base - fpmath.log(float(i)) for i in range(1, lam + 1)])
        pos, neg = raw[:mu], raw[mu:]  # neg <= 0 (the middle one of an odd λ is 0)
        self.mueff = mueff = float(np.sum(pos)) * float(np.sum(pos)) / float(np.sum(pos * pos))
        self.cs = cs = (mueff + 2.0) / (n + mueff + 5.0)
        self.ds = 1.0 + 2.0 * max(0.0, math.sqrt((mueff - 1.0) / (n + 1.0)) - 1.0) + cs
        self.cc = cc = (4.0 + mueff / n) / (n + 4.0 + 2.0 * mueff / n)
        self.c1 = c1 = 2.0 / ((n + 1.3) * (n + 1.3) + mueff)
        rank_mu = 2.0 * (0.25 + mueff + 1.0 / mueff - 2.0) / ((n + 2.0) * (n + 2.0) + mueff)
        self.cmu = cmu = min(1.0 - c1, rank_mu)
        # The weights of all λ ranks: the μ best positive, summing to 1; the others negative
        # (active CMA), summing to −min(α_μ⁻, α_μeff⁻, α_posdef⁻), or 0 without ``active``.
        negative = np.zeros(lam - mu)
        total = -float(np.sum(neg))
        if self.active and total > 0.0:
            mueff_neg = total * total / float(np.sum(neg * neg))
            alpha = min(
                1.0 + c1 / cmu,  # α_μ⁻
                1.0 + 2.0 * mueff_neg / (mueff + 2.0),  # α_μeff⁻
                (1.0 - c1 - cmu) / (n * cmu),  # α_posdef⁻
            )
            negative = alpha * neg / total
        self.weights = np.concatenate([pos / np.sum(pos), negative])
        self.chin = math.sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n))
        self._ps_scale = math.sqrt(cs * (2.0 - cs) * mueff)
        self._pc_scale = math.sqrt(cc * (2.0 - cc) * mueff)
        self._hsig_bound = (1.4 + 2.0 / (n + 1.0)) * self.chin
        #: Evaluations after which C is decomposed anew (more than this many).
        self._eigen_every = lam / ((c1 + cmu) * n * 10.0)
        self._history = 10 + math.ceil(30.0 * n / lam)

    def rebind(self, rng: np.random.Generator) -> None:
        """Draw the samples from ``rng`` from now on (a carried CMA-ES' next phase)."""
        self.rng = rng

    @classmethod
    def batch_size(cls, config: Config, n: int) -> int:
        return config.cmaes_runs * cmaes_lambda(config, n)

    @classmethod
    def from_config(cls, config, x0, sigmas, rng, *, genes):
        """One CMA-ES from ``x0``; with ``config.cmaes_runs`` k > 1 (EANT2's several runs
        per structure), k side by side (:class:`~.side_by_side.SideBySide`): the first from
        ``x0``, the others from ``x0 + N(0, cmaes_sigma0²)`` (drawn from ``rng`` first, in
        run order)."""
        lam = cmaes_lambda(config, genes)
        x0 = np.asarray(x0, dtype=np.float64)
        starts = [x0]
        starts += [
            x0 + config.cmaes_sigma0 * fpmath_arrays.standard_normal(rng, x0.size)
            for _ in range(config.cmaes_runs - 1)
        ]
        runs = [cls(x, config.cmaes_sigma0, rng, popsize=lam) for x in starts]
        return runs[0] if len(runs) == 1 else SideBySide(runs)

    # -- ask and tell ------------------------------------------------------------------

    def ask(self) -> np.ndarray:
        """λ candidates ``m + σ·B·D·z`` (rows), ``z`` standard normal from the generator."""
        z = fpmath_arrays.standard_normal(self.rng, (self.popsize, self.n))
        bd = self.B * self.D[None, :]
        y = np.sum(bd[None, :, :] * z[:, None, :], axis=2)  # y_k = B·D·z_k
        self._z, self._y = z, y
        return self.mean[None, :] + self.sigma * y

    def tell(self, fitness: np.ndarray) -> None:
        """Update from the fitness of the last :meth:`ask`'s candidates (higher is better;
        NaN the worst)."""
        assert self._y is not None and self._z is not None, "tell() before ask()"
        f = np.asarray(fitness, dtype=np.float64).reshape(-1)
        if f.size != self.popsize:
            raise ValueError(f"CMAES.tell: expected {self.popsize} fitness values, got {f.size}")
        order = rank(f)
        sel = order[: self.mu]
        w = self.weights
        y, z = self._y, self._z
        yw = _weighted_rows(w[: self.mu], y[sel])  # ⟨y⟩, the μ best
        zw = _weighted_rows(w[: self.mu], z[sel])
        self._z = self._y = None
        self.mean = self.mean + self.sigma * yw
        bz = np.sum(self.B * zw[None, :], axis=1)  # B·⟨z⟩ = C^(−1/2)·⟨y⟩
        self.ps = (1.0 - self.cs) * self.ps + self._ps_scale * bz
        self.generation += 1
        self._decay = self._decay * ((1.0 - self.cs) * (1.0 - self.cs))
        norm = math.sqrt(float(np.sum(self.ps * self.ps)))
        hsig = norm / math.sqrt(1.0 - self._decay) < self._hsig_bound
        self.pc = (1.0 - self.cc) * self.pc + (self._pc_scale if hsig else 0.0) * yw
        delta = 0.0 if hsig else self.cc * (2.0 - self.cc)
        # Σ w°_i y_i y_iᵀ over all λ ranks, w°_i = w_i·n/‖C^(−1/2) y_i‖² = w_i·n/‖z_i‖²
        # where w_i < 0 (B is orthogonal: C^(−1/2) y_i = B·z_i).
        wc = w.copy()
        if self.active:
            zs = z[order[self.mu :]]
            wc[self.mu :] = w[self.mu :] * (self.n / np.sum(zs * zs, axis=1))
        yo = y[order]
        rank_mu = _weighted_rows(wc, yo[:, :, None] * yo[:, None, :])
        keep = 1.0 + self.c1 * delta - self.c1 - self.cmu * float(np.sum(w))
        self.C = keep * self.C + self.c1 * (self.pc[:, None] * self.pc[None, :])
        self.C = self.C + self.cmu * rank_mu
        self.sigma = self.sigma * fpmath.exp((self.cs / self.ds) * (norm / self.chin - 1.0))
        if (self.generation - self._eigen_at) * self.popsize > self._eigen_every:
            self._decompose()
        self._check(f, order)

    def _decompose(self) -> None:
        """``C = B·D²·Bᵀ`` anew (an ill-conditioned C regularised first)."""
        self._eigen_at = self.generation
        if not np.isfinite(self.C).all():
            self.stop_reason = self.stop_reason or "numerical"
            return
        values, vectors = symmetric_eigen(self.C)
        low, high = float(values[0]), float(values[-1])
        if not high > 0.0:
            self.stop_reason = self.stop_reason or "numerical"
            return
        if low <= high / TOLCONDITION:
            self.stop_reason = self.stop_reason or "tolconditioncov"
            lift = high / TOLCONDITION - low
            self.C = self.C + lift * np.eye(self.n)
            values = values + lift
        self.B, self.D = vectors, np.sqrt(values)

    def _check(self, f: np.ndarray, order: np.ndarray) -> None:
        """The stop criteria after a tell (see the module's docstring)."""
        key = np.where(np.isnan(f), -np.inf, f)[order]  # best first, NaN as −inf
        best = float(key[0])
        self._best.append(best if math.isfinite(best) else math.nan)
        del self._best[: -self._history]
        quarter = key[int(0.75 * len(key))]
        self._flat = self._flat + 1 if key[0] == quarter else 0
        if self.stop_reason is not None:
            return
        sd = self.sigma * np.sqrt(np.diagonal(self.C))
        if np.all(sd < TOLX) and np.all(self.sigma * np.abs(self.pc) < TOLX):
            self.stop_reason = "tolx"
        elif (
            len(self._best) == self._history
            and np.isfinite(self._best).all()
            and max(self._best) - min(self._best) < TOLFUN
            and float(key[0] - key[-1]) < TOLFUN
        ):
            self.stop_reason = "tolfun"
        elif self._flat >= FLAT_GENERATIONS:
            self.stop_reason = "tolflatfitness"
        elif self.sigma * float(self.D.max()) > TOLUPSIGMA * self.sigma0:
            self.stop_reason = "tolupsigma"
        elif np.any(self.mean == self.mean + 0.2 * sd):
            self.stop_reason = "noeffectcoord"

    def stopped(self) -> bool:
        return self.stopping and self.stop_reason is not None

    # -- state ---------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "mean": self.mean.tolist(),
            "sigma": self.sigma,
            "popsize": self.popsize,
            "stopping": self.stopping,
            "active": self.active,
            "sigma0": self.sigma0,
            "C": self.C.tolist(),
            "B": self.B.tolist(),
            "D": self.D.tolist(),
            "pc": self.pc.tolist(),
            "ps": self.ps.tolist(),
            "generation": self.generation,
            "eigen_at": self._eigen_at,
            "decay": self._decay,
            "best": [None if math.isnan(b) else b for b in self._best],
            "flat": self._flat,
            "stop_reason": self.stop_reason,
        }

    @classmethod
    def from_json(cls, data: dict[str, Any], rng: np.random.Generator) -> CMAES:
        """The CMA-ES of :meth:`to_json` (ValueError on a malformed state); a dict of
        ``mean``, ``sigma`` (and ``popsize``, ``stopping``) alone starts afresh there."""
        sigma = float(data["sigma"])
        if not math.isfinite(sigma) or sigma <= 0:
            raise ValueError("strategy state: sigma is not a finite number > 0")
        mean = np.asarray(data["mean"], dtype=np.float64)
        if mean.ndim != 1 or not np.isfinite(mean).all():
            raise ValueError("strategy state: mean is not a finite vector")
        popsize = data.get("popsize")
        es = cls(
            mean,
            float(data.get("sigma0", sigma)),
            rng,
            popsize=None if popsize is None else int(popsize),
            stopping=bool(data.get("stopping", False)),
            active=bool(data.get("active", True)),
        )
        es.sigma = sigma
        if "C" not in data:
            return es
        missing = sorted(set(_STATE) - set(data))
        if missing:
            raise ValueError(f"strategy state: {', '.join(missing)} missing")
        n = es.n
        es.C, es.B = as_matrix(data["C"], "C"), as_matrix(data["B"], "B")
        vectors = {k: np.asarray(data[k], dtype=np.float64) for k in ("D", "pc", "ps")}
        if es.C.shape != (n, n) or es.B.shape != (n, n):
            raise ValueError("strategy state: C or B is not n × n")
        for k, v in vectors.items():
            if v.shape != (n,) or not np.isfinite(v).all():
                raise ValueError(f"strategy state: {k} is not a finite vector of n numbers")
        es.D, es.pc, es.ps = vectors["D"], vectors["pc"], vectors["ps"]
        es.generation, es._eigen_at = int(data["generation"]), int(data["eigen_at"])
        es._decay, es._flat = float(data["decay"]), int(data["flat"])
        es._best = [math.nan if b is None else float(b) for b in data["best"]]
        reason = data["stop_reason"]
        if reason is not None and not isinstance(reason, str):
            raise ValueError("strategy state: stop_reason is not a name or null")
        es.stop_reason = reason
        return es
