"""Highlighting: the Pygments lexer (registered as ``eant``), the TextMate grammar of
editors/ (read by a small tokeniser over its regexes, as an editor would), the VS Code
manifest beside it, and the docs hook that tags genome blocks."""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import pytest
from pygments import lex
from pygments.lexers import get_lexer_by_name, get_lexer_for_filename
from pygments.token import Error

from eantlang.language.highlight import EantLexer, scan

ROOT = Path(__file__).resolve().parents[2]
EDITORS = ROOT / "editors"
EXAMPLES = sorted((ROOT / "examples").glob("*.eant")) + sorted(
    (ROOT / "docs" / "tutorial").glob("*.eant")
)
GRAMMAR = json.loads((EDITORS / "eant.tmLanguage.json").read_text(encoding="utf-8"))


def test_pygments_finds_the_lexer_by_its_entry_point():
    for name in ("eant", "eantlang"):
        assert isinstance(get_lexer_by_name(name), EantLexer)
    assert isinstance(get_lexer_for_filename("controller.eant"), EantLexer)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_pygments_reads_every_example_without_error_tokens(path):
    text = path.read_text(encoding="utf-8")
    tokens = list(lex(text, EantLexer()))
    assert [v for t, v in tokens if t in Error] == []
    assert "".join(v for _, v in tokens) == text


def test_scanner_marks_what_is_not_the_language():
    kinds = [(t.kind, t.text) for t in scan("N0/2 Ix $ n1/2 Iy=5.\n") if t.kind != "space"]
    assert kinds == [
        ("neuron", "N0"),
        ("arity", "/2"),
        ("input", "Ix"),
        ("error", "$"),
        ("error", "n1/2"),
        ("error", "Iy=5."),
    ]


# -- the TextMate grammar ------------------------------------------------------------------


def _patterns(rule_list: list[dict]) -> list[dict]:
    """Expand ``include``s of the grammar's repository."""
    out: list[dict] = []
    for rule in rule_list:
        if "include" in rule:
            out.extend(_patterns([GRAMMAR["repository"][rule["include"][1:]]]))
        elif "patterns" in rule and "begin" not in rule and "match" not in rule:
            out.extend(_patterns(rule["patterns"]))
        else:
            out.append(rule)
    return out


def tm_tokens(text: str) -> list[tuple[int, int, int, str]]:
    """``(line, start, end, scope)`` of every scoped capture, by the TextMate rules: at each
    position the earliest match wins, the end pattern of the open rule first on a tie, then
    the patterns in order; begin/end rules push and pop."""
    out = []
    stack: list[dict] = []
    for number, line in enumerate(text.split("\n"), start=1):
        pos = 0
        while pos <= len(line):
            rules = _patterns(stack[-1]["patterns"] if stack else GRAMMAR["patterns"])
            best = None
            if stack:
                m = re.compile(stack[-1]["end"]).search(line, pos)
                if m is not None:
                    best = (m.start(), -1, m, None)
            for k, rule in enumerate(rules):
                m = re.compile(rule.get("match") or rule["begin"]).search(line, pos)
                if m is not None and (best is None or m.start() < best[0]):
                    best = (m.start(), k, m, rule)
            if best is None:
                break
            _, k, m, rule = best
            if rule is None:
                stack.pop()
            else:
                captures = rule.get("captures") or rule.get("beginCaptures") or {}
                if "name" in rule:
                    out.append((number, m.start(), m.end(), rule["name"]))
                for group, spec in captures.items():
                    if m.start(int(group)) >= 0:
                        out.append((number, m.start(int(group)), m.end(int(group)), spec["name"]))
                if "begin" in rule:
                    stack.append(rule)
            if m.end() > pos:
                pos = m.end()
            elif rule is not None and "begin" not in rule:
                pos += 1  # an empty match that changes nothing: go on past it
    return out


#: The scope each scanner kind must get from the grammar.
SCOPES = {
    "neuron": "entity.name.function.neuron.eant",
    "input": "variable.other.input.eant",
    "bias": "constant.language.bias.eant",
    "forward": "entity.name.tag.jumper.forward.eant",
    "recurrent": "entity.other.attribute-name.jumper.recurrent.eant",
    "comment": "comment.line.number-sign.eant",
    "keyword": "keyword.other.",
    "block": "entity.name.type.genome.eant",
    "declared": "variable.parameter.input.eant",
    "count": "constant.numeric.integer.eant",
}


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_textmate_grammar_reads_every_example_like_the_lexer(path):
    text = path.read_text(encoding="utf-8")
    found = tm_tokens(text)
    assert [t for t in found if t[3].startswith("invalid")] == []
    at = {(line, start): scope for line, start, _, scope in found}
    for tok in scan(text):
        if tok.kind in SCOPES:
            scope = at.get((tok.line, tok.col - 1))
            assert scope is not None and scope.startswith(SCOPES[tok.kind]), (tok, scope)


def test_textmate_grammar_marks_foreign_words_invalid():
    found = tm_tokens("genome g {\n  inputs x 1y\n  N0/2 Ix $ Iy=5.\n}\n")
    bad = [(line, s, e) for line, s, e, scope in found if scope.startswith("invalid")]
    assert bad == [(2, 11, 13), (3, 10, 11), (3, 12, 17)]


def test_vscode_manifest_points_at_the_grammar_and_configuration():
    manifest = json.loads((EDITORS / "package.json").read_text(encoding="utf-8"))
    (language,) = manifest["contributes"]["languages"]
    (grammar,) = manifest["contributes"]["grammars"]
    assert language["extensions"] == [".eant"] and grammar["language"] == language["id"]
    assert grammar["scopeName"] == GRAMMAR["scopeName"] == "source.eant"
    assert (EDITORS / grammar["path"]).is_file() and (EDITORS / language["configuration"]).is_file()
    config = json.loads((EDITORS / language["configuration"]).read_text(encoding="utf-8"))
    assert config["comments"]["lineComment"] == "#"


# -- the docs site -------------------------------------------------------------------------


def _hook():
    spec = importlib.util.spec_from_file_location(
        "mkdocs_highlight", ROOT / "docs" / "mkdocs_highlight.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_docs_hook_tags_genome_blocks_only():
    hook = _hook()
    page = (
        "```\nN0/2 Ix Iy  # a genome\n```\n\n```\neant check x.eant\n```\n\n```python\nN0/1\n```\n"
    )
    out = hook.on_page_markdown(page)
    assert out.startswith("```eant\nN0/2 Ix Iy")
    assert "```\neant check x.eant\n```" in out and "```python\nN0/1\n```" in out
