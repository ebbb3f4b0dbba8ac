"""What the commands print about a user's files: one line each, whatever the file is called
(a newline or an escape sequence in its name never reaches the terminal raw), every error
line starting with its command, unreadable files in the JSON of ``--format json``, a
did-you-mean for a Gymnasium id, one list of picture formats (``docs/cli.md``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EANT = Path(sys.executable).with_name("eant")
FIG5 = str(ROOT / "examples" / "fig5.eant")
HANDMADE = str(ROOT / "examples" / "crawler_handmade.eant")
DPOLE = str(ROOT / "examples" / "dpole_linear.eant")

#: A file name with a newline and an ANSI escape sequence (red text) in it.
HOSTILE = "evil\nname\x1b[31m.eant"
ESCAPED = "evil\\nname\\x1b[31m.eant"


def eant(*argv, cwd, stdin=None):
    env = {k: v for k, v in os.environ.items() if k != "EANT_DEBUG"}
    return subprocess.run(
        [str(EANT), *map(str, argv)],
        cwd=cwd,
        input=stdin,
        capture_output=True,
        env=env,
        timeout=300,
    )


def lines(r, status):
    err = r.stderr.decode("utf-8", "replace")
    assert r.returncode == status, err
    assert "Traceback" not in err and "internal error" not in err, err
    return err.splitlines()


# -- names with control characters -----------------------------------------------------------

COMMANDS = [
    ["check", "{}"],
    ["check", "-v", "{}"],
    ["fmt", "{}"],
    ["fmt", "--check", "{}"],
    ["eval", "{}", "--inputs", "[[1, 1]]"],
    ["draw", "{}", "--dot"],
    ["crawl", "{}"],
    ["evolve", "xor", "--from", "{}", "--quiet"],
]


def _argv(template, name):
    return [name if a == "{}" else a for a in template]


@pytest.mark.parametrize("template", COMMANDS, ids=lambda t: " ".join(t[:2]))
@pytest.mark.parametrize("kind", ["missing", "invalid"])
def test_a_name_with_a_newline_and_an_escape_stays_on_one_line(tmp_path, template, kind):
    if kind == "invalid":  # a genome problem, exit 1: the diagnostic's FILE is escaped too
        (tmp_path / HOSTILE).write_text("genome g {\n  inputs x\n  N0/1 Ix $\n}\n")
    r = eant(*_argv(template, HOSTILE), cwd=tmp_path)
    (line,) = lines(r, 2 if kind == "missing" else 1)
    assert "\x1b" not in line and ESCAPED in line, line
    if kind == "invalid":
        assert line.startswith(f"{ESCAPED}:3:") and ": error[syntax]:" in line, line


def test_escaped_names_on_stdout_and_in_other_lines(tmp_path):
    (tmp_path / HOSTILE).write_text("genome g {\n inputs x\n  N0/1 Ix\n}\n")
    r = eant("check", "-v", HOSTILE, cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.decode() == f"{ESCAPED}: ok (1 genome)\n"
    (line,) = lines(eant("fmt", "--check", HOSTILE, cwd=tmp_path), 1)
    assert line == f"{ESCAPED}: not in canonical form (run 'eant fmt --write {ESCAPED}')"
    # A JSON report keeps the real name (JSON escapes it itself).
    r = eant("fmt", "--check", "--format", "json", HOSTILE, cwd=tmp_path)
    assert json.loads(r.stderr)[0]["file"] == HOSTILE
    # The full form: every line of the diagnostic.
    (tmp_path / HOSTILE).write_text("genome g {\n  inputs x\n  N0/1 Iz\n}\n")
    r = eant("check", "--format", "full", HOSTILE, cwd=tmp_path)
    assert r.returncode == 1 and b"\x1b" not in r.stderr
    assert r.stderr.decode().startswith(f"{ESCAPED}:3:8:")


def test_an_evolve_out_with_control_characters_is_escaped(tmp_path):
    r = eant("evolve", "xor", "--budget", "20", "--quiet", "--out", "run\x1b]0;x\x07", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert b"\x1b" not in r.stdout and b"results in run\\x1b]0;x\\x07" in r.stdout


# -- every error line starts with its command ---------------------------------------------------


@pytest.mark.parametrize(
    "argv",
    [
        ["check", "missing.eant"],
        ["check", "empty"],
        ["check", "latin1.eant"],
        ["check", "--genome", "nope", FIG5],
        ["fmt", "missing.eant"],
        ["fmt", "empty"],
        ["fmt", "-"],
        ["eval", "missing.eant", "--inputs", "[[1]]"],
        ["eval", FIG5, "--inputs", "[[1]"],
        ["draw", "missing.eant", "--dot"],
        ["draw", FIG5, "-o", "x.gif"],
        ["mutate", "missing.eant", "--seed", "1"],
        ["cross", "missing.eant", FIG5, "--seed", "1"],
        ["cross", "-", "-", "--seed", "1"],
        ["crawl", "missing.eant"],
        ["crawl"],
        ["evolve", "xor", "--from", "missing.eant"],
        ["evolve", "--resume", "nowhere"],
        ["trial", "crawler", "missing.eant"],
        ["export", "missing.eant", "--to", "python", "-o", "x.py"],
        ["lsp", "--bogus"],
    ],
    ids=lambda a: " ".join(a[:2]),
)
def test_every_error_line_starts_with_its_command(tmp_path, argv):
    (tmp_path / "empty").mkdir()
    (tmp_path / "latin1.eant").write_bytes(b"genome a {\n  inputs x\n  N0/1 Ix  # caf\xe9\n}\n")
    r = eant(*argv, cwd=tmp_path, stdin=b"\xff\n")
    (line,) = lines(r, 2)
    assert line.startswith(f"eant {argv[0]}: error: "), line


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs")
@pytest.mark.parametrize("command", ["check", "fmt", "eval", "draw", "crawl"])
def test_a_fifo_is_refused_with_the_commands_prefix(tmp_path, command):
    os.mkfifo(tmp_path / "pipe.eant")
    extra = {"eval": ["--inputs", "[[1]]"], "draw": ["--dot"]}.get(command, [])
    (line,) = lines(eant(command, "pipe.eant", *extra, cwd=tmp_path), 2)
    assert line == f"eant {command}: error: pipe.eant: cannot read: a FIFO, not a regular file"


def test_problems_of_the_input_keep_their_file_prefix(tmp_path):
    (tmp_path / "bad.eant").write_text("N0/1 Iq Ix\n")
    (line,) = lines(eant("check", "bad.eant", cwd=tmp_path), 1)
    assert line.startswith("bad.eant:1:")
    (tmp_path / "loose.eant").write_text("genome a {\ninputs x\n N0/1    Ix\n}\n")
    (line,) = lines(eant("fmt", "--check", "loose.eant", cwd=tmp_path), 1)
    assert line.startswith("loose.eant: not in canonical form")


# -- check --format json reports unreadable files ------------------------------------------------


def test_check_json_reports_a_missing_file(tmp_path):
    (tmp_path / "empty").mkdir()
    r = eant("check", "--format", "json", "missing.eant", FIG5, "empty", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr == b""
    found = json.loads(r.stdout)
    assert [(d["file"], d["code"], d["message"]) for d in found] == [
        ("missing.eant", "unreadable", "no such file"),
        ("empty", "unreadable", "no .eant files in this directory"),
    ]
    assert found[0]["line"] == 1 and found[0]["severity"] == "error"


def test_check_json_reports_a_genome_name_that_is_not_in_the_file(tmp_path):
    # Every outcome of --format json is the array: a --genome that names no block too, with
    # the exit status of the usage error it is (2), the valid files' genomes checked.
    (tmp_path / "two.eant").write_text("genome a {\n  N0/1 Ix\n}\ngenome fig {\n  N0/1 Ix\n}\n")
    r = eant("check", "--format", "json", "--genome", "fig", FIG5, "two.eant", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr == b""
    (d,) = json.loads(r.stdout)
    assert (d["file"], d["code"], d["line"], d["col"]) == (FIG5, "no-genome", 1, 1)
    assert d["message"] == "no genome named 'fig' (genomes: 'fig5')"
    assert d["help"] == "did you mean `fig5`?"
    r = eant("check", "--genome", "fig", FIG5, cwd=tmp_path)  # the same, as a line
    assert r.returncode == 2 and r.stdout == b""
    line = f"eant check: error: {FIG5}: no genome named 'fig' (genomes: 'fig5')\n"
    assert r.stderr.decode() == line


def test_json_reports_the_line_of_a_byte_that_is_not_utf8(tmp_path):
    data = b"genome a {\n  inputs x\n  N0/1 Ix  # caf\xe9\n}\n"
    r = eant("check", "--format", "json", "-", cwd=tmp_path, stdin=data)
    assert r.returncode == 2
    (d,) = json.loads(r.stdout)
    assert (d["file"], d["line"], d["message"]) == ("-", 3, "not UTF-8 text (byte 38)")
    r = eant("fmt", "--format", "json", "missing.eant", cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == b""
    assert json.loads(r.stderr)[0]["code"] == "unreadable"


# -- a did-you-mean for a Gymnasium id -----------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "close"),
    [
        (["evolve", "gym:CartPol-v1", "--quiet"], "gym:CartPole-v1"),
        (["trial", "gym:CartPol-v1", FIG5], "gym:CartPole-v1"),
        (["evolve", "gym:eantlang/Crawler-v1", "--quiet"], "gym:eantlang/Crawler-v0"),
    ],
)
def test_a_misspelt_gym_id_gets_a_did_you_mean(tmp_path, argv, close):
    pytest.importorskip("gymnasium")
    (line,) = lines(eant(*argv, cwd=tmp_path), 2)
    assert line.startswith(f"eant {argv[0]}: error: gym: ")
    assert f"(did you mean '{close}'?)" in line
    assert list(tmp_path.iterdir()) == []


# -- one list of picture formats -----------------------------------------------------------------

PICTURES = [
    ["draw", HANDMADE, "-o", "{}"],
    ["crawl", HANDMADE, "--steps", "10", "--plot", "{}"],
    ["trial", "crawler", HANDMADE, "--steps", "10", "--plot", "{}"],
    ["trial", "dpole", DPOLE, "--steps", "10", "--plot", "{}"],
]


@pytest.mark.parametrize("template", PICTURES, ids=lambda t: " ".join(t[:2]))
def test_every_picture_takes_the_same_formats(tmp_path, template):
    from eantlang.cli._common import PICTURE_FORMATS
    from eantlang.pictures.draw import FORMATS

    assert PICTURE_FORMATS == ("svg", "png", "pdf") and set(PICTURE_FORMATS) <= set(FORMATS)
    flag = template[-2]
    for fmt in PICTURE_FORMATS:
        name = f"p.{fmt.upper() if fmt == 'png' else fmt}"
        r = eant(*_argv(template, name), cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        head = (tmp_path / name).read_bytes()[:1000]
        assert {"svg": b"<svg", "png": b"PNG", "pdf": b"%PDF"}[fmt] in head
    for name in ("p.jpg", "p", "p.svg.txt"):
        (line,) = lines(eant(*_argv(template, name), cwd=tmp_path), 2)
        assert line.startswith(f"eant {template[0]}: error: argument {flag}: {name!r} has ")
        assert line.endswith("; use .svg, .png or .pdf")
        assert not (tmp_path / name).exists()
