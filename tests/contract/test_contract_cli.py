"""The command-line contract (docs/cli.md), rows check, fmt, eval, draw, mutate and
cross, and its general rules, read as an outside tester would.

Most cases run ``eantlang.cli.main`` in the process (fast); a few run the installed ``eant``
console script, to see exactly what a user sees: stdout parsed with ``json.loads``, exit
statuses, one line per error on stderr and never a traceback.
"""

from __future__ import annotations

import importlib.metadata
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import eantlang
from eantlang import Network, loads, problems
from eantlang.cli import main
from eantlang.testing.strategies import genomes, input_sequences

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
EANT = str(Path(sys.executable).with_name("eant"))
ERROR = re.compile(r"^(?P<file>.+):(?P<line>\d+):(?P<col>\d+): error\[(?P<code>[a-z-]+)\]: \S.*$")
OPS = ("add-subnetwork", "add-forward", "add-recurrent", "add-bias", "remove-connection")


def run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def script(*argv: str, env: dict | None = None, cwd: str | Path | None = None):
    return subprocess.run(
        [EANT, *map(str, argv)], capture_output=True, text=True, timeout=60, env=env, cwd=cwd
    )


def one_line(err: str) -> str:
    lines = err.strip("\n").split("\n")
    assert len(lines) == 1 and lines[0].strip(), err
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture
def put(tmp_path):
    def put(name: str, text: str | bytes) -> Path:
        path = tmp_path / name
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, encoding="utf-8", newline="")
        return path

    return put


# -- general rules -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "command", ["check", "fmt", "eval", "draw", "mutate", "cross", "crawl", "evolve"]
)
def test_every_command_has_help(capsys, command):
    status, out, err = run(capsys, command, "--help")
    assert status == 0 and err == ""
    assert "usage:" in out and command in out


def test_top_level_help(capsys):
    status, out, _ = run(capsys, "--help")
    assert status == 0
    for command in ("check", "fmt", "eval", "draw", "mutate", "cross"):
        assert command in out


def test_version_by_the_console_script():
    r = script("--version")
    assert r.returncode == 0
    version = importlib.metadata.version("eantlang")
    assert version in r.stdout and version == eantlang.__version__


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["nonsense"],
        ["check"],
        ["fmt"],
        ["eval", "x.eant"],
        ["draw", "x.eant"],
        ["mutate", "x.eant"],
        ["cross", "x.eant"],
        ["check", "--no-such-option", "x.eant"],
        ["mutate", str(EXAMPLES / "fig5.eant"), "--seed", "zero"],
        ["mutate", str(EXAMPLES / "fig5.eant"), "--seed", "1", "--op", "add-everything"],
        ["mutate", str(EXAMPLES / "fig5.eant"), "--seed", "1", "--count", "many"],
        ["draw", str(EXAMPLES / "fig5.eant"), "--view", "side"],
        ["draw", str(EXAMPLES / "fig5.eant"), "--dot", "-o", "x.svg"],
    ],
)
def test_usage_errors_exit_2_with_one_line(capsys, argv):
    status, out, err = run(capsys, *argv)
    assert status == 2 and out == ""
    one_line(err)


@pytest.mark.parametrize(
    "argv",
    [
        ["check", "{missing}"],
        ["fmt", "{missing}"],
        ["eval", "{missing}", "--inputs", "[[1, 1]]"],
        ["draw", "{missing}", "--dot"],
        ["mutate", "{missing}", "--seed", "1"],
        ["cross", "{missing}", "{fig5}", "--seed", "1"],
        ["check", "{binary}"],
        ["fmt", "{binary}"],
        ["eval", "{binary}", "--inputs", "[[1, 1]]"],
        ["draw", "{binary}", "--dot"],
        ["mutate", "{binary}", "--seed", "1"],
        ["cross", "{fig5}", "{binary}", "--seed", "1"],
        ["check", "{dir}"],
    ],
)
def test_unreadable_files_exit_2_with_one_line(capsys, tmp_path, argv):
    (tmp_path / "empty_dir").mkdir()
    (tmp_path / "bin.eant").write_bytes(b"N0/1 Ix=0.5 \xff\xfe\n")
    names = {
        "missing": tmp_path / "missing.eant",
        "binary": tmp_path / "bin.eant",
        "fig5": EXAMPLES / "fig5.eant",
        "dir": tmp_path / "empty_dir",
    }
    status, out, err = run(capsys, *(a.format(**names) for a in argv))
    assert status == 2 and out == ""
    line = one_line(err)
    assert "error" in line or str(tmp_path) in line


