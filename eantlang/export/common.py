"""What every export shares: its errors, the controller's name, and the schedule of one step.

A controller leaves eantlang as code that computes one time step of the network (seed
paper, section 2: a neuron's output is its activation of the weighted sum of its inputs,
recurrent jumpers read the previous step).  Every target follows the interpreter's one-row
path (:mod:`eantlang.evaluation.codegen`) exactly: the neurons in the same dependency order
(:func:`~eantlang.evaluation.plan.dependency_order`), each neuron's terms summed from left
to right, a term being its value times its gene's weight (left out when the weight is 1,
which changes no bit), output k being ``o * w`` of output neuron k and the recurrent state
the sources' ``o`` in the order of :attr:`~eantlang.evaluation.plan.Plan.recurrent`.
:class:`Schedule` is that computation, with the values in reused registers.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..errors import EantError
from ..evaluation.plan import Plan, dependency_order, last_reads
from ..language.validate import validate
from ..model import Genome

__all__ = [
    "C_KEYWORDS",
    "TARGETS",
    "ExportError",
    "OnnxMissingError",
    "Schedule",
    "Term",
    "c_identifier",
    "check_genome",
    "check_name",
    "comment_text",
    "default_name",
]

#: The targets of :func:`eantlang.export.export`, as ``eant export --to`` names them.
TARGETS: tuple[str, ...] = ("c", "python", "onnx")

#: The keywords of C99 (and C11's, which a C99 compiler may reserve): no controller name.
# fmt: off
C_KEYWORDS = frozenset((
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else",
    "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long", "register",
    "restrict", "return", "short", "signed", "sizeof", "static", "struct", "switch",
    "typedef", "union", "unsigned", "void", "volatile", "while", "_Bool", "_Complex",
    "_Imaginary", "_Alignas", "_Alignof", "_Atomic", "_Generic", "_Noreturn",
    "_Static_assert", "_Thread_local",
))
# fmt: on

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z", re.ASCII)
# C reserves every identifier of file scope that starts with an underscore.
_RESERVED = re.compile(r"_")


class ExportError(EantError, ValueError):
    """A genome or an option that cannot be exported: an unknown target, a name that is no
    C identifier, a path that cannot take the files."""


class OnnxMissingError(EantError, ImportError):
    """The ONNX export needs the optional extra ``eantlang[onnx]`` (``onnx``)."""


def check_genome(genome: object, where: str) -> Genome:
    """``genome`` if it is a valid :class:`Genome`; else ``TypeError`` or the
    :class:`~eantlang.GenomeValidationError` holding every problem."""
    if not isinstance(genome, Genome):
        raise TypeError(f"{where}: expected a Genome but got genome={genome!r:.60}")
    validate(genome)
    return genome


def c_identifier(text: str) -> str:
    """``text`` made a C identifier that is no keyword and not reserved: other characters
    become ``_``, a leading digit or underscore gets ``g`` in front, a keyword a trailing
    ``_``."""
    ident = re.sub(r"[^A-Za-z0-9_]", "_", text, flags=re.ASCII) or "genome"
    if ident[0].isdigit() or _RESERVED.match(ident):
        ident = "g" + ident
    if ident in C_KEYWORDS:
        ident += "_"
    return ident


def default_name(genome: Genome) -> str:
    """The controller's name when none is given: the genome's, made a C identifier
    (``genome`` for an unnamed one)."""
    return c_identifier(genome.name) if genome.name else "genome"


def check_name(name: object, where: str) -> str:
    """``name`` if it can name a controller (a C identifier: no keyword, no leading
    underscore, which C reserves); else :class:`ExportError`."""
    if not isinstance(name, str) or not _IDENT.match(name):
        raise ExportError(
            f"{where}: expected a C identifier ([A-Za-z_][A-Za-z0-9_]*) but got name={name!r}"
        )
    if name in C_KEYWORDS or _RESERVED.match(name):
        what = "a keyword of C" if name in C_KEYWORDS else "reserved in C (a leading underscore)"
        raise ExportError(f"{where}: name={name!r} is {what}; try {c_identifier(name)!r}")
    return name


def comment_text(text: str) -> str:
    """``text`` safe inside a C or Python comment: a name of the language as it is, anything
    else as its ``repr`` with ``*/`` broken."""
    shown = text if _IDENT.match(text) else repr(text)
    return "".join(ch if ch.isprintable() else "?" for ch in shown).replace("*/", "* /")


@dataclass(frozen=True, slots=True)
class Term:
    """One term of a neuron's sum: ``kind`` ``"x"`` (input ``operand``), ``"b"`` (bias),
    ``"v"`` (register ``operand``) or ``"r"`` (recurrent value ``operand``), times
    ``weight`` (None: a weight of 1, no product)."""

    kind: str
    operand: int
    weight: float | None


@dataclass(frozen=True, slots=True)
class Neuron:
    """One neuron of the schedule: its gene index and id, the register it writes, its
    terms (left to right) and its activation."""

    gene: int
    id: int
    register: int
    terms: tuple[Term, ...]
    activation: str


@dataclass(frozen=True, slots=True)
class Schedule:
    """One step of a valid genome as straight-line code: the neurons in the interpreter's
    order writing reused registers, the outputs ``(register, weight)`` and the registers of
    the recurrent sources (whose ``o`` is the next step's state).

    ``registers`` is how many registers the step needs; ``recurrent_ids`` the neuron ids
    of the recurrent sources, state value k being ``o`` of neuron ``recurrent_ids[k]``.
    """

    neurons: tuple[Neuron, ...]
    outputs: tuple[tuple[int, float | None], ...]
    recurrent: tuple[int, ...]
    recurrent_ids: tuple[int, ...]
    output_ids: tuple[int, ...]
    registers: int
    n_inputs: int

    @classmethod
    def of(cls, genome: Genome) -> Schedule:
        """The schedule of ``genome`` (valid), as :func:`~eantlang.evaluation.codegen.
        step_source` computes one step: same order, same terms, registers reused once a
        value has been read for the last time."""
        plan = Plan(genome)
        genes = genome.genes
        order = dependency_order(plan)
        last = last_reads(plan, order)  # outputs and recurrent sources: after the last neuron
        register: dict[int, int] = {}
        free: list[int] = []
        count = 0
        neurons = []
        for pos, i in enumerate(order):
            terms = []
            for kind, op, gene in plan.terms[i]:
                w = genes[gene].weight
                if not (type(w) is float and math.isfinite(w)):  # pragma: no cover
                    raise ExportError(f"gene {gene} has a weight that is no finite float: {w!r}")
                operand = register[op] if kind == "v" else op
                terms.append(Term(kind, operand, None if w == 1.0 and kind != "b" else w))
            # The operands are still alive here, so the free list cannot hand out theirs.
            if free:
                reg = free.pop()
            else:
                reg, count = count, count + 1
            register[i] = reg
            neurons.append(Neuron(i, genes[i].id, reg, tuple(terms), plan.activation[i]))
            for op in dict.fromkeys(op for kind, op, _ in plan.terms[i] if kind == "v"):
                if last[op] == pos:
                    free.append(register[op])
        outputs = tuple(
            (register[i], None if genes[i].weight == 1.0 else float(genes[i].weight))
            for i in plan.outputs
        )
        return cls(
            neurons=tuple(neurons),
            outputs=outputs,
            recurrent=tuple(register[i] for i in plan.recurrent),
            recurrent_ids=tuple(genes[i].id for i in plan.recurrent),
            output_ids=tuple(genes[i].id for i in plan.outputs),
            registers=count,
            n_inputs=len(genome.inputs),
        )
