"""The help lines of diagnostics: did you mean, the form a gene must have, the neuron a problem
is probably about.

:mod:`eantlang.language.diagnostics` builds one
:class:`~eantlang.language.diagnostics.Diagnostic` per problem; the help of a validation
problem is its code's record's (:mod:`eantlang.language.codes`), built from
the helpers here (:func:`did_you_mean`, :func:`respell`, :func:`orphan_help`); this module
also finds the neuron an ``outputs`` problem is about (:func:`outputs_culprit`), the help
of a syntax error (:func:`syntax_help`) and the code such a sentence suggests
(:func:`suggested`, which the quick fixes use).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable

from ..model import Genome, Neuron
from .parser import GENE_FORMS

__all__ = [
    "FORMS",
    "did_you_mean",
    "orphan_help",
    "outputs_culprit",
    "respell",
    "suggested",
    "syntax_help",
]


def suggested(help_: str | None) -> str | None:
    """The code that a help suggests: ``did you mean `X`?`` or ``write `X```."""
    if not help_:
        return None
    m = re.search(r"(?:did you mean|write) `([^`]+)`", help_)
    return m.group(1) if m else None


def did_you_mean(
    word: str, choices: Iterable[str], spell=lambda c: f"`{c}`", cutoff: float = 0.6
) -> str | None:
    choices = list(choices)
    close = difflib.get_close_matches(word, choices, n=1, cutoff=cutoff)
    if not close:
        # Case slips (``ITouch`` for ``touch``) are what difflib scores lowest.
        lowered = {c.lower(): c for c in choices}
        if word.lower() in lowered:
            close = [lowered[word.lower()]]
    return f"did you mean {spell(close[0])}?" if close else None


def respell(gene: Neuron, arity: int) -> str:
    text = f"N{gene.id}/{arity}"
    if gene.activation is not None:
        text += f":{gene.activation}"
    return text


def orphan_help(genome: Genome, i: int) -> str:
    """Orphans right after a complete sub-genome: the neuron that was probably meant to read
    them (``N0/2 Ix Iy Iz``: N0/3) -- the deepest one that closes just before them on the
    orphan's line, else the output neuron before them."""
    s, genes = genome.structure, genome.genes
    run = i
    while run - 1 in s.orphans:
        run -= 1
    before = [o for o in s.outputs if s.end[o] == run]
    if not before:
        if not s.outputs or s.outputs[0] > i:
            return "a genome starts with a neuron, e.g. `N0/1` before this gene"
        return "every gene outside a neuron's inputs must be a neuron (an output)"
    if run != i:
        return "the genes before this one stand outside every sub-network too"
    chain = [before[0]]
    while True:
        kids = s.children[chain[-1]]
        if kids and type(genes[kids[-1]]) is Neuron and s.end[kids[-1]] == run:
            chain.append(kids[-1])
        else:
            break
    line, _ = genome.position(i)
    same = [n for n in chain if line is not None and genome.position(n)[0] == line]
    culprit = same[-1] if same else chain[0]
    k = 1
    while i + k < len(genes) and (i + k) in s.orphans:
        k += 1
    neuron = genes[culprit]
    return (
        f"{neuron.signature} is complete before this gene; if it should read "
        f"{'it' if k == 1 else f'these {k} genes'}, write `{respell(neuron, neuron.arity + k)}`"
    )


