"""The genome model: immutable values for the five gene kinds and the linear genome.

A genome is a flat tuple of genes (seed paper, section 2, figure 2(c)).  Its tree structure
is implicit in the order of the genes and the integer value of each gene (neuron:
``1 - arity``, every other gene: ``1``; figure 5): reading left to right, a neuron starts a
sub-genome made of itself and the sub-genomes of its ``arity`` inputs.  :class:`Structure`
derives that structure once, with an explicit stack (no recursion, so a chain of 100,000
neurons is fine), and the genome caches it.

Genes and genomes are frozen, slotted dataclasses.  The genes are defined in
:mod:`eantlang.genes` (each class spells itself) and re-exported here.  Source positions
(for error messages) ride along in :class:`SourceMap`, which takes no part in equality.

The model imports nothing above :mod:`eantlang.errors`: ``str(genome)``,
:attr:`Genome.is_valid` and the notebook drawing call hooks that the printer, the
validator and the facade install (:func:`install_hook`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .errors import EantError
from .genes import (
    ACTIVATIONS,
    GENE_TYPES,
    Bias,
    ForwardJumper,
    Gene,
    Input,
    Jumper,
    Neuron,
    RecurrentJumper,
    _check_int,
    _check_name,
    name_text,
)


class ModelError(EantError, ValueError):
    """A genome or gene built in code with values the model cannot hold."""


if TYPE_CHECKING:
    import numpy as np

__all__ = [
    "ACTIVATIONS",
    "GENE_TYPES",
    "Bias",
    "ForwardJumper",
    "Gene",
    "Genome",
    "Input",
    "Jumper",
    "ModelError",
    "Neuron",
    "RecurrentJumper",
    "SourceMap",
    "Structure",
    "install_hook",
    "name_text",
]



#: Rows of the notebook table of genes before it is cut short.
_HTML_ROWS = 500


@dataclass(frozen=True, slots=True)
class SourceMap:
    """Where a genome and its genes stand in a text: for error messages only.

    ``lines[i]``, ``columns[i]`` locate gene ``i`` (1-based).  ``line``, ``column`` locate the
    genome itself (its ``genome`` keyword, or the first gene of a bare list); ``headers``
    maps a header keyword to its ``(line, column)``; ``end_line``, ``end_column`` locate the
    closing brace of a block.
    """

    file: str | None = None
    line: int = 1
    column: int = 1
    lines: tuple[int, ...] = ()
    columns: tuple[int, ...] = ()
    headers: tuple[tuple[str, int, int], ...] = ()
    end_line: int | None = None
    end_column: int | None = None

    def gene(self, index: int) -> tuple[int | None, int | None]:
        """``(line, column)`` of gene ``index``, or ``(None, None)`` when unknown."""
        if 0 <= index < len(self.lines):
            return self.lines[index], self.columns[index]
        return None, None

    def header(self, keyword: str) -> tuple[int, int] | None:
        """``(line, column)`` of a header keyword, if the genome's text had that header."""
        for name, line, column in self.headers:
            if name == keyword:
                return line, column
        return None


