"""``Network``: a genome made ready for fast evaluation, with its recurrent state.

Seed paper, section 2: the network's output at each time step, recurrent jumpers reading
the previous step.  ``Network`` plans the evaluation once (:class:`.plan.Plan`) and runs one
input row by generated straight-line Python (:mod:`.codegen`), batches of rows and
populations of weight vectors by the numpy plan (:mod:`.vectorised`); with
``backend="compiled"``, all of them by the numba kernel (:mod:`.kernel`).  The inputs are
checked by :mod:`.mapping`.  The semantics are the "Evaluation" section
of ``docs/language.md``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..errors import InputError, WeightsError
from ..language.validate import validate
from ..model import Genome
from .backends import check_backend
from .codegen import compile_step
from .mapping import coerce_row, coerce_sequence
from .plan import Plan
from .vectorised import VectorPlan

__all__ = ["Network"]

_F64 = np.dtype(np.float64)


class Network:
    """A genome made ready for fast evaluation, with its recurrent state.

    ``Network(genome)`` validates the genome (raising
    :class:`~eantlang.GenomeValidationError`) and plans its evaluation once.  Then:

    - ``step(x)`` with ``x`` of shape ``(n_inputs,)`` computes one time step and returns the
      outputs, shape ``(n_outputs,)``;  with ``x`` of shape ``(B, n_inputs)`` it evaluates B
      independent rows (B robots driven by one network), each with its own recurrent state,
      and returns ``(B, n_outputs)``.  ``x`` may also be a mapping ``{name: value}`` (values
      scalars, or arrays of length B for a batch).
    - ``reset()`` sets the recurrent state to 0, as before the first step.
    - ``run(xs)`` runs ``step`` over a sequence: ``(T, n_inputs) -> (T, n_outputs)``,
      ``(T, B, n_inputs) -> (T, B, n_outputs)``.  It continues from the current state, as
      ``step`` does; pass ``reset=True`` (or call ``reset()``) for a fresh start.

    ``Network(genome, weights=W)`` with ``W`` of shape ``(P, len(genome))`` evaluates P
    weight vectors for the genome's one topology together (a species in the exploitation
    step).  Then ``step(x)`` takes ``x`` of shape ``(P, n_inputs)``, or ``(n_inputs,)`` fed
    to all P, and returns ``(P, n_outputs)``: row p uses weights ``W[p]`` and has its own
    recurrent state.  ``run`` gives ``(T, P, n_outputs)``.  A 1-d ``W`` of length
    ``len(genome)`` is simply one network with those weights.

    Once a batched step has fixed the number of rows, the recurrent state belongs to those
    rows; feeding another number of rows (or an unbatched row) needs a ``reset()`` first.

    ``backend``: ``"numpy"`` (the default: generated Python for one row, the numpy plan for
    batches and populations) or ``"compiled"`` (every step, row and weight vector by the
    numba kernel, :mod:`eantlang.evaluation.kernel`; numba is imported at the first
    step).  The same shapes, state and errors; the same bits for ``linear`` and ``relu``
    neurons, the last bit of ``exp``/``tanh`` apart otherwise (see the kernel).  A single
    step from Python is quicker on numpy (no compiled call to enter); ``run`` over many
    steps, large batches and populations are quicker compiled.
    """

    def __init__(
        self,
        genome: Genome,
        weights: Sequence[float] | np.ndarray | None = None,
        *,
        backend: str = "numpy",
    ) -> None:
        if not isinstance(genome, Genome):
            raise TypeError(f"Network: expected a Genome but got genome={genome!r:.60}")
        validate(genome)
        population: np.ndarray | None = None
        if weights is not None:
            try:
                w = np.array(weights, dtype=np.float64)
            except (TypeError, ValueError):
                raise WeightsError(
                    f"Network: weights must be numbers, got weights={weights!r:.60}"
                ) from None
            n = len(genome)
            fits = (w.ndim == 1 and w.shape[0] == n) or (w.ndim == 2 and w.shape[1] == n)
            if fits and len(w):
                if not np.isfinite(w).all():
                    raise WeightsError("Network: weights must be finite (no NaN or inf)")
            else:
                raise WeightsError(
                    f"Network: expected weights of shape ({n},) or (P, {n}) for a genome of "
                    f"{n} genes, with P >= 1, but got shape {w.shape}"
                )
            if w.ndim == 1:
                genome = genome.with_weights(w)
            else:
                population = w
        self.genome: Genome = genome
        self.backend: str = check_backend(backend, "Network")
        self._population = population
        self._plan = Plan(genome)
        self._n_in = len(genome.inputs)
        self._n_out = len(genome.structure.outputs)
        self._n_rec = len(self._plan.recurrent)
        self._scalar: Callable[..., Any] | None = None
        self._vector: VectorPlan | None = None
        self._zero = (0.0,) * self._n_rec
        self._kernel: Any = None  # the compiled backend's packed genome and pairs
        self.reset()

    # -- description ---------------------------------------------------------------------

    @property
    def inputs(self) -> tuple[str, ...]:
        """The names of the inputs, in the order values are fed."""
        return self.genome.inputs

    @property
    def n_inputs(self) -> int:
        """The number of inputs."""
        return self._n_in

    @property
    def n_outputs(self) -> int:
        """The number of outputs (output neurons)."""
        return self._n_out

    @property
    def population(self) -> int | None:
        """P, the number of weight vectors, for a network built with ``weights=(P, n)``."""
        return None if self._population is None else len(self._population)

    @property
    def weights(self) -> np.ndarray:
        """The weights in gene order: shape ``(len(genome),)``, or ``(P, len(genome))``."""
        if self._population is not None:
            return self._population.copy()
        return self.genome.weights

    def __repr__(self) -> str:
        what = f"{self.genome.name!r}, " if self.genome.name else ""
        pop = f", population={self.population}" if self._population is not None else ""
        return (
            f"Network({what}{len(self.genome)} genes, inputs={list(self.inputs)}, "
            f"outputs={self._n_out}{pop})"
        )

    # -- state -----------------------------------------------------------------------------

    def reset(self) -> None:
        """Forget the past: every recurrent jumper reads 0 at the next step."""
        self._bound: int | None = None  # the rows that the batched state belongs to
        self._r: tuple[float, ...] = self._zero  # the unbatched state (``_zero``: unused)
        self._table: np.ndarray | None = None
        self._state: np.ndarray | None = None  # the compiled backend's state (rows, n_rec)

    # -- evaluation -----------------------------------------------------------------------------

    def step(self, x: Any) -> np.ndarray:
        """Compute one time step; see the class documentation for the shapes."""
        if self.backend == "compiled":
            a = coerce_row(self.inputs, x)
            return self._compiled(a[None], a.ndim == 1)[0]
        if (
            type(x) is np.ndarray
            and x.dtype == _F64
            and x.ndim == 1
            and x.shape[0] == self._n_in
            and self._population is None
        ):
            a = x  # the hot path of one network: no conversion at all
        else:
            a = coerce_row(self.inputs, x)
            if a.ndim != 1 or self._population is not None:
                return self._vector_step(a)
        if self._bound is not None:
            self._claim(None)
        out, self._r = (self._scalar or self._compile())(a.tolist(), self._r)
        return np.array(out)

    def run(self, xs: Any, *, reset: bool = False) -> np.ndarray:
        """Run ``step`` over the time steps of ``xs`` and stack the outputs.

        ``xs`` has shape ``(T, n_inputs)`` or ``(T, B, n_inputs)`` (a population network:
        ``(T, n_inputs)`` or ``(T, P, n_inputs)``), or is a sequence of mappings.  The run
        continues from the current recurrent state unless ``reset=True``.
        """
        seq = coerce_sequence(self.inputs, xs)
        if reset:
            self.reset()
        if self.backend == "compiled" and isinstance(seq, np.ndarray) and len(seq):
            return self._compiled(seq, seq.ndim == 2)
        if isinstance(seq, np.ndarray) and seq.ndim == 2 and self._population is None:
            self._claim(None)
            f = self._scalar or self._compile()
            r = self._r
            outputs = []
            for row in seq.tolist():
                out, r = f(row, r)
                outputs.append(out)
            self._r = r
            return np.array(outputs, dtype=np.float64).reshape(len(outputs), self._n_out)
        outs = [self.step(x) for x in seq]
        if outs:
            return np.stack(outs)
        if self._population is not None:
            n_rows: int | None = self._population.shape[0]
        else:
            n_rows = seq.shape[1] if isinstance(seq, np.ndarray) and seq.ndim == 3 else None
        return np.empty((0, self._n_out) if n_rows is None else (0, n_rows, self._n_out))

    # -- internals -----------------------------------------------------------------------------

    def _compile(self) -> Callable[..., Any]:
        self._scalar = compile_step(self._plan, [g.weight for g in self.genome.genes], self._n_in)
        return self._scalar

    def _compiled(self, xs: np.ndarray, single: bool) -> np.ndarray:
        """The time steps ``xs`` (T, n_inputs) (``single``: one row, or one row per weight
        vector) or (T, rows, n_inputs) on the kernel, continuing the recurrent state."""
        from . import kernel

        pop = self._population
        if pop is not None:
            rows = len(pop)
            if not single and xs.shape[1] != rows:
                raise InputError(
                    f"this network evaluates {rows} weight vectors: expected inputs of shape "
                    f"({rows}, {self._n_in}) or ({self._n_in},) but got {xs.shape[1:]}"
                )
        else:
            rows = 1 if single else xs.shape[1]
            self._claim(None if single else rows)
        if single:
            xs = np.broadcast_to(xs[:, None, :], (xs.shape[0], rows, xs.shape[1]))
        cached = self._kernel
        if cached is None or len(cached[1][0]) != rows:
            packed = cached[0] if cached is not None else kernel.pack([self.genome])
            w = pop if pop is not None else self.genome.weights[None, :]
            n = len(self.genome)
            offsets = np.arange(len(w), dtype=np.int64) * n if pop is not None else None
            pairs = (
                np.zeros(rows, dtype=np.int64),
                np.zeros(rows, dtype=np.int64) if offsets is None else offsets,
                np.ascontiguousarray(w, dtype=np.float64).reshape(-1),
            )
            cached = self._kernel = (packed, pairs)
        packed, pairs = cached
        if self._state is None or len(self._state) != rows:
            self._state = np.zeros((rows, packed.max_recurrent))
        if single and pop is None and self._n_rec:
            self._r = ()  # the unbatched state is in use (``_claim`` refuses batches)
        outs = kernel.run_pairs(packed, pairs, xs, self._state)[:, :, : self._n_out]
        return outs[:, 0] if single and pop is None else outs

    def _claim(self, rows: int | None) -> None:
        """Bind the recurrent state to ``rows`` batched rows (None: one unbatched row)."""
        if self._n_rec:
            have = None
            if rows is None and self._bound is not None:
                have = f"{self._bound} rows"
            elif rows is not None and self._r is not self._zero:
                have = "one unbatched row"
            elif rows is not None and self._bound not in (None, rows):
                have = f"{self._bound} rows"
            if have is not None:
                got = "one unbatched row" if rows is None else f"{rows} rows"
                raise InputError(
                    f"the network's recurrent state belongs to {have} but the input has "
                    f"{got}; call reset() before changing the number of rows"
                )
        self._bound = rows

    def _vector_step(self, a: np.ndarray) -> np.ndarray:
        pop = self._population
        if pop is not None:
            columns = len(pop)
            if a.ndim == 2 and a.shape[0] != columns:
                raise InputError(
                    f"this network evaluates {columns} weight vectors: expected inputs of shape "
                    f"({columns}, {self._n_in}) or ({self._n_in},) but got {a.shape}"
                )
        else:
            columns = a.shape[0]
            self._claim(columns)
        vp = self._vector
        if vp is None:
            w = pop if pop is not None else self.genome.weights[None, :]
            vp = self._vector = VectorPlan(self._plan, self._n_in, w)
        table = self._table
        if table is None or table.shape[1] != columns:
            table = self._table = vp.table(columns)
        table[vp.inputs] = a.T if a.ndim == 2 else a[:, None]
        out = vp.step(table)
        return out.T  # a fresh array (column-major); transposing a copy costs more