def test_no_traceback_from_the_console_script(tmp_path):
    (tmp_path / "bad.eant").write_text("N0/2 Ix\n", encoding="utf-8")
    (tmp_path / "bin.eant").write_bytes(b"\xff")
    cases = [
        (["eval", "bad.eant", "--inputs", "[[1]]"], 1),
        (["check", "bin.eant"], 2),
        ([], 2),
    ]
    for argv, status in cases:
        r = script(*argv, cwd=tmp_path)
        assert r.returncode == status, (argv, r.stderr)
        assert "Traceback" not in r.stderr and r.stdout == ""
        line = one_line(r.stderr)
        if status == 1:
            assert ERROR.match(line) and line.startswith("bad.eant:"), line


# -- eant check ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "code", "line", "col"),
    [
        ("", "empty", 1, 1),
        ("N0/2 Ix\n  N1/0\n", "arity", 2, 3),
        ("N0/2 N1/1 Ix\n  N1/1 Iy\n", "duplicate-id", 2, 3),
        ("N0/1 Ix\n  Iy\n", "orphan", 2, 3),
        ("N0/1 Ix\n  N1/3 Ix Iy\n", "incomplete", 2, 3),
        ("genome g {\n  outputs 2\n  N0/1 Ix\n}\n", "outputs", 2, 3),
        ("N0/2 Ix\n  JR4\n", "unknown-source", 2, 3),
        ("N0/2 N1/2 Ix\n  JF2 N2/1 Iy\n", "forward-depth", 2, 3),
        ("genome g {\n  inputs x\n  N0/2 Ix\n    Iy\n}\n", "unknown-input", 4, 5),
        ("N0/1 N1/1:softmax Ix", "unknown-activation", 1, 6),
        ("genome g {\n  activation softmax\n  N0/1 Ix\n}\n", "unknown-activation", 2, 3),
        ("N0/1 Ix=1e999", "non-finite", 1, 6),
        ("N0/1\n  Ix=5.\n", "syntax", 2, 3),
        ("N0/1\n  Ix=+1\n", "syntax", 2, 3),
        ("N0/1\n  Ix=inf\n", "syntax", 2, 3),
        ("N0/1\n  Ix=nan\n", "syntax", 2, 3),
        ("genome g {\n  outputs 1\n  outputs 1\n  N0/1 Ix\n}\n", "syntax", 3, 3),
        ("genome g {\n  N0/1 Ix\n  inputs x\n}\n", "syntax", 3, 3),
        ("genome g {\n  N0/1 Ix\n}\ngenome g {\n  N0/1 Ix\n}\n", "syntax", 4, 8),
    ],
)
def test_check_prints_the_problem_at_its_position(capsys, put, text, code, line, col):
    path = put("p.eant", text)
    status, out, err = run(capsys, "check", path)
    assert status == 1 and out == ""
    got = one_line(err)
    m = ERROR.match(got)
    assert m, got
    assert (m["file"], int(m["line"]), int(m["col"]), m["code"]) == (str(path), line, col, code)