@dataclass(frozen=True, slots=True)
class Structure:
    """The tree structure of a linear genome, derived by :meth:`Structure.of`.

    All sequences are indexed by gene position.

    - ``parent[i]``: index of the neuron that gene ``i`` is an input of; None at top level.
    - ``depth[i]``: 0 for an output neuron, parent's depth + 1 otherwise; None for orphans.
    - ``end[i]``: gene ``i``'s sub-genome is ``genes[i:end[i]]`` (``i + 1`` for a terminal;
      for a neuron left incomplete, ``len(genes)``).
    - ``children[i]``: indices of the inputs of neuron ``i``, left to right (empty otherwise).
    - ``outputs``: indices of the output neurons, output 0 first.
    - ``orphans``: top-level genes that are not neurons.
    - ``incomplete``: neurons still missing inputs when the genome ends, outermost first.
    - ``neurons``: ``{id: index}`` of every neuron (the first, for a duplicated id).
    """

    parent: tuple[int | None, ...]
    depth: tuple[int | None, ...]
    end: tuple[int, ...]
    children: tuple[tuple[int, ...], ...]
    outputs: tuple[int, ...]
    orphans: tuple[int, ...]
    incomplete: tuple[int, ...]
    neurons: dict[int, int]

    @classmethod
    def of(cls, genes: Sequence[Gene]) -> Structure:
        """Derive the structure of ``genes`` in one left-to-right pass with a stack.

        A neuron whose arity is below 1 (an ``arity`` problem) is read as a terminal.
        """
        n = len(genes)
        parent: list[int | None] = [None] * n
        depth: list[int | None] = [None] * n
        end = list(range(1, n + 1))
        children: list[list[int]] = [[] for _ in range(n)]
        outputs: list[int] = []
        orphans: list[int] = []
        neurons: dict[int, int] = {}
        # The stack holds [neuron index, inputs still to read] of the open neurons.
        stack: list[list[int]] = []
        for i, gene in enumerate(genes):
            is_neuron = type(gene) is Neuron
            if is_neuron:
                neurons.setdefault(gene.id, i)
            if stack:
                top = stack[-1]
                p = top[0]
                top[1] -= 1
                parent[i] = p
                depth[i] = depth[p] + 1  # type: ignore[operator]
                children[p].append(i)
            elif is_neuron:
                outputs.append(i)
                depth[i] = 0
            else:
                orphans.append(i)
            if is_neuron and gene.arity >= 1:
                stack.append([i, gene.arity])
                continue
            # A terminal closes every open neuron that it completes.
            while stack and stack[-1][1] == 0:
                end[stack.pop()[0]] = i + 1
        for p, _ in stack:
            end[p] = n
        return cls(
            parent=tuple(parent),
            depth=tuple(depth),
            end=tuple(end),
            children=tuple(map(tuple, children)),
            outputs=tuple(outputs),
            orphans=tuple(orphans),
            incomplete=tuple(p for p, _ in stack),
            neurons=neurons,
        )


