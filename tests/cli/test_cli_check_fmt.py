"""``eant check`` and ``eant fmt`` exactly as docs/cli.md says: exit 0 / 1 / 2, one
line on stderr per error (``FILE:LINE:COL: error[CODE]: message``), never a traceback."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import eantlang
from eantlang.cli import main

VALID = "genome a {\n  inputs x\n  N0/2 Ix B=0.5\n}\n"
LINE = re.compile(r"^.+:\d+:\d+: error\[[a-z-]+\]: .+$")


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


# -- eant, --help, --version ---------------------------------------------------------------


def test_version(capsys):
    status, out, _ = run(capsys, "--version")
    assert status == 0 and out.strip() == f"eant {eantlang.__version__}"


@pytest.mark.parametrize("argv", [["--help"], ["check", "--help"], ["fmt", "--help"]])
def test_help(capsys, argv):
    status, out, _ = run(capsys, *argv)
    assert status == 0 and "usage: eant" in out


def test_help_lists_check_and_fmt(capsys):
    _, out, _ = run(capsys, "--help")
    assert "check" in out and "fmt" in out


def test_no_command_is_a_usage_error(capsys):
    status, _, err = run(capsys)
    assert status == 2 and "usage: eant" in err


@pytest.mark.parametrize(
    "argv", [["check"], ["fmt"], ["nonsense"], ["check", "--bogus", "x"], ["fmt", "-q", "x"]]
)
def test_usage_errors_are_one_line_and_exit_2(capsys, argv):
    status, out, err = run(capsys, *argv)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "error" in err


# -- eant check ----------------------------------------------------------------------------


def test_check_valid_file(capsys, write_file):
    path = write_file("ok.eant", VALID)
    assert run(capsys, "check", path) == (0, "", "")


def test_check_verbose_says_ok(capsys, write_file):
    path = write_file("ok.eant", VALID)
    status, out, _ = run(capsys, "check", "-v", path)
    assert status == 0 and out == f"{path}: ok (1 genome)\n"


def test_check_prints_every_problem_with_file_line_and_column(capsys, write_file):
    path = write_file(
        "bad.eant",
        "genome a {\n  inputs x\n  outputs 2\n  N0/2 Ix Iz\n  JR9\n}\n",
    )
    status, out, err = run(capsys, "check", path)
    assert status == 1 and out == ""
    assert err.splitlines() == [
        f"{path}:3:3: error[outputs]: genome 'a' declares 2 outputs but has 1 output neuron",
        f"{path}:4:11: error[unknown-input]: input 'z' is not among the declared inputs (x)",
        f"{path}:5:3: error[unknown-source]: JR9 reads neuron 9, which the genome does not have",
        f"{path}:5:3: error[orphan]: JR9 stands outside every sub-network; the genome must be a "
        "sequence of sub-networks, each starting with a neuron",
    ]


def test_check_syntax_error_is_one_line_exit_1(capsys, write_file):
    path = write_file("s.eant", "N0/2 Ix\nIy $\n")
    status, out, err = run(capsys, "check", path)
    assert status == 1 and out == ""
    assert err == f"{path}:2:4: error[syntax]: unexpected '$'; expected a gene or end of line\n"


def test_check_every_genome_of_a_file_and_pick_one(capsys, write_file):
    path = write_file("two.eant", "genome a { N0/1 Ix }\ngenome b { N0/1 }\n")
    status, _, err = run(capsys, "check", path)
    assert status == 1 and "error[incomplete]" in err
    assert run(capsys, "check", "--genome", "a", path) == (0, "", "")
    status, _, err = run(capsys, "check", "--genome", "c", path)
    assert status == 2 and "no genome named 'c'" in err and len(err.splitlines()) == 1


def test_check_directory_checks_every_eant_file(capsys, tmp_path, write_file):
    write_file("d/one.eant", VALID)
    write_file("d/sub/two.eant", "N0/1 Ix\n")
    write_file("d/notes.txt", "not a genome")
    bad = write_file("d/sub/three.eant", "N0/1\n")
    status, out, err = run(capsys, "check", "-v", str(tmp_path / "d"))
    assert status == 1
    assert len(out.splitlines()) == 2  # the two valid files
    assert err == (
        f"{bad}:1:1: error[incomplete]: the genome ends before neuron N0 has all its inputs "
        "(0 of 1)\n"
    )


def test_check_directory_without_genomes(capsys, tmp_path):
    (tmp_path / "empty").mkdir()
    status, _, err = run(capsys, "check", str(tmp_path / "empty"))
    assert status == 2 and err.strip().endswith("no .eant files in this directory")


def test_unreadable_files_exit_2_with_one_line(capsys, tmp_path, write_file):
    ok = write_file("ok.eant", VALID)
    missing = str(tmp_path / "missing.eant")
    latin = write_file("latin.eant", b"N0/1 Ix # caf\xe9\n")
    for command in ("check", "fmt"):
        status, _, err = run(capsys, command, missing, ok, latin)
        lines = err.splitlines()
        assert status == 2, command
        assert lines[0] == f"eant {command}: error: {missing}: no such file"
        assert lines[-1].startswith(f"eant {command}: error: {latin}:1: not UTF-8 text")
        assert "Traceback" not in err


def test_worst_status_wins(capsys, tmp_path, write_file):
    bad = write_file("bad.eant", "N0/1\n")
    status, _, err = run(capsys, "check", bad, str(tmp_path / "nope.eant"))
    assert status == 2 and len(err.splitlines()) == 2


def test_examples_check(capsys):
    status, _, err = run(capsys, "check", "examples")
    assert (status, err) == (0, "")


def test_check_reads_standard_input(capsys, monkeypatch):
    import io

    monkeypatch.setattr(sys, "stdin", io.StringIO("N0/1 Iq=1e999\n"))
    status, _, err = run(capsys, "check", "-")
    assert status == 1 and err.startswith("-:1:6: error[non-finite]: ")


# -- eant fmt ------------------------------------------------------------------------------


def test_fmt_prints_canonical_text(capsys, write_file):
    path = write_file("f.eant", "genome a{ inputs x\nN0/2 Ix   B=0.50 } # end\n")
    status, out, err = run(capsys, "fmt", path)
    assert (status, err) == (0, "")
    assert out == "genome a {\n  inputs x\n  N0/2 Ix B=0.5\n}  # end\n"
    assert Path(path).read_text() != out  # not written without --write


def test_fmt_check(capsys, write_file):
    good = write_file("good.eant", VALID)
    bad = write_file("bad.eant", VALID.replace("  N0", "N0"))
    assert run(capsys, "fmt", "--check", good) == (0, "", "")
    status, out, err = run(capsys, "fmt", "--check", good, bad)
    assert status == 1 and out == ""
    assert err == f"{bad}: not in canonical form (run 'eant fmt --write {bad}')\n"
    assert Path(bad).read_text() == VALID.replace("  N0", "N0")


def test_fmt_write_rewrites_in_place_and_keeps_the_mode(capsys, write_file):
    path = write_file("w.eant", "N0/2   Ix  # keep me\n Iy")
    os.chmod(path, 0o640)
    status, out, err = run(capsys, "fmt", "--write", path)
    assert (status, out, err) == (0, "", "")
    assert Path(path).read_text() == "N0/2 Ix  # keep me\nIy\n"
    assert os.stat(path).st_mode & 0o777 == 0o640
    assert run(capsys, "fmt", "--check", path) == (0, "", "")
    assert [p.name for p in Path(path).parent.iterdir()] == ["w.eant"]  # no temporary left


def test_fmt_write_and_check_together(capsys, write_file):
    path = write_file("w.eant", "N0/1    Ix\n")
    status, _, err = run(capsys, "fmt", "--check", "--write", path)
    assert status == 1 and "not in canonical form" in err
    assert Path(path).read_text() == "N0/1 Ix\n"


def test_fmt_syntax_error_and_infinite_weight_exit_1(capsys, write_file):
    bad = write_file("s.eant", "N0/2Ix\n")
    inf = write_file("i.eant", "N0/1 Ix=-1e999\n")
    original = Path(inf).read_text()
    status, out, err = run(capsys, "fmt", "--write", bad, inf)
    assert status == 1 and out == ""
    assert err.splitlines() == [
        f"{bad}:1:1: error[syntax]: invalid gene 'N0/2Ix': a neuron is "
        "N<id>/<arity>[:<activation>][=<weight>], e.g. N2/4=0.2",
        f"{inf}:1:6: error[non-finite]: Ix has a weight that is not finite: -inf",
    ]
    assert Path(inf).read_text() == original


def test_fmt_of_a_directory(capsys, tmp_path, write_file):
    write_file("d/a.eant", "N0/1 Ix\n")
    write_file("d/b.eant", "N0/1   Iy\n")
    status, out, _ = run(capsys, "fmt", str(tmp_path / "d"))
    assert status == 0 and out == "N0/1 Ix\nN0/1 Iy\n"


def test_examples_are_canonical(capsys):
    assert run(capsys, "fmt", "--check", "examples") == (0, "", "")


# -- the console script --------------------------------------------------------------------


def test_console_script(tmp_path, write_file):
    eant = Path(sys.executable).with_name("eant")
    if not eant.exists():
        pytest.skip("the eant console script is not installed next to this interpreter")
    bad = write_file("bad.eant", "N0/2 Ix\n")
    result = subprocess.run(
        [str(eant), "check", bad], capture_output=True, text=True, cwd=tmp_path, timeout=120
    )
    assert result.returncode == 1 and result.stdout == ""
    assert LINE.match(result.stderr.strip()) and "error[incomplete]" in result.stderr
    result = subprocess.run(
        [str(eant), "check", str(tmp_path / "none.eant")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "Traceback" not in result.stderr
