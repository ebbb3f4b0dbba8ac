"""``eant eval FILE --inputs JSON``: run a genome over a sequence of time steps.

The evaluation of the seed paper, section 2, as :class:`eantlang.Network` does it: the
recurrent state starts at 0 and is carried from one step to the next.  ``--inputs`` is a
JSON list of time steps, each a list of input values in the genome's input order or an
object ``{name: value}``; it may also be the path of a file holding that JSON (``-`` for
stdin).  The output is one JSON list holding one list of outputs per step; outputs that are
not finite (from NaN or infinite inputs) are printed as ``null``, so the output stays JSON.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from ..errors import EantError, InputError
from ..evaluation import Network, json_steps
from ._common import OK, USAGE, CliError, add_backend_option, read_file, read_genome


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "eval",
        help="evaluate a genome over a sequence of inputs",
        description="Evaluate a genome over time steps. JSON is a list of time steps, each a "
        "list of input values in the genome's input order (or an object {name: value}); it "
        "may also be the path of a JSON file. Prints a JSON list with one list of outputs per "
        "step; the recurrent state is carried across steps. Non-finite outputs print as null. "
        "Exit 1 when the genome has problems, 2 for bad inputs or unreadable files.",
    )
    p.add_argument("file", metavar="FILE", help="genome file ('-' for stdin)")
    p.add_argument(
        "--inputs",
        required=True,
        metavar="JSON",
        help="time steps as JSON, e.g. '[[1, 1], [1, 1]]' or '[{\"x\": 1, \"y\": 1}]', "
        "or the path of a JSON file",
    )
    p.add_argument("--genome", metavar="NAME", help="the block to evaluate in a file of several")
    add_backend_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    genome = read_genome(args.file, args.genome)
    steps = _read_inputs(args.inputs)
    net = Network(genome)
    rows = _check_steps(steps, net.inputs)
    try:
        if rows and args.backend == "compiled":
            from ..evaluation.kernel import evaluate

            out = evaluate(genome, rows)
        else:
            out = net.run(rows) if rows else []
    except EantError as exc:  # pragma: no cover - _check_steps catches these first
        raise CliError(f"--inputs: {exc}", USAGE) from None
    result = [[_json_number(v) for v in row] for row in (out.tolist() if rows else [])]
    print(json.dumps(result))
    return OK


def _read_inputs(value: str) -> Any:
    text = value
    if not value.lstrip().startswith(("[", "{")):
        try:
            text = read_file(value)
        except CliError as exc:
            raise CliError(
                f"--inputs is neither a JSON list nor a readable file: {exc}", USAGE
            ) from None
    where = "--inputs" if text is value else value
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise CliError(
            f"{where}: invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}",
            USAGE,
        ) from None
    except (ValueError, RecursionError) as exc:  # e.g. an integer of more than 4300 digits
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CliError(f"{where}: invalid JSON: {message}", USAGE) from None


def _check_steps(steps: Any, names: tuple[str, ...]) -> list[list[float]]:
    """The time steps as rows of floats in input order, or a one-line error (status 2)."""
    try:
        return json_steps(steps, names)
    except InputError as exc:
        raise CliError(f"--inputs: {exc}", USAGE) from None


def _json_number(v: float) -> float | None:
    return v if math.isfinite(v) else None
