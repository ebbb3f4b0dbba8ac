"""``eant eval``: outputs per step as JSON, recurrent state carried, one-line errors."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eantlang import dumps
from eantlang.cli import main
from eantlang.evaluation import evaluate_reference
from eantlang.testing.strategies import genomes, input_sequences

ROOT = Path(__file__).resolve().parents[2]
FIG5 = str(ROOT / "examples" / "fig5.eant")
XOR = str(ROOT / "examples" / "xor.eant")


def eant(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_fig5_two_steps(capsys):
    status, out, err = eant(capsys, "eval", FIG5, "--inputs", "[[1, 1], [1, 1]]")
    assert status == 0 and err == ""
    values = json.loads(out)
    assert len(values) == 2 and all(len(row) == 1 for row in values)
    np.testing.assert_allclose([r[0] for r in values], [0.654, 0.68016], rtol=0, atol=1e-12)


def test_objects_and_lists_mix_and_file_input(capsys, tmp_path):
    path = tmp_path / "in.json"
    path.write_text('[{"y": 1, "x": 1}, [1, 1.0]]')
    status, out, _ = eant(capsys, "eval", FIG5, "--inputs", str(path))
    assert status == 0
    np.testing.assert_allclose(np.array(json.loads(out))[:, 0], [0.654, 0.68016], atol=1e-12)


def test_xor_truth_table(capsys):
    status, out, _ = eant(capsys, "eval", XOR, "--inputs", "[[0,0],[0,1],[1,0],[1,1]]")
    assert status == 0
    got = [round(r[0]) for r in json.loads(out)]
    assert got == [0, 1, 1, 0]


def test_empty_sequence(capsys):
    assert eant(capsys, "eval", FIG5, "--inputs", "[]")[:2] == (0, "[]\n")


def test_genome_selection(capsys, tmp_path):
    path = tmp_path / "two.eant"
    path.write_text("genome a {\n N0/1=2 Ix\n}\ngenome b {\n N0/1=3 Ix\n}\n")
    status, out, _ = eant(capsys, "eval", str(path), "--genome", "b", "--inputs", "[[2]]")
    assert status == 0 and json.loads(out) == [[6.0]]
    status, _, err = eant(capsys, "eval", str(path), "--inputs", "[[2]]")
    assert status == 2 and len(err.strip().splitlines()) == 1
    status, _, err = eant(capsys, "eval", str(path), "--genome", "c", "--inputs", "[[2]]")
    assert status == 2 and len(err.strip().splitlines()) == 1


def test_non_finite_outputs_are_null(capsys):
    status, out, _ = eant(capsys, "eval", FIG5, "--inputs", "[[NaN, 1], [1e999, 1]]")
    assert status == 0
    assert json.loads(out) == [[None], [None]]
    assert "NaN" not in out and "Infinity" not in out


@pytest.mark.parametrize(
    ("inputs", "message"),
    [
        ("[[1, 1], [1]]", "step 1: expected 2 input values (x y) but got 1"),
        ("[[1, 1, 1]]", "step 0: expected 2"),
        ("[[1, 1", "invalid JSON"),
        ('{"x": 1}', "expected a JSON list of time steps"),
        ("[1, 2]", "step 0: expected a list of 2"),
        ('[["a", 1]]', "input 'x' must be a number"),
        ("[[true, 1]]", "input 'x' must be a number"),
        ("[[null, 1]]", "input 'x' must be a number"),
        ('[{"x": 1}]', "missing value for input 'y'"),
        ('[{"x": 1, "y": 2, "z": 3}]', "unknown input 'z'"),
        ("missing.json", "neither a JSON list nor a readable file"),
    ],
)
def test_bad_inputs_exit_2_with_one_line(capsys, inputs, message):
    status, out, err = eant(capsys, "eval", FIG5, "--inputs", inputs)
    assert status == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert message in err


def test_bad_json_file(capsys, tmp_path):
    path = tmp_path / "bad.json"
    path.write_text("[[1, 1],\n [1, ]]")
    status, _, err = eant(capsys, "eval", FIG5, "--inputs", str(path))
    assert status == 2 and "invalid JSON at line 2" in err and str(path) in err


def test_invalid_genome_exit_1_with_problems(capsys, tmp_path):
    path = tmp_path / "bad.eant"
    path.write_text("N0/2 Ix JF7\nN1/3 Ix\n")
    status, out, err = eant(capsys, "eval", str(path), "--inputs", "[[1]]")
    assert status == 1 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 2
    assert all(line.startswith(f"{path}:") and ": error[" in line for line in lines)
    assert {"error[incomplete]", "error[unknown-source]"} <= {line.split(": ")[1] for line in lines}


def test_syntax_error_exit_1(capsys, tmp_path):
    path = tmp_path / "bad.eant"
    path.write_text("N0/1 Q\n")
    status, _, err = eant(capsys, "eval", str(path), "--inputs", "[[1]]")
    assert status == 1 and "error[syntax]" in err and len(err.strip().splitlines()) == 1


def test_unreadable_file_and_missing_option(capsys, tmp_path):
    status, _, err = eant(capsys, "eval", str(tmp_path / "none.eant"), "--inputs", "[[1]]")
    assert status == 2 and len(err.strip().splitlines()) == 1
    status, _, err = eant(capsys, "eval", FIG5)
    assert status == 2 and "--inputs" in err and len(err.strip().splitlines()) == 1


def test_console_command_and_stdin():
    run = subprocess.run(
        [sys.executable, "-m", "eantlang.cli", "eval", "-", "--inputs", "[[2], [3]]"],
        input="N0/2 Ix JR0=0.5\n",
        capture_output=True,
        text=True,
        check=False,
        cwd=ROOT,
    )
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout) == [[2.0], [4.0]]


@settings(max_examples=25)
@given(genomes(max_neurons=6, max_depth=3), st.data())
def test_cli_agrees_with_reference(tmp_path_factory, genome, data):
    xs = data.draw(input_sequences(genome, min_steps=1, max_steps=4))
    path = tmp_path_factory.mktemp("g") / "g.eant"
    path.write_text(dumps([genome]))
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        status = main(["eval", str(path), "--inputs", json.dumps(xs.tolist())])
    assert status == 0
    got = np.array(json.loads(buffer.getvalue()), dtype=float).reshape(len(xs), -1)
    np.testing.assert_allclose(got, evaluate_reference(genome, xs), rtol=1e-12, atol=1e-12)


def test_huge_numbers_and_pathological_json(capsys):
    big = "1" + "0" * 400
    status, out, _ = eant(capsys, "eval", XOR, "--inputs", f"[[{big}, 0], [-{big}, 0]]")
    assert status == 0 and len(json.loads(out)) == 2
    status, out, err = eant(capsys, "eval", XOR, "--inputs", f"[[{'1' * 5000}, 0]]")
    assert status == 2 and out == "" and len(err.strip().splitlines()) == 1
    status, out, err = eant(capsys, "eval", XOR, "--inputs", "[" * 100_000 + "]" * 100_000)
    assert status == 2 and out == "" and len(err.strip().splitlines()) == 1
