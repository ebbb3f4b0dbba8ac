"""Diagnostics (eantlang.language.diagnostics): spans, help, the CLI's --format and the
JSON form."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys

import pytest

from eantlang import loads, problems
from eantlang.cli import main
from eantlang.cli._report import resolve
from eantlang.language.diagnostics import Diagnostic, Fix, check_text, excerpt


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def only(text: str, code: str | None = None) -> Diagnostic:
    _, found = check_text(text, "f.eant")
    if code is not None:
        found = [d for d in found if d.code == code]
    assert len(found) == 1, found
    return found[0]


CASES = [
    ("", "empty"),
    ("N0/2 Ix\n  N1/0\n", "arity"),
    ("N0/2 N1/1 Ix\n  N1/1 Iy\n", "duplicate-id"),
    ("N0/1 Ix\n  Iy\n", "orphan"),
    ("N0/1 Ix\n  N1/3 Ix Iy\n", "incomplete"),
    ("genome g {\n  outputs 2\n  N0/1 Ix\n}\n", "outputs"),
    ("N0/2 Ix\n  JR4\n", "unknown-source"),
    ("N0/2 N1/2 Ix\n  JF2 N2/1 Iy\n", "forward-depth"),
    ("genome g {\n  inputs x\n  N0/2 Ix\n    Iy\n}\n", "unknown-input"),
    ("N0/1 N1/1:softmax Ix", "unknown-activation"),
    ("N0/1 Ix=1e999", "non-finite"),
    ("N0/1\n  Ix=5.\n", "syntax"),
]


@pytest.mark.parametrize(("text", "code"), CASES)
def test_first_line_is_the_validators_problem(text, code):
    """Where no neuron is to blame, the first line is exactly the problem's line."""
    d = only(text, code)
    if code != "syntax":
        (p,) = [p for p in problems(loads(text, file="f.eant")[0]) if p.code == code]
        assert str(d) == str(p)
    assert str(d).startswith(f"f.eant:{d.line}:{d.col}: error[{code}]: ")
    assert (d.end_line, d.end_col) > (d.line, d.col)


def test_span_covers_the_gene():
    d = only("N0/2 Ix\n  JR4=0.5 B\n", "unknown-source")
    assert (d.line, d.col, d.end_line, d.end_col) == (2, 3, 2, 10)
    assert d.render("N0/2 Ix\n  JR4=0.5 B\n").splitlines() == [
        "f.eant:2:3: error[unknown-source]: JR4 reads neuron 4, which the genome does not have",
        " 2 |   JR4=0.5 B",
        "   |   ^^^^^^^",
        "help: the genome's neurons are N0",
    ]


def test_excerpt_keeps_the_caret_under_tabs():
    assert excerpt("N0/1\n\tIx $", 2, 5) == " 2 |  Ix $\n   |     ^"
    assert excerpt("N0/1", 9, 1) == ""


@pytest.mark.parametrize(
    ("text", "code", "hint"),
    [
        (
            "genome g {\n  inputs theta touch\n  N0/2 Itheta Itouhc\n}\n",
            "unknown-input",
            "`Itouch`",
        ),
        ("N0/1:tnah Ix\n", "unknown-activation", "`tanh`"),
        ("genome g {\n  activation sigmod\n  N0/1 Ix\n}\n", "unknown-activation", "`sigmoid`"),
        ("N0/2 N13/1 Ix JR31\n", "unknown-source", "`JR13`"),
        ("genome g {\n  input x\n  N0/1 Ix\n}\n", "syntax", "`inputs`"),
        ("N0/1 Ix=+1\n", "syntax", "`Ix=1`"),
        ("N0/1 jf0\n", "syntax", "`JF0`"),
    ],
)
def test_did_you_mean(text, code, hint):
    d = only(text, code)
    assert d.help is not None and f"did you mean {hint}" in d.help, d.help


def test_outputs_points_at_the_neuron_that_takes_one_input_too_many():
    text = "genome g {\n  outputs 2\n  N0/4 Ix Iy Iz\n  N1/1 Ix\n}\n"
    d = only(text, "outputs")
    assert (d.line, d.col) == (3, 3)
    assert "`N0/3`" in d.help and "N1 (line 4)" in d.help


def test_outputs_points_at_the_neuron_that_takes_one_input_too_few():
    d = only("genome g {\n  outputs 1\n  N0/2 Ix Iy N1/1 Iz\n}\n", "outputs")
    assert (d.line, d.col) == (3, 3) and "`N0/3`" in d.help


def test_outputs_stays_at_the_header_when_no_neuron_is_to_blame():
    d = only("genome g {\n  outputs 2\n  N0/1 Ix\n}\n", "outputs")
    assert (d.line, d.col, d.end_col) == (2, 3, 12)


def test_incomplete_and_orphan_suggest_the_arity():
    (inner,) = [d for d in check_text("N0/1 N1/3 Ix Iy\n")[1] if d.col == 6]
    assert "write `N1/2`" in inner.help
    assert "write `N0/3`" in only("N0/2 Ix Iy Iz\n", "orphan").help
    assert "these 2 genes" in check_text("N0/1 Ix Iy Iz\n")[1][0].help


def test_check_full_format_shows_caret_and_help(capsys, write_file):
    path = write_file("bad.eant", "N0/2 Ix Iy Iz\n")
    status, out, err = run(capsys, "check", "--format", "full", path)
    assert status == 1 and out == ""
    assert err.splitlines() == [
        f"{path}:1:12: error[orphan]: Iz stands outside every sub-network; the genome must be "
        "a sequence of sub-networks, each starting with a neuron",
        " 1 | N0/2 Ix Iy Iz",
        "   |            ^^",
        "help: N0/2 is complete before this gene; if it should read it, write `N0/3`",
    ]