def test_check_names_the_file_as_given(capsys, put, tmp_path, monkeypatch):
    put("bad.eant", "N0/1 Ix Iy\n")
    r = script("check", "bad.eant", cwd=tmp_path)
    assert r.returncode == 1 and r.stdout == ""
    assert one_line(r.stderr).startswith("bad.eant:1:9: error[orphan]: ")
    monkeypatch.chdir(tmp_path)
    for given_name in (
        "./bad.eant",
        str(tmp_path / "bad.eant"),
        "../" + tmp_path.name + "/bad.eant",
    ):
        status, out, err = run(capsys, "check", given_name)
        assert status == 1 and out == ""
        assert one_line(err).startswith(f"{given_name}:1:9: error[orphan]: ")


def test_check_valid_files_exit_0_silently(capsys):
    paths = [EXAMPLES / f for f in ("fig5.eant", "xor.eant", "crawler_initial.eant")]
    status, out, err = run(capsys, "check", *paths)
    assert status == 0 and err == "" and out == ""


def test_check_the_contract_example(fig5_text, capsys, put):
    assert run(capsys, "check", put("fig5.eant", fig5_text))[0] == 0


def test_check_prints_every_problem_of_every_file(capsys, put):
    a = put("a.eant", "genome g {\n  inputs x\n  outputs 3\n  N0/2 Iq JR9\n  N0/1:foo\n}\n")
    b = put("b.eant", "N0/1 Ix\n")
    c = put("c.eant", "N0/1 Ix Iy\n")
    status, _, err = run(capsys, "check", a, b, c)
    assert status == 1
    lines = err.strip().split("\n")
    assert all(ERROR.match(x) for x in lines), lines
    codes = sorted(ERROR.match(x)["code"] for x in lines if x.startswith(str(a)))
    assert codes == sorted(
        [
            "outputs",
            "unknown-input",
            "unknown-source",
            "duplicate-id",
            "unknown-activation",
            "incomplete",
        ]
    )
    of_c = [x for x in lines if x.startswith(f"{c}:")]
    assert len(of_c) == 1 and of_c[0].startswith(f"{c}:1:9: error[orphan]: ")
    assert not any(x.startswith(str(b)) for x in lines)


def test_check_a_missing_file_among_others(capsys, put):
    good = put("good.eant", "N0/1 Ix\n")
    status, _, err = run(capsys, "check", good, good.with_name("missing.eant"))
    assert status == 2
    assert "missing.eant" in one_line(err)


def test_check_several_blocks_and_genome_name(capsys, put):
    path = put("two.eant", "genome a {\n  N0/1 Ix\n}\ngenome b {\n  N0/2 Ix\n}\n")
    status, _, err = run(capsys, "check", path)
    assert status == 1 and ERROR.match(one_line(err))["code"] == "incomplete"
    assert run(capsys, "check", path, "--genome", "a")[0] == 0
    assert run(capsys, "check", path, "--genome", "b")[0] == 1


# -- eant fmt ------------------------------------------------------------------------------


def test_fmt_prints_the_canonical_text(fig5_text, capsys, put):
    path = put("fig5.eant", fig5_text)
    status, out, err = run(capsys, "fmt", path)
    assert status == 0 and err == ""
    assert loads(out) == loads(fig5_text)
    assert out == eantlang.dumps(loads(fig5_text)) or "#" in out
    # Formatting is idempotent.
    again = put("again.eant", out)
    assert run(capsys, "fmt", again)[1] == out
    assert run(capsys, "fmt", "--check", again)[0] == 0


def test_fmt_keeps_the_comments(fig5_text, capsys, put):
    _, out, _ = run(capsys, "fmt", put("fig5.eant", fig5_text))
    for comment in re.findall(r"#.*", fig5_text):
        assert comment.rstrip() in out
    # Also the comments of headers that the canonical form leaves out.
    text = (
        "genome g {\n  # before\n  inputs  # none\n  activation linear  # the default\n"
        "  N0/1 B\n}\n"
    )
    _, out, _ = run(capsys, "fmt", put("h.eant", text))
    assert re.findall(r"#.*", out) == ["# before", "# none", "# the default"]
    assert loads(out) == loads(text)
    assert run(capsys, "fmt", put("h2.eant", out))[1] == out


