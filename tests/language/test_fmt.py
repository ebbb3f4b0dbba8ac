"""Comment-preserving canonical formatting (``eant fmt``): idempotent, keeps every comment
next to what it stood beside, and changes no genome."""

import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

import eantlang
from eantlang import GenomeSyntaxError, GenomeValidationError
from eantlang.language.fmt import format_text
from eantlang.testing.strategies import genome_texts

_COMMENT = re.compile(r"#[^\n]*")


def comments(text):
    return [c.rstrip() for c in _COMMENT.findall(text)]


def test_canonical_text_without_comments_is_unchanged():
    text = "genome a {\n  inputs x\n  N0/2 Ix B=0.5\n}\n"
    assert format_text(text) == text


def test_layout_is_normalised():
    text = "genome   a{inputs  x\n\n\n N0/2\n\tIx     B=0.50}"
    assert format_text(text) == "genome a {\n  inputs x\n  N0/2 Ix B=0.5\n}\n"


def test_comments_stay_next_to_what_they_stood_beside():
    text = (
        "# file head\n"
        "genome a {  # the block\n"
        "  # before the header\n"
        "  inputs x   # declared\n"
        "  N0/2 Ix  # first input\n"
        "  # before B\n"
        "  B\n"
        "  # before the brace\n"
        "}  # after the brace\n"
        "# the end\n"
    )
    out = format_text(text)
    assert out == (
        "# file head\n"
        "genome a {  # the block\n"
        "  # before the header\n"
        "  inputs x  # declared\n"
        "  N0/2 Ix  # first input\n"
        "  # before B\n"
        "  B\n"
        "  # before the brace\n"
        "}  # after the brace\n"
        "\n"  # comments after the last block stand apart, as blocks do
        "# the end\n"
    )
    assert format_text(out) == out


def test_a_comment_between_genes_breaks_the_line_there():
    out = format_text("N0/3 Ix # x first\n Iy Iz\n")
    assert out == "N0/3 Ix  # x first\nIy Iz\n"


def test_comments_of_a_block_printed_bare_are_kept():
    text = "# head\ngenome {  # open\n  inputs x y  # names\n  N0/2 Ix Iy\n}  # close\n"
    out = format_text(text)
    assert out == "# head\n# open\n# names\nN0/2 Ix Iy\n# close\n"
    assert format_text(out) == out


def test_comment_only_text():
    assert format_text("# just a note\n\n#  another  \n") == "# just a note\n#  another\n"


def test_crlf_bom_and_tabs_become_canonical():
    text = "\ufeffN0/2\tIx # c\r\n\tIy\r\n"
    assert format_text(text) == "N0/2 Ix  # c\nIy\n"


def test_syntax_errors_and_infinite_weights_are_refused():
    with pytest.raises(GenomeSyntaxError):
        format_text("N0/2Ix")
    with pytest.raises(GenomeValidationError) as info:
        format_text("N0/2 Ix=1e999 Iy\n", file="f.eant")
    (p,) = info.value.problems
    assert (p.code, p.file, p.line, p.column) == ("non-finite", "f.eant", 1, 6)


def test_other_problems_do_not_stop_formatting():
    assert format_text("N0/2   Ix") == "N0/2 Ix\n"  # incomplete: eant check's business


@st.composite
def commented_texts(draw):
    """A canonical text with comments put in at random: whole lines, line ends, and between
    two genes (which breaks the line there)."""
    lines = draw(genome_texts(max_genomes=3)).split("\n")
    out = []
    k = 0
    for line in lines:
        if draw(st.integers(0, 3)) == 0:
            out.append(" " * draw(st.integers(0, 4)) + f"# note {k}")
            k += 1
        stripped = line.strip()
        is_genes = stripped and not stripped.startswith(
            ("genome", "inputs", "outputs", "activation", "}")
        )
        if is_genes and draw(st.booleans()):
            # Reflow: genes may be separated by any blanks and line ends.
            seps = st.sampled_from([" ", "  ", "\t", "\n", " \n\n  ", "\f"])
            line = "".join(w + (draw(seps) if w else " ") for w in line.split(" ")).rstrip()
            stripped = line.strip()
        if is_genes and " " in stripped and draw(st.booleans()):
            words = line.split(" ")
            cut = draw(st.integers(1, len(words) - 1))
            if words[cut - 1]:
                line = " ".join(words[:cut]) + f" # note {k}\n" + " ".join(words[cut:])
                k += 1
        if stripped and draw(st.integers(0, 2)) == 0:
            line += " " * draw(st.integers(0, 3)) + f"# note {k}"
            k += 1
        out.append(line)
    if draw(st.booleans()):
        out.append(f"# note {k}")
    return "\n".join(out)


@given(genome_texts(max_genomes=3))
def test_generated_canonical_texts_are_fixed_points(text):
    assert format_text(text) == text


@given(commented_texts())
def test_fmt_is_idempotent_and_keeps_every_comment_in_order(text):
    once = format_text(text)
    assert format_text(once) == once
    assert comments(once) == comments(text)
    assert eantlang.loads(once) == eantlang.loads(text)