def outputs_culprit(genome: Genome) -> tuple[int | None, str | None]:
    """The neuron that takes the wrong number of inputs when the ``outputs`` header does
    not match, as the layout of the text shows it, and the help; (None, help) when no
    neuron can be told."""
    s = genome.structure
    genes = genome.genes
    declared = genome.outputs or 0
    have = len(s.outputs)
    src = genome.source
    if src is None or len(src.lines) != len(genes):
        return None, None

    def first_on_line(i: int) -> bool:
        return i == 0 or src.lines[i - 1] != src.lines[i]

    def line_indent(i: int) -> int:
        j = i
        while j > 0 and src.lines[j - 1] == src.lines[i]:
            j -= 1
        return src.columns[j]

    if declared > have:
        # A neuron that starts a line no deeper than the line of the neuron it feeds looks
        # like an output of its own: the neuron it feeds takes one input too many.
        for c, gene in enumerate(genes):
            p = s.parent[c]
            if (
                type(gene) is Neuron
                and p is not None
                and first_on_line(c)
                and src.lines[p] < src.lines[c]
                and src.columns[c] <= line_indent(p)
            ):
                parent = genes[p]
                k = s.children[p].index(c) + 1
                fix = (
                    f"; if N{gene.id} starts an output of its own, write "
                    f"`{respell(parent, k - 1)}`"
                    if k == len(s.children[p]) and k > 1
                    else ""
                )
                return p, (
                    f"{parent.signature} takes N{gene.id} (line {src.lines[c]}) as its "
                    f"input {k} of {parent.arity}{fix}"
                )
        return None, _outputs_listing(genome)
    if declared < have:
        # An output neuron that shares a line with the output before it looks like one of
        # that neuron's inputs: the neuron before takes one input too few.
        for k in range(1, have):
            o, before = s.outputs[k], s.outputs[k - 1]
            if not first_on_line(o):
                neuron = genes[before]
                return before, (
                    f"{neuron.signature} is complete before N{genes[o].id} on the same line, "
                    f"which so starts output {k + 1}; if it is an input of "
                    f"N{neuron.id}, write `{respell(neuron, neuron.arity + 1)}`"
                )
        return None, _outputs_listing(genome)
    return None, None


def _outputs_listing(genome: Genome) -> str | None:
    s, genes = genome.structure, genome.genes
    if not s.outputs:
        return None
    shown = []
    for o in s.outputs[:6]:
        line, _ = genome.position(o)
        shown.append(f"N{genes[o].id}" + (f" (line {line})" if line is not None else ""))
    more = ", ..." if len(s.outputs) > 6 else ""
    return "the output neurons are " + ", ".join(shown) + more


_GENE = re.compile(
    r"(N[0-9]+/[0-9]+(:[A-Za-z_][A-Za-z0-9_]*)?|I[A-Za-z_][A-Za-z0-9_]*|B|JF[0-9]+|JR[0-9]+)"
    r"(=-?([0-9]+(\.[0-9]+)?|\.[0-9]+)([eE][+-]?[0-9]+)?)?"
)

#: The form of each kind of gene (contract, "Genes"), by first letter: the parser's
#: :data:`~eantlang.language.parser.GENE_FORMS` with the code quoted (``a bias gene is
#: `B[=<weight>]`...``).
FORMS = {k: re.sub(r"\b([NIBJ][^\s,]*)", r"`\1`", v) for k, v in GENE_FORMS.items()}


def _repairs(word: str) -> Iterable[str]:
    """Near spellings of ``word`` that are genes (first letters' case, weights' slips)."""
    body, eq, weight = word.partition("=")
    bodies = [body, body[:1].upper() + body[1:], body[:2].upper() + body[2:]]
    if body[:1].upper() == "N" and "/" not in body:
        bodies.append(body[:1].upper() + body[1:] + "/1")
    weights = [weight]
    if eq:
        w = weight
        if w.startswith("+"):
            w = w[1:]
        if w.endswith("."):
            w += "0"
        w = re.sub(r"\.(?=[eE])", ".0", w)
        if w.startswith("-."):
            w = "-0" + w[1:]
        weights.append(w)
    for b in bodies:
        for w in weights:
            yield b + (eq + w if eq else "")


def syntax_help(word: str, message: str) -> str | None:
    """The help of a syntax error at ``word`` (the word of the text at its position)."""
    if not word:
        return None
    headers = ("genome", "inputs", "outputs", "activation")
    if word[0].islower() and word not in headers:
        hint = did_you_mean(word, headers)
        if hint:
            return hint
    for candidate in _repairs(word):
        if candidate != word and _GENE.fullmatch(candidate):
            return f"did you mean `{candidate}`?"
    _, eq, weight = word.partition("=")
    if eq and weight.lstrip("+-").lower() in ("inf", "infinity", "nan"):
        return "weights are finite decimal numbers: no `inf` or `nan`"
    if word[0] in FORMS and word[0] != "I" and "invalid gene" not in message:
        return FORMS[word[0]]
    return None
