"""Input values to rows in the genome's input order: the checks every evaluator shares.

The language (``docs/language.md``, "Evaluation") feeds inputs in the order of
the ``inputs`` header; a time step may also name its values (``{name: value}``).  The
reference evaluator, :class:`~eantlang.evaluation.Network` and ``eant eval`` (JSON time
steps) all turn what they are given into rows of floats here, so that a wrong count, an
unknown or missing name or a non-number gives the same :class:`~eantlang.InputError`
message everywhere.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = [
    "check_mapping",
    "coerce_row",
    "coerce_sequence",
    "json_steps",
    "names_text",
    "reference_rows",
    "unfed_input",
]


def names_text(names: Sequence[str]) -> str:
    """The input names for a message: ``x y``, or ``no inputs``."""
    return " ".join(names) if names else "no inputs"


def unfed_input(genome: Any, names: Sequence[str], fed: str) -> str | None:
    """Why ``genome`` cannot run on the inputs ``names`` (None when it can): the first input
    it reads that is not among them, with ``fed`` naming what is fed (``the inputs fed
    are``, ``the crawler's inputs are``)."""
    unknown = [n for n in genome.inputs if n not in names]
    if not unknown:
        return None
    what = f"genome {genome.name!r}" if genome.name else "the genome"
    return f"{what} reads input {unknown[0]!r}, but {fed} {', '.join(names) or 'none'}"


def _values(n: int) -> str:
    return f"{n} input value{'s' * (n != 1)}"


def check_mapping(names: Sequence[str], row: Mapping[Any, Any], where: str) -> Mapping[Any, Any]:
    """``row`` itself when its keys are exactly ``names``; else an :class:`InputError`."""
    unknown = [k for k in row if k not in names]
    if unknown:
        raise InputError(
            f"{where}: unknown input{'s' * (len(unknown) != 1)} "
            + ", ".join(repr(k) for k in unknown)
            + f"; the network's inputs are: {names_text(names)}"
        )
    missing = [n for n in names if n not in row]
    if missing:
        raise InputError(
            f"{where}: missing value{'s' * (len(missing) != 1)} for input "
            + ", ".join(repr(k) for k in missing)
        )
    return row


# -- the reference evaluator's rows ------------------------------------------------------------


def reference_rows(names: Sequence[str], xs: Any) -> list[dict[str, float]]:
    """The time steps ``xs`` (rows of values in input order, or mappings) as name -> float."""
    rows: list[dict[str, float]] = []
    if isinstance(xs, np.ndarray):
        xs = xs.tolist()
    if isinstance(xs, (str, bytes)) or not isinstance(xs, Sequence):
        raise InputError(f"expected a sequence of time steps but got xs={xs!r:.80}")
    for t, row in enumerate(xs):
        if isinstance(row, Mapping):
            values = check_mapping(names, row, f"step {t}")
            rows.append({n: float(values[n]) for n in names})
            continue
        if isinstance(row, (str, bytes)) or not isinstance(row, Sequence):
            raise InputError(f"step {t}: expected a sequence of input values but got {row!r:.80}")
        if len(row) != len(names):
            raise InputError(
                f"step {t}: expected {_values(len(names))} ({names_text(names)}) but got {len(row)}"
            )
        try:
            rows.append({n: float(v) for n, v in zip(names, row, strict=True)})
        except (TypeError, ValueError):
            raise InputError(f"step {t}: input values must be numbers, got {row!r:.80}") from None
    return rows


# -- Network's arrays ------------------------------------------------------------------------------


def coerce_row(names: Sequence[str], x: Any, where: str = "inputs") -> np.ndarray:
    """``x`` as a float64 array of shape ``(n_inputs,)`` or ``(rows, n_inputs)``."""
    n = len(names)
    if type(x) is np.ndarray and x.dtype == np.float64:
        a = x
    elif isinstance(x, Mapping):
        return _from_mapping(names, x, where)
    else:
        try:
            a = np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(
                f"{where}: expected numbers, one per input ({names_text(names)}), but got {x!r:.80}"
            ) from None
    if a.ndim == 1:
        if a.shape[0] != n:
            raise InputError(
                f"{where}: expected {_values(n)} ({names_text(names)}) but got {a.shape[0]}"
            )
    elif a.ndim == 2:
        if a.shape[1] != n:
            raise InputError(
                f"{where}: expected rows of {_values(n)} ({names_text(names)}) "
                f"but got shape {a.shape}"
            )
    else:
        raise InputError(
            f"{where}: expected an array of shape ({n},) or (rows, {n}) but got shape {a.shape}"
        )
    return a


def _from_mapping(names: Sequence[str], x: Mapping[Any, Any], where: str) -> np.ndarray:
    check_mapping(names, x, where)
    columns = []
    for name in names:
        try:
            v = np.asarray(x[name], dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(
                f"{where}: input {name!r} must be a number or an array of numbers, "
                f"got {x[name]!r:.60}"
            ) from None
        if v.ndim > 1:
            raise InputError(
                f"{where}: input {name!r} must be a number or a 1-d array, got shape {v.shape}"
            )
        columns.append(v)
    lengths = {len(v) for v in columns if v.ndim == 1}
    if not lengths:
        return np.array([float(v) for v in columns], dtype=np.float64)
    if len(lengths) > 1:
        raise InputError(
            f"{where}: the arrays given for the inputs differ in length: {sorted(lengths)}"
        )
    (rows,) = lengths
    return np.stack([np.broadcast_to(v, (rows,)) for v in columns], axis=1)


def coerce_sequence(names: Sequence[str], xs: Any) -> list[np.ndarray] | np.ndarray:
    """The time steps ``xs`` of ``Network.run``: an array ``(T, n)`` or ``(T, rows, n)``, or
    a list of rows when some steps are mappings."""
    n = len(names)
    if isinstance(xs, Mapping):
        raise InputError("run: expected a sequence of time steps but got one mapping")
    if (
        isinstance(xs, Sequence)
        and not isinstance(xs, (str, bytes))
        and any(isinstance(row, Mapping) for row in xs)
    ):
        return [coerce_row(names, row, f"step {t}") for t, row in enumerate(xs)]
    try:
        a = np.asarray(xs, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(
            f"run: expected time steps of numbers, one per input ({names_text(names)})"
        ) from None
    if a.ndim == 1 and a.size == 0:
        a = a.reshape(0, n)
    if a.ndim not in (2, 3):
        raise InputError(
            f"run: expected an array of shape (T, {n}) or (T, rows, {n}) but got shape {a.shape}"
        )
    if a.shape[-1] != n:
        raise InputError(
            f"run: expected {_values(n)} per row ({names_text(names)}) but got shape {a.shape}"
        )
    return a


# -- JSON time steps (eant eval) ---------------------------------------------------------------


def json_steps(steps: Any, names: Sequence[str]) -> list[list[float]]:
    """Decoded JSON time steps as rows of floats in input order, or an :class:`InputError`.

    Stricter than the array forms: each step is a list of numbers (``true`` and ``null`` are
    not numbers) or an object ``{name: value}``.  An integer beyond float64 becomes ±inf, as
    a float literal such as ``1e999`` does.
    """
    n = len(names)
    expected = f"{_values(n)} ({names_text(names)})"
    if not isinstance(steps, list):
        raise InputError(f"expected a JSON list of time steps but got {_kind(steps)}")
    rows: list[list[float]] = []
    for t, step in enumerate(steps):
        where = f"step {t}"
        if isinstance(step, dict):
            check_mapping(names, step, where)
            values = [step[k] for k in names]
        elif isinstance(step, list):
            if len(step) != n:
                raise InputError(f"{where}: expected {expected} but got {len(step)}")
            values = step
        else:
            raise InputError(
                f"{where}: expected a list of {expected} or an object {{name: value}} "
                f"but got {_kind(step)}"
            )
        for k, v in enumerate(values):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InputError(
                    f"{where}: the value of input {names[k]!r} must be a number but got {_kind(v)}"
                )
        rows.append([_to_float(v) for v in values])
    return rows


def _to_float(v: int | float) -> float:
    try:
        return float(v)
    except OverflowError:
        return math.inf if v > 0 else -math.inf


def _kind(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."
