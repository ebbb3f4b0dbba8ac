"""Tests of ``eant draw``: DOT on stdout, files by extension, one-line errors and exit codes."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

from eantlang.cli import main

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
FIG5 = "examples/fig5.eant"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(["draw", *argv])
    out, err = capsys.readouterr()
    return status, out, err


def test_dot_on_stdout(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(capsys, FIG5, "--dot")
    assert (status, err) == (0, "")
    assert out.startswith("// eantlang topology view of fig5\ndigraph fig5_topology {")
    assert "rankdir=BT" in out and "style=dashed" in out and "label=0.3" not in out


@pytest.mark.parametrize(
    ("view", "marker"),
    [("topology", "rank=source"), ("tree", "ordering=out"), ("genome", "N3: Σ = 1")],
)
def test_views(capsys: pytest.CaptureFixture[str], view: str, marker: str) -> None:
    status, out, _ = run(capsys, FIG5, "--view", view, "--dot")
    assert status == 0 and marker in out


def test_weights(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, FIG5, "--weights", "--dot")
    assert status == 0 and "label=0.3" in out and "label=0.6" in out


@pytest.mark.parametrize(
    ("name", "check"),
    [
        ("out.svg", lambda b: b.lstrip().startswith((b"<?xml", b"<svg"))),
        ("out.png", lambda b: b.startswith(PNG_MAGIC)),
        ("out.pdf", lambda b: b.startswith(b"%PDF")),
        ("OUT.PNG", lambda b: b.startswith(PNG_MAGIC)),
    ],
)
def test_output_file(capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str, check) -> None:
    target = tmp_path / name
    status, out, err = run(capsys, FIG5, "--view", "genome", "-o", str(target))
    assert (status, out, err) == (0, "", "")
    assert check(target.read_bytes())


@pytest.mark.parametrize("name", ["out.gif", "out", "out.svg.txt"])
def test_bad_extension(capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str) -> None:
    status, out, err = run(capsys, FIG5, "-o", str(tmp_path / name))
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "use .svg, .png or .pdf" in err
    assert list(tmp_path.iterdir()) == []


def test_output_or_dot_required(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    status, _, err = run(capsys, FIG5)
    assert status == 2 and err.count("\n") == 1 and "-o/--output --dot" in err
    status, _, err = run(capsys, FIG5, "--dot", "-o", str(tmp_path / "x.svg"))
    assert status == 2 and err.count("\n") == 1 and "not allowed with" in err
    status, _, err = run(capsys, FIG5, "--view", "side", "--dot")
    assert status == 2 and "invalid choice" in err


def test_missing_binary_by_path(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    status, out, err = run(capsys, FIG5, "-o", str(tmp_path / "x.svg"))
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "apt-get install graphviz" in err
    assert not (tmp_path / "x.svg").exists()
    # --dot never needs the binary.
    status, out, _ = run(capsys, FIG5, "--dot")
    assert status == 0 and "digraph" in out


def test_missing_binary_by_backend(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "no-graphviz-here"))
    status, _, err = run(capsys, FIG5, "-o", str(tmp_path / "x.png"))
    assert status == 2 and err.count("\n") == 1
    assert err.startswith("eant draw: error: the graphviz 'dot' program was not found")


def test_invalid_genome(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.eant"
    bad.write_text("genome g {\n  inputs x\n  N0/4 Ix Iz JF7\n}\n")
    status, out, err = run(capsys, str(bad), "--dot")
    assert status == 1 and out == ""
    lines = err.splitlines()
    assert len(lines) == 3
    # In source order: N0 (incomplete) at column 3, then Iz, then JF7.
    assert "error[incomplete]" in lines[0]
    assert "error[unknown-input]" in lines[1] and "error[unknown-source]" in lines[2]
    assert all(line.startswith(f"{bad}:") for line in lines)


def test_syntax_error_and_unreadable(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.eant"
    bad.write_text("N0/2 Ix ?\n")
    status, _, err = run(capsys, str(bad), "--dot")
    assert status == 1 and err.count("\n") == 1 and "error[syntax]" in err
    status, _, err = run(capsys, str(tmp_path / "none.eant"), "--dot")
    assert status == 2 and err.count("\n") == 1


def test_genome_selection(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    two = tmp_path / "two.eant"
    two.write_text("genome a {\n N0/1 Ix\n}\ngenome b {\n N5/2 Ix Iy\n}\n")
    status, out, _ = run(capsys, str(two), "--genome", "b", "--dot")
    assert status == 0 and "<B>N5</B>" in out and "<B>N0</B>" not in out
    status, _, err = run(capsys, str(two), "--dot")
    assert status == 2 and err.count("\n") == 1
    status, _, err = run(capsys, str(two), "--genome", "c", "--dot")
    assert status == 2 and err.count("\n") == 1 and "c" in err


def test_stdin(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "stdin", io.StringIO("N0/2 Ia B=0.5\n"))
    status, out, _ = run(capsys, "-", "--view", "tree", "--dot")
    assert status == 0 and "g1 [label=<a>" in out


def test_unwritable_output(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    status, _, err = run(capsys, FIG5, "-o", str(tmp_path / "no" / "such" / "x.svg"))
    assert status == 2 and err.count("\n") == 1 and "cannot write" in err


def test_console_script(tmp_path: Path) -> None:
    eant = Path(sys.executable).with_name("eant")
    if not eant.exists():
        pytest.skip("the eant console script is not installed")
    target = tmp_path / "fig.svg"
    done = subprocess.run(
        [str(eant), "draw", FIG5, "-o", str(target)], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert b"<svg" in target.read_bytes()