def test_fmt_check_exits_1_when_not_canonical(capsys, put):
    path = put("messy.eant", "N0/2   Ix=0.50\n Iy=1E3\n")
    status, out, err = run(capsys, "fmt", "--check", path)
    assert status == 1 and out == ""
    assert str(path) in one_line(err)
    assert path.read_text() == "N0/2   Ix=0.50\n Iy=1E3\n"  # --check alone writes nothing


def test_fmt_write_rewrites_in_place(capsys, put):
    path = put("messy.eant", "N0/2   Ix=0.50\n Iy=1E3\n")
    status, _, _ = run(capsys, "fmt", "--write", path)
    assert status == 0
    text = path.read_text()
    assert text == "N0/2 Ix=0.5 Iy=1000\n"
    assert run(capsys, "fmt", "--check", path)[0] == 0


def test_fmt_of_canonical_files_is_the_identity(capsys, put):
    for example in sorted(EXAMPLES.glob("*.eant")):
        status, out, _ = run(capsys, "fmt", example)
        assert status == 0 and out == example.read_text(encoding="utf-8"), example


def test_fmt_refuses_syntax_errors_with_one_line(capsys, put):
    path = put("bad.eant", "N0/1 Ix=5.\n")
    status, out, err = run(capsys, "fmt", path)
    assert status == 1 and out == ""
    m = ERROR.match(one_line(err))
    assert m and (m["file"], m["line"], m["col"], m["code"]) == (str(path), "1", "6", "syntax")


