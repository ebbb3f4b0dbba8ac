"""Properties of the editor-facing layers on any text: diagnostics, the analysis and the
scanner never fail, stay inside the text, and agree with the validator."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from eantlang import problems
from eantlang.language.diagnostics import check_text
from eantlang.language.highlight import scan
from eantlang.lsp.analysis import Analysis
from eantlang.testing.strategies import genome_texts

#: Text made of the language's own characters and a few others: mostly near-genomes.
NEAR = st.text(
    alphabet=st.sampled_from([*"NIBJFR0123/:=.-e #{}\n\tgenomeinputsoutputsx$", "é"]),
    max_size=80,
)


def _mutated(draw: st.DrawFn) -> str:
    text = draw(genome_texts(max_genomes=2))
    if text and draw(st.booleans()):
        k = draw(st.integers(0, len(text) - 1))
        text = text[:k] + draw(NEAR) + text[k + draw(st.integers(0, 3)) :]
    return text


mutated = st.composite(_mutated)()


@settings(max_examples=60)
@given(st.one_of(NEAR, mutated))
def test_diagnostics_and_analysis_never_fail_and_stay_in_the_text(text):
    genomes, found = check_text(text, "f.eant")
    lines = (text[1:] if text.startswith("\ufeff") else text).split("\n")
    for d in found:
        assert str(d).startswith(f"f.eant:{d.line}:{d.col}: error[{d.code}]: ")
        assert 1 <= d.line <= len(lines) and 1 <= d.col <= len(lines[d.line - 1]) + 1
        assert (d.end_line, d.end_col) > (d.line, d.col)
        if d.fix is not None:
            assert d.fix.col < d.fix.end_col <= len(lines[d.fix.line - 1]) + 1
    if genomes:  # the same problems as the validator, one diagnostic each
        assert len(found) == sum(len(problems(g)) for g in genomes)
    a = Analysis(text)
    for line in range(1, len(lines) + 1):
        for col in range(1, len(lines[line - 1]) + 2, 3):
            a.hover(line, col)
            a.definition(line, col)
            a.references(line, col)
            a.completions(line, col)
    a.symbols()
    assert "".join(t.text for t in scan(text)) == text


@settings(max_examples=40)
@given(genome_texts(max_genomes=2))
def test_valid_texts_have_no_diagnostics_and_every_jump_lands_on_its_neuron(text):
    assert check_text(text)[1] == []
    a = Analysis(text)
    for w in a.words:
        if w.head.kind in ("forward", "recurrent"):
            target = a.definition(w.head.line, w.head.col)
            assert target is not None
            line = a._lines[target.line - 1]
            assert line[target.col - 1 :].startswith(f"N{w.head.text[2:]}/")
