"""The five gene kinds of the linear genome, each an immutable value that spells itself.

Seed paper, section 2 (figures 2 and 5): a neuron ``N<id>/<arity>``, an input ``I<name>``, a
bias ``B``, a forward jumper ``JF<id>`` and a recurrent jumper ``JR<id>``, each with a weight.
Genes are frozen, slotted dataclasses.  Each class carries its text, so that one place per
gene kind answers "how is this gene written": :meth:`Neuron.text` is its canonical text
(``N2/4:tanh=0.2``, what the printer writes), :attr:`Neuron.label` its short name (``N2``,
the graphs and drawings) and :attr:`Neuron.signature` the gene without its weight
(``N2/4:tanh``, the validator's and the diagnostics' messages).  :mod:`eantlang.model`
re-exports everything here; import the genes from there.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import ClassVar, Self

from .errors import PrintError

__all__ = [
    "ACTIVATIONS",
    "GENE_TYPES",
    "Bias",
    "ForwardJumper",
    "Gene",
    "Input",
    "Jumper",
    "Neuron",
    "RecurrentJumper",
    "name_text",
]

#: The activation functions of the language, by name (the contract's list, in its order).
ACTIVATIONS: tuple[str, ...] = ("linear", "sigmoid", "tanh", "relu", "gauss")


def _check_int(owner: str, name: str, value: object) -> None:
    if type(value) is not int:
        raise TypeError(f"{owner}: expected int but got {name}={value!r}")


def _check_weight(owner: str, gene: object, value: object) -> None:
    if type(value) is not float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"{owner}: expected a float but got weight={value!r}")
        object.__setattr__(gene, "weight", float(value))  # type: ignore[arg-type]


#: A gene's quick copy with another float weight (``with_weight``): its other fields were
#: checked when it was made, so the copy skips ``__post_init__``.
_blank = object.__new__
_set = object.__setattr__


def _check_name(owner: str, name: str, value: object) -> None:
    if not isinstance(value, str):
        raise TypeError(f"{owner}: expected str but got {name}={value!r}")


# -- the genes' text -------------------------------------------------------------------------

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _bad(gene: object, why: str) -> PrintError:
    return PrintError(f"cannot print {gene!r}: {why}")


def _weight_text(gene: Gene) -> str:
    """``=w`` (the shortest repr that reads back to the same float), or "" for 1.0."""
    w = gene.weight
    if w == 1.0:
        return ""
    if not math.isfinite(w):
        raise _bad(gene, f"its weight {w!r} is not finite (problem non-finite)")
    text = repr(w)
    # repr is the shortest text that reads back to the same float; "20.0" shortens further.
    return "=" + (text[:-2] if text.endswith(".0") else text)


def _number(gene: Gene, what: str, value: int) -> int:
    if value < 0:
        raise _bad(gene, f"its {what} {value} is negative")
    return value


def name_text(what: str, value: str, owner: object) -> str:
    """``value`` when it is a name of the language; else a :class:`PrintError` naming it."""
    if not _NAME.fullmatch(value):
        raise PrintError(
            f"cannot print {owner!r}: {what} {value!r} is not a name of the language "
            "([A-Za-z_][A-Za-z0-9_]*)"
        )
    return value


@dataclass(frozen=True, slots=True)
class Neuron:
    """A neuron ``N<id>/<arity>[:<activation>][=<weight>]``.

    ``weight`` is the weight of the neuron's link to its parent (for an output neuron, the
    factor of the network's output).  ``activation`` None means the genome's default.
    """

    id: int
    arity: int
    weight: float = 1.0
    activation: str | None = None
    kind: ClassVar[str] = "neuron"

    def __post_init__(self) -> None:
        _check_int("Neuron", "id", self.id)
        _check_int("Neuron", "arity", self.arity)
        _check_weight("Neuron", self, self.weight)
        if self.activation is not None:
            _check_name("Neuron", "activation", self.activation)

    @property
    def value(self) -> int:
        """The gene's integer value, ``1 - arity``."""
        return 1 - self.arity

    @property
    def label(self) -> str:
        """The gene's short name, without arity and weight: ``N2``."""
        return f"N{self.id}"

    @property
    def signature(self) -> str:
        """The gene without its weight: ``N2/4``, ``N2/4:tanh``."""
        act = f":{self.activation}" if self.activation else ""
        return f"N{self.id}/{self.arity}{act}"

    def text(self) -> str:
        """The canonical text, e.g. ``N2/4:tanh=0.2`` (:class:`PrintError` if none spells it)."""
        act = self.activation
        if act == "":
            raise _bad(self, "its activation is the empty string (None means the default)")
        act = f":{name_text('activation', act, self)}" if act else ""
        ident = _number(self, "id", self.id)
        arity = _number(self, "arity", self.arity)
        return f"N{ident}/{arity}{act}{_weight_text(self)}"

    def with_weight(self, weight: float) -> Neuron:
        """The same neuron with another weight."""
        if type(weight) is not float:
            return Neuron(self.id, self.arity, weight, self.activation)
        new = _blank(Neuron)  # the other fields are this neuron's, checked already
        _set(new, "id", self.id)
        _set(new, "arity", self.arity)
        _set(new, "weight", weight)
        _set(new, "activation", self.activation)
        return new