@dataclass(frozen=True, slots=True)
class Genome:
    """A linear genome: genes in order, plus the headers of its block.

    ``inputs`` are the names of the network's inputs in the order values are fed; left out,
    they are the names of the input genes in order of first appearance.  ``outputs`` is the
    declared number of outputs (None: not declared).  ``activation`` is the default of
    neurons that name none.  ``source`` records where the genome was read from.

    Genomes are immutable values; operators return new genomes.  The derived
    :attr:`structure` is computed once and cached.
    """

    genes: tuple[Gene, ...]
    inputs: tuple[str, ...] = None  # type: ignore[assignment]  # normalised in __post_init__
    name: str | None = None
    activation: str = "linear"
    outputs: int | None = None
    source: SourceMap | None = field(default=None, compare=False, repr=False)
    _structure: Structure | None = field(default=None, init=False, compare=False, repr=False)

    def __post_init__(self) -> None:
        genes = self.genes
        if type(genes) is not tuple:
            if isinstance(genes, (str, bytes)) or not isinstance(genes, Sequence | Iterator):
                raise TypeError(f"Genome: expected a sequence of genes but got genes={genes!r}")
            genes = tuple(genes)
            object.__setattr__(self, "genes", genes)
        for i, gene in enumerate(genes):
            if type(gene) not in GENE_TYPES:
                raise TypeError(f"Genome: gene {i} is not a gene: {gene!r}")
        if self.inputs is None:
            seen: dict[str, None] = {}
            for gene in genes:
                if type(gene) is Input:
                    seen[gene.name] = None
            object.__setattr__(self, "inputs", tuple(seen))
        else:
            if isinstance(self.inputs, str):
                raise TypeError(
                    f"Genome: expected a sequence of names but got inputs={self.inputs!r}"
                )
            names = tuple(self.inputs)
            for name in names:
                _check_name("Genome", "inputs", name)
            if len(set(names)) != len(names):
                dup = next(x for x in names if names.count(x) > 1)
                raise ModelError(f"Genome: input {dup!r} is named twice in inputs={names!r}")
            object.__setattr__(self, "inputs", names)
        if self.name is not None:
            _check_name("Genome", "name", self.name)
        _check_name("Genome", "activation", self.activation)
        if self.outputs is not None:
            _check_int("Genome", "outputs", self.outputs)

    # -- the sequence of genes -------------------------------------------------------------

    def __len__(self) -> int:
        return len(self.genes)

    def __iter__(self) -> Iterator[Gene]:
        return iter(self.genes)

    def __getitem__(self, index: int) -> Gene:
        return self.genes[index]

    def __str__(self) -> str:
        """The canonical text of the genome (the printer's ``dumps``)."""
        return _HOOKS["text"](self)

    def _repr_svg_(self) -> str | None:
        """A drawing of the network for Jupyter (None when graphviz cannot render)."""
        return _HOOKS["svg"](self)

    def _repr_pretty_(self, printer: object, cycle: bool) -> None:
        """IPython's text view (also the fallback without graphviz): the canonical text."""
        printer.text(str(self) if not cycle else "Genome(...)")  # type: ignore[attr-defined]

    def _repr_html_(self) -> str:
        """Jupyter's view: the drawing (when graphviz can render it) above a table of the
        genes with their integer value, running sum and depth (seed paper, figure 5)."""
        import html

        svg = self._repr_svg_()
        s = self.structure
        what = f"genome {html.escape(self.name)}" if self.name else "genome"
        n_in = ", ".join(html.escape(x) for x in self.inputs) or "none"
        head = (
            f"<p><b>{what}</b>: {len(self.genes)} genes, {len(s.outputs)} "
            f"output{'s' * (len(s.outputs) != 1)}, inputs {n_in}, default activation "
            f"{html.escape(self.activation)}</p>"
        )
        cells = "".join(
            f"<th>{c}</th>" for c in ("#", "gene", "weight", "value", "sum", "depth", "feeds")
        )
        rows = []
        running = 0
        for i, gene in enumerate(self.genes):
            running += gene.value
            if i >= _HTML_ROWS:
                continue
            p = s.parent[i]
            feeds = (
                f"N{self.genes[p].id}" if p is not None else ("output" if i in s.outputs else "")
            )
            depth = s.depth[i]
            cols = (
                str(i),
                f"<code>{html.escape(gene.signature)}</code>",
                repr(gene.weight),
                str(gene.value),
                str(running),
                "" if depth is None else str(depth),
                feeds,
            )
            rows.append("<tr>" + "".join(f"<td>{c}</td>" for c in cols) + "</tr>")
        if len(self.genes) > _HTML_ROWS:
            rows.append(f"<tr><td colspan=7>… {len(self.genes) - _HTML_ROWS} more genes</td></tr>")
        table = f"<table><thead><tr>{cells}</tr></thead><tbody>{''.join(rows)}</tbody></table>"
        return f"<div>{head}{svg or ''}{table}</div>"

    # -- derived structure -----------------------------------------------------------------

    @property
    def structure(self) -> Structure:
        """The derived tree structure (computed once, then cached)."""
        s = self._structure
        if s is None:
            s = Structure.of(self.genes)
            object.__setattr__(self, "_structure", s)
        return s

    @property
    def values(self) -> tuple[int, ...]:
        """The integer value of every gene (neuron: ``1 - arity``, others: ``1``)."""
        return tuple(g.value for g in self.genes)

    @property
    def n_outputs(self) -> int:
        """The number of output neurons (top-level neurons)."""
        return len(self.structure.outputs)

    @property
    def weights(self) -> np.ndarray:
        """The weight of every gene, in gene order, as a float64 array."""
        import numpy as np

        return np.array([g.weight for g in self.genes], dtype=np.float64)

    def with_weights(self, weights: Sequence[float] | np.ndarray) -> Genome:
        """A new genome with the same structure and the given weights, one per gene.

        The new genome shares this one's checked fields and derived :attr:`structure`
        (weights change neither), so it is made without checking them again."""
        kind = getattr(getattr(weights, "dtype", None), "char", None)
        if kind in ("d", "f") and weights.ndim == 1:  # type: ignore[union-attr]
            ws = weights.tolist()  # type: ignore[union-attr]  # the same floats, quicker
        else:
            ws = [float(w) for w in weights]
        if len(ws) != len(self.genes):
            raise ValueError(
                f"with_weights: expected {len(self.genes)} weights (one per gene) but got {len(ws)}"
            )
        genes = tuple(g.with_weight(w) for g, w in zip(self.genes, ws, strict=True))
        new = object.__new__(Genome)
        for name, value in (
            ("genes", genes),
            ("inputs", self.inputs),
            ("name", self.name),
            ("activation", self.activation),
            ("outputs", self.outputs),
            ("source", self.source),
            ("_structure", self._structure),
        ):
            object.__setattr__(new, name, value)
        return new

    def replace(self, **changes: object) -> Genome:
        """A copy with some fields changed (``genes``, ``inputs``, ``name``, ...).

        A new gene tuple drops the source map, whose positions no longer apply.
        """
        fields = {
            "genes": self.genes,
            "inputs": self.inputs,
            "name": self.name,
            "activation": self.activation,
            "outputs": self.outputs,
            "source": self.source if "genes" not in changes else None,
        }
        unknown = set(changes) - set(fields)
        if unknown:
            raise TypeError(f"Genome.replace: unknown field(s) {sorted(unknown)}")
        fields.update(changes)
        return Genome(**fields)  # type: ignore[arg-type]

    def activation_of(self, index: int) -> str:
        """The activation that neuron ``index`` uses (its own, else the genome's default)."""
        gene = self.genes[index]
        if type(gene) is not Neuron:
            raise ValueError(f"gene {index} is no neuron: {gene!r}")
        return gene.activation if gene.activation is not None else self.activation

    def neuron_index(self, neuron_id: int) -> int:
        """The gene index of the neuron with id ``neuron_id`` (KeyError if there is none)."""
        try:
            return self.structure.neurons[neuron_id]
        except KeyError:
            raise KeyError(f"no neuron N{neuron_id} in the genome") from None

    @property
    def neuron_ids(self) -> tuple[int, ...]:
        """The ids of the neurons, in gene order."""
        return tuple(g.id for g in self.genes if type(g) is Neuron)

    def position(self, index: int) -> tuple[int | None, int | None]:
        """``(line, column)`` of gene ``index`` in the text it was read from, if any."""
        if self.source is None or len(self.source.lines) != len(self.genes):
            return None, None
        return self.source.gene(index)

    @property
    def is_valid(self) -> bool:
        """True when :func:`eantlang.problems` finds nothing."""
        return not _HOOKS["problems"](self)


# -- hooks of the upper layers -----------------------------------------------------------------


def _not_installed(name: str) -> Callable[[Genome], Any]:
    def missing(genome: Genome) -> Any:  # pragma: no cover - importing eantlang installs all
        raise RuntimeError(f"eantlang.model: no {name!r} hook installed (import eantlang)")

    return missing


_HOOKS: dict[str, Callable[[Genome], Any]] = {
    name: _not_installed(name) for name in ("text", "problems", "svg")
}


def install_hook(name: str, function: Callable[[Genome], Any]) -> None:
    """Install what a genome calls for ``name``: ``"text"`` (``str(genome)``: the printer),
    ``"problems"`` (:attr:`Genome.is_valid`: the validator) or ``"svg"`` (``_repr_svg_``:
    the drawings, installed by the facade).  Importing ``eantlang`` installs all three."""
    if name not in _HOOKS:
        raise ValueError(f"install_hook: unknown hook {name!r}; expected one of {sorted(_HOOKS)}")
    _HOOKS[name] = function