def test_short_format_is_the_default_off_a_terminal(capsys, write_file):
    path = write_file("bad.eant", "N0/2 Ix Iy Iz\n")
    assert run(capsys, "check", path)[2].count("\n") == 1

    class Tty(io.StringIO):
        def isatty(self):
            return True

    assert resolve(None, Tty()) == "full" and resolve(None, io.StringIO()) == "short"
    assert resolve("json", Tty()) == "json"


def test_check_json(capsys, write_file, examples_dir):
    bad = write_file("bad.eant", "genome g {\n  inputs x\n  N0/2 Ix Iy\n}\n")
    status, out, err = run(capsys, "check", "--format", "json", bad, examples_dir / "fig5.eant")
    assert status == 1 and err == ""
    (d,) = json.loads(out)
    assert d == {
        "file": bad,
        "line": 3,
        "col": 11,
        "end": {"line": 3, "col": 13},
        "code": "unknown-input",
        "severity": "error",
        "message": "input 'y' is not among the declared inputs (x)",
        "help": "add `y` to the block's `inputs` header",
        "fix": None,
    }
    assert run(capsys, "check", "--format", "json", examples_dir) == (0, "[]\n", "")


def test_check_json_syntax_error_and_missing_file(capsys, write_file, tmp_path):
    bad = write_file("s.eant", "N0/2 Ix\nIy $\n")
    status, out, err = run(capsys, "check", "--format", "json", bad, tmp_path / "none.eant")
    # The missing file is in the JSON too (code "unreadable"), with its exit status.
    assert status == 2 and err == ""
    d, missing = json.loads(out)
    assert (d["code"], d["line"], d["col"], d["end"]) == ("syntax", 2, 4, {"line": 2, "col": 5})
    assert (missing["code"], missing["message"]) == ("unreadable", "no such file")


def test_fmt_json_on_stderr(capsys, write_file):
    bad = write_file("s.eant", "N0/1 Ix=5.\n")
    status, out, err = run(capsys, "fmt", "--format", "json", bad)
    assert status == 1 and out == ""
    (d,) = json.loads(err)
    assert d["code"] == "syntax" and d["help"] == "did you mean `Ix=5.0`?"
    messy = write_file("m.eant", "N0/1   Ix\n")
    status, out, err = run(capsys, "fmt", "--check", "--format", "json", messy)
    assert status == 1 and out == ""
    (d,) = json.loads(err)
    assert (d["code"], d["line"], d["help"]) == ("format", 1, "the canonical line is: N0/1 Ix")


def test_other_commands_render_problems_too(capsys, write_file):
    path = write_file("bad.eant", "N0/2 Ix\n")
    status, out, err = run(capsys, "eval", path, "--inputs", "[[1]]")
    assert status == 1 and out == ""
    assert err.splitlines() == [
        f"{path}:1:1: error[incomplete]: the genome ends before neuron N0 has all its inputs "
        "(1 of 2)"
    ]
    bad = write_file("s.eant", "N0/1 Ix=+1\n")
    status, _, err = run(capsys, "draw", bad, "--dot")
    assert status == 1 and err.startswith(f"{bad}:1:6: error[syntax]: ")
    assert err.count("\n") == 1


def test_fixes_are_the_edits_the_help_suggests():
    text = "genome g {\n  inputs theta touch\n  activation sigmod\n  N10/2:tnah Itouhc=2 JR1=3\n}\n"
    fixes = [d.fix for d in check_text(text)[1]]
    assert None not in fixes and Fix(3, 14, 20, "sigmoid") in fixes  # the header's value
    edits = {(f.line, f.col, f.end_col, f.text) for f in fixes}
    assert (4, 9, 13, "tanh") in edits  # the activation only
    assert (4, 14, 20, "Itouch") in edits  # the gene, its weight kept
    assert (4, 23, 26, "JR10") in edits
    fixed = text.split("\n")
    for f in sorted(fixes, key=lambda f: -f.col):
        row = fixed[f.line - 1]
        fixed[f.line - 1] = row[: f.col - 1] + f.text + row[f.end_col - 1 :]
    assert check_text("\n".join(fixed))[1] == []


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs a pseudo-terminal")
def test_a_terminal_gets_the_full_form_by_default(tmp_path):
    (tmp_path / "bad.eant").write_text("N0/2 Ix Iy Iz\n", encoding="utf-8")
    parent, child = os.openpty()
    try:
        done = subprocess.run(
            [sys.executable, "-m", "eantlang.cli", "check", "bad.eant"],
            cwd=tmp_path,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=child,
            timeout=120,
        )
        os.close(child)
        child = -1
        seen = b""
        while True:
            try:
                chunk = os.read(parent, 4096)
            except OSError:  # the terminal's other end is closed: all is read
                break
            if not chunk:
                break
            seen += chunk
    finally:
        os.close(parent)
        if child >= 0:
            os.close(child)
    assert done.returncode == 1
    lines = seen.decode().replace("\r\n", "\n").splitlines()
    assert lines[0].startswith("bad.eant:1:12: error[orphan]: ")
    assert lines[1:] == [
        " 1 | N0/2 Ix Iy Iz",
        "   |            ^^",
        "help: N0/2 is complete before this gene; if it should read it, write `N0/3`",
    ]