@dataclass(frozen=True, slots=True)
class Input:
    """An input gene ``I<name>[=<weight>]``: reads network input ``name``."""

    name: str
    weight: float = 1.0
    kind: ClassVar[str] = "input"
    value: ClassVar[int] = 1

    def __post_init__(self) -> None:
        _check_name("Input", "name", self.name)
        _check_weight("Input", self, self.weight)

    @property
    def label(self) -> str:
        """The gene's short name, without its weight: ``Ix``."""
        return f"I{self.name}"

    signature = label  # no arity, no activation: the same as the label

    def text(self) -> str:
        """The canonical text, e.g. ``Ix=0.5`` (:class:`PrintError` if none spells it)."""
        return f"I{name_text('input name', self.name, self)}{_weight_text(self)}"

    def with_weight(self, weight: float) -> Input:
        """The same input gene with another weight."""
        if type(weight) is not float:
            return Input(self.name, weight)
        new = _blank(Input)
        _set(new, "name", self.name)
        _set(new, "weight", weight)
        return new


@dataclass(frozen=True, slots=True)
class Bias:
    """A bias gene ``B[=<weight>]``: a constant input of value 1."""

    weight: float = 1.0
    kind: ClassVar[str] = "bias"
    value: ClassVar[int] = 1
    label: ClassVar[str] = "B"  # the gene's short name
    signature: ClassVar[str] = "B"  # the same: a bias gene has no arity

    def __post_init__(self) -> None:
        _check_weight("Bias", self, self.weight)

    def text(self) -> str:
        """The canonical text, e.g. ``B=-0.3`` (:class:`PrintError` if none spells it)."""
        return f"B{_weight_text(self)}"

    def with_weight(self, weight: float) -> Bias:
        """The same bias gene with another weight."""
        if type(weight) is not float:
            return Bias(weight)
        new = _blank(Bias)
        _set(new, "weight", weight)
        return new


@dataclass(frozen=True, slots=True)
class _Jumper:
    """What the two jumpers share: a source neuron id and a weight (seed paper, section 2)."""

    source: int
    weight: float = 1.0
    value: ClassVar[int] = 1
    prefix: ClassVar[str]

    def __post_init__(self) -> None:
        owner = type(self).__name__
        _check_int(owner, "source", self.source)
        _check_weight(owner, self, self.weight)

    @property
    def label(self) -> str:
        """The gene's short name, without its weight: ``JF3``, ``JR0``."""
        return f"{self.prefix}{self.source}"

    signature = label  # no arity, no activation: the same as the label

    def text(self) -> str:
        """The canonical text, e.g. ``JF3=0.5`` (:class:`PrintError` if none spells it)."""
        return f"{self.prefix}{_number(self, 'source id', self.source)}{_weight_text(self)}"

    def with_weight(self, weight: float) -> Self:
        """The same jumper with another weight."""
        if type(weight) is not float:
            return type(self)(self.source, weight)
        new = _blank(type(self))
        _set(new, "source", self.source)
        _set(new, "weight", weight)
        return new


@dataclass(frozen=True, slots=True)
class ForwardJumper(_Jumper):
    """A forward jumper ``JF<id>[=<weight>]``: this step's output of neuron ``source``."""

    kind: ClassVar[str] = "forward"
    prefix: ClassVar[str] = "JF"


@dataclass(frozen=True, slots=True)
class RecurrentJumper(_Jumper):
    """A recurrent jumper ``JR<id>[=<weight>]``: the previous step's output of ``source``."""

    kind: ClassVar[str] = "recurrent"
    prefix: ClassVar[str] = "JR"


Gene = Neuron | Input | Bias | ForwardJumper | RecurrentJumper
GENE_TYPES: tuple[type, ...] = (Neuron, Input, Bias, ForwardJumper, RecurrentJumper)
Jumper = ForwardJumper | RecurrentJumper