@given(st.lists(genomes(max_neurons=5), min_size=1, max_size=3))
@settings(max_examples=25, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_fmt_idempotent_on_random_files(capsys, tmp_path, items):
    if len(items) > 1:
        items = [g.replace(name=f"g{k}") for k, g in enumerate(items)]
    path = tmp_path / "r.eant"
    path.write_text(eantlang.dumps(items), encoding="utf-8")
    status, out, _ = run(capsys, "fmt", path)
    assert status == 0 and out == path.read_text()
    assert run(capsys, "fmt", "--check", path)[0] == 0


# -- eant eval -----------------------------------------------------------------------------


def test_eval_figure_5_as_a_user_sees_it():
    r = script("eval", EXAMPLES / "fig5.eant", "--inputs", "[[1, 1], [1, 1]]")
    assert r.returncode == 0 and r.stderr == ""
    result = json.loads(r.stdout)
    assert isinstance(result, list) and len(result) == 2
    assert all(isinstance(row, list) and len(row) == 1 for row in result)
    assert result[0][0] == pytest.approx(0.654, abs=1e-12)
    assert result[1][0] == pytest.approx(0.68016, abs=1e-12)
    assert result == [[0.654], [0.68016]]


def test_eval_the_contract_example_and_genome_name(fig5_text, capsys, put):
    two = fig5_text + "\ngenome other {\n  N0/1 Ix=2\n}\n"
    path = put("two.eant", two)
    status, out, _ = run(capsys, "eval", path, "--inputs", "[[1, 1], [1, 1]]", "--genome", "fig5")
    assert status == 0 and json.loads(out) == [[0.654], [0.68016]]
    status, out, _ = run(capsys, "eval", path, "--inputs", "[[3], [4]]", "--genome", "other")
    assert status == 0 and json.loads(out) == [[6.0], [8.0]]
    status, out, err = run(capsys, "eval", path, "--inputs", "[[1, 1]]")
    assert status == 2 and out == "" and "--genome" in one_line(err)
    status, out, err = run(capsys, "eval", path, "--inputs", "[[1, 1]]", "--genome", "nope")
    assert status == 2 and out == "" and "nope" in one_line(err)


def test_eval_carries_recurrent_state_across_steps(capsys, put):
    path = put("r.eant", "N0/2=10 Ix JR0=0.5\n")
    status, out, _ = run(capsys, "eval", path, "--inputs", "[[1], [2], [0], [0]]")
    assert status == 0 and json.loads(out) == [[10.0], [25.0], [12.5], [6.25]]


def test_eval_feeds_values_in_input_order(capsys, put):
    path = put("o.eant", "genome g {\n  inputs y u x\n  N0/2 Ix=1 Iy=10\n  N1/1 Iu\n}\n")
    status, out, _ = run(capsys, "eval", path, "--inputs", "[[1, 100, 2]]")
    assert status == 0 and json.loads(out) == [[12.0, 100.0]]
    bare = put("b.eant", "N0/2 Iy=10 Ix\n")  # inputs in order of first appearance: y x
    status, out, _ = run(capsys, "eval", bare, "--inputs", "[[1, 2]]")
    assert status == 0 and json.loads(out) == [[12.0]]


def test_eval_no_steps_and_no_inputs(capsys, put):
    assert json.loads(run(capsys, "eval", EXAMPLES / "fig5.eant", "--inputs", "[]")[1]) == []
    path = put("bias.eant", "N0/1 B=0.25\n")
    status, out, _ = run(capsys, "eval", path, "--inputs", "[[], []]")
    assert status == 0 and json.loads(out) == [[0.25], [0.25]]


def test_eval_of_an_invalid_genome_exits_1(capsys, put):
    path = put("bad.eant", "N0/2 Ix\n")
    status, out, err = run(capsys, "eval", path, "--inputs", "[[1]]")
    assert status == 1 and out == ""
    m = ERROR.match(one_line(err))
    assert m and m["file"] == str(path) and m["code"] == "incomplete"


@pytest.mark.parametrize(
    "inputs", ["[[1]]", "[[1, 2, 3]]", "[1, 1]", "{}", '[[1, "a"]]', "not json", "[[1, 1]"]
)
def test_eval_bad_inputs_are_one_line_errors(capsys, inputs):
    status, out, err = run(capsys, "eval", EXAMPLES / "fig5.eant", "--inputs", inputs)
    assert status == 2 and out == ""
    one_line(err)


@given(st.data())
@settings(max_examples=25, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_eval_agrees_with_network_over_steps(capsys, tmp_path, data):
    genome = data.draw(genomes(max_neurons=6))
    steps = data.draw(input_sequences(genome, min_steps=1, max_steps=4))
    path = tmp_path / "g.eant"
    path.write_text(eantlang.dumps(genome), encoding="utf-8")
    status, out, err = run(capsys, "eval", path, "--inputs", json.dumps(steps.tolist()))
    assert status == 0, err
    got = json.loads(out)
    expected = Network(genome).run(steps)
    assert len(got) == len(steps)
    assert np.allclose(np.array(got, dtype=float), expected, rtol=1e-12, atol=1e-12)


# -- eant draw -----------------------------------------------------------------------------


DIGRAPH = re.compile(r"^\s*(strict\s+)?digraph\b", re.M)


def test_draw_dot_needs_no_graphviz_binary(tmp_path):
    env = {**os.environ, "PATH": str(tmp_path)}  # no `dot` anywhere on the PATH
    r = script("draw", EXAMPLES / "fig5.eant", "--dot", env=env)
    assert r.returncode == 0, r.stderr
    assert DIGRAPH.search(r.stdout) and r.stdout.rstrip().endswith("}")


@pytest.mark.parametrize("view", ["topology", "tree", "genome"])
def test_draw_dot_of_each_view(capsys, tmp_path, monkeypatch, view):
    monkeypatch.setenv("PATH", str(tmp_path))
    status, out, err = run(capsys, "draw", EXAMPLES / "fig5.eant", "--view", view, "--dot")
    assert status == 0 and err == ""
    assert DIGRAPH.search(out) and out.rstrip().endswith("}")


MAGIC = {"svg": b"<svg", "png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF"}


@pytest.mark.skipif(shutil.which("dot") is None, reason="needs the graphviz binary")
@pytest.mark.parametrize("fmt", ["svg", "png", "pdf"])
def test_draw_writes_the_format_of_the_extension(capsys, tmp_path, fmt):
    out = tmp_path / f"fig5.{fmt}"
    status, stdout, err = run(capsys, "draw", EXAMPLES / "fig5.eant", "-o", out)
    assert status == 0 and err == "" and stdout == ""
    data = out.read_bytes()
    assert MAGIC[fmt] in data[:400]


@pytest.mark.skipif(shutil.which("dot") is None, reason="needs the graphviz binary")
def test_draw_views_to_svg_and_genome_name(fig5_text, capsys, tmp_path, put):
    two = put("two.eant", fig5_text + "\ngenome other {\n  N0/1 Ix=2\n}\n")
    for view in ("topology", "tree", "genome"):
        out = tmp_path / f"{view}.svg"
        status, _, err = run(capsys, "draw", two, "--genome", "fig5", "--view", view, "-o", out)
        assert status == 0, err
        assert b"<svg" in out.read_bytes()


def test_draw_bad_extension_and_invalid_genome(capsys, tmp_path, put):
    status, _, err = run(capsys, "draw", EXAMPLES / "fig5.eant", "-o", tmp_path / "x.gif")
    assert status == 2 and one_line(err)
    assert not (tmp_path / "x.gif").exists()
    status, out, err = run(capsys, "draw", put("bad.eant", "N0/2 Ix\n"), "--dot")
    assert status == 1 and out == "" and ERROR.match(one_line(err))


# -- eant mutate ---------------------------------------------------------------------------


def _block(text: str) -> eantlang.Genome:
    """The one genome of a printed block, checked valid."""
    assert text.lstrip().startswith("genome"), text
    (genome,) = loads(text)
    assert problems(genome) == [], [str(p) for p in problems(genome)]
    return genome


@pytest.mark.parametrize("op", OPS)
@pytest.mark.parametrize("example", ["fig5", "crawler_initial", "xor"])
def test_mutate_each_op_prints_a_valid_block_with_the_inputs(capsys, op, example):
    path = EXAMPLES / f"{example}.eant"
    original = eantlang.load(path)[0]
    status, out, err = run(capsys, "mutate", path, "--seed", "3", "--op", op)
    if status == 1:  # the operation applies nowhere in this genome: one clear line
        assert out == "" and one_line(err)
        assert (example, op) in {
            ("crawler_initial", "add-forward"),
            ("xor", "add-forward"),
            ("xor", "add-bias"),
        }
        return
    assert status == 0 and err == ""
    mutant = _block(out)
    assert mutant.inputs == original.inputs
    assert mutant.genes != original.genes


@pytest.mark.parametrize("op", OPS)
def test_each_op_applies_to_an_example(capsys, op):
    example = "crawler_initial" if op != "add-forward" else "fig5"
    status, out, _ = run(capsys, "mutate", EXAMPLES / f"{example}.eant", "--seed", "0", "--op", op)
    assert status == 0
    _block(out)


def test_mutate_same_seed_same_output_across_processes():
    path = EXAMPLES / "crawler_initial.eant"
    a = script("mutate", path, "--seed", "11", "--count", "4")
    b = script(
        "mutate", path, "--seed", "11", "--count", "4", env={**os.environ, "PYTHONHASHSEED": "123"}
    )
    assert a.returncode == b.returncode == 0
    assert a.stdout == b.stdout
    _block(a.stdout)


def test_mutate_seeds_and_counts(capsys):
    path = EXAMPLES / "fig5.eant"
    outs = {run(capsys, "mutate", path, "--seed", s)[1] for s in map(str, range(8))}
    assert len(outs) > 1
    for k in ("1", "2", "5"):
        status, out, _ = run(capsys, "mutate", path, "--seed", "4", "--count", k)
        assert status == 0
        _block(out)
    # K mutations: grows (no removal asked for) with every add.
    sizes = []
    for k in ("1", "3", "6"):
        _, out, _ = run(
            capsys, "mutate", path, "--seed", "4", "--count", k, "--op", "add-recurrent"
        )
        sizes.append(len(_block(out).genes))
    assert sizes == sorted(sizes) and sizes[0] < sizes[-1]


def test_mutate_keeps_declared_unused_inputs(capsys, put):
    path = put("u.eant", "genome g {\n  inputs a b c\n  N0/2 Ia Ib\n}\n")
    for op in ("remove-connection", "add-subnetwork", None):
        argv = ["mutate", path, "--seed", "2"] + (["--op", op] if op else [])
        status, out, _ = run(capsys, *argv)
        assert status == 0
        assert _block(out).inputs == ("a", "b", "c")


def test_mutate_a_bare_list_prints_a_block_with_its_inputs(capsys, put):
    path = put("bare.eant", "N0/2 Ix Iy\n")
    status, out, _ = run(capsys, "mutate", path, "--seed", "0", "--op", "remove-connection")
    assert status == 0
    assert _block(out).inputs == ("x", "y")


def test_mutate_invalid_genome_and_genome_name(fig5_text, capsys, put):
    status, out, err = run(capsys, "mutate", put("bad.eant", "N0/2 Ix\n"), "--seed", "1")
    assert status == 1 and out == "" and ERROR.match(one_line(err))
    two = put("two.eant", fig5_text + "\ngenome other {\n  N0/1 Ix=2\n}\n")
    status, out, _ = run(capsys, "mutate", two, "--seed", "1", "--genome", "other")
    assert status == 0 and _block(out).inputs == ("x",)


# -- eant cross ----------------------------------------------------------------------------


def test_cross_of_one_lineage_prints_a_valid_block(capsys, tmp_path):
    a = EXAMPLES / "fig6_before.eant"
    b = EXAMPLES / "fig6_after.eant"
    status, out, err = run(capsys, "cross", a, b, "--seed", "5")
    assert status == 0 and err == ""
    child = _block(out)
    assert child.inputs == ("x", "y")
    assert run(capsys, "cross", a, b, "--seed", "5")[1] == out


def test_cross_with_a_mutant(capsys, tmp_path):
    fig5 = EXAMPLES / "fig5.eant"
    _, mutant, _ = run(capsys, "mutate", fig5, "--seed", "3", "--count", "5")
    path = tmp_path / "mutant.eant"
    path.write_text(mutant, encoding="utf-8")
    for seed in ("0", "1", "2"):
        status, out, _ = run(capsys, "cross", fig5, path, "--seed", seed)
        assert status == 0
        _block(out)


def test_cross_same_seed_same_output_across_processes(tmp_path):
    a = script("cross", EXAMPLES / "fig6_before.eant", EXAMPLES / "fig6_after.eant", "--seed", "9")
    b = script(
        "cross",
        EXAMPLES / "fig6_before.eant",
        EXAMPLES / "fig6_after.eant",
        "--seed",
        "9",
        env={**os.environ, "PYTHONHASHSEED": "7"},
    )
    assert a.returncode == b.returncode == 0 and a.stdout == b.stdout


@pytest.mark.parametrize("other", ["xor", "crawler_initial"])
def test_cross_of_other_lineages_exits_1_with_a_clear_line(capsys, other):
    status, out, err = run(
        capsys, "cross", EXAMPLES / "fig5.eant", EXAMPLES / f"{other}.eant", "--seed", "0"
    )
    assert status == 1 and out == ""
    assert "lineage" in one_line(err)


def test_cross_invalid_parent_exits_1(capsys, put):
    status, out, err = run(
        capsys, "cross", EXAMPLES / "fig5.eant", put("bad.eant", "N0/2 Ix\n"), "--seed", "0"
    )
    assert status == 1 and out == "" and ERROR.match(one_line(err))
