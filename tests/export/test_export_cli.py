"""``eant export`` and ``eantlang.export.export``: the files each target writes, their names,
bad input (an invalid genome with ``eant check``'s diagnostics, exit 1; unknown targets,
a missing ``-o``, bad names and unwritable paths, exit 2) and writing through the project's
atomic writer."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from export_harness import CC, CFLAGS

import eantlang
import eantlang.export as export_module
from eantlang.cli import main
from eantlang.export import ExportError, c_identifier, export, to_c, to_python
from eantlang.fileio import stray_temporaries

ROOT = Path(__file__).resolve().parents[2]
XOR = str(ROOT / "examples" / "xor.eant")
FIG5 = str(ROOT / "examples" / "fig5.eant")


def run(argv, capsys):
    status = main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def test_c_writes_name_h_and_name_c_into_a_new_directory(tmp_path, capsys):
    out_dir = tmp_path / "gen" / "ctrl"
    status, out, err = run(["export", XOR, "--to", "c", "-o", str(out_dir)], capsys)
    assert (status, out, err) == (0, "", "")
    assert sorted(os.listdir(out_dir)) == ["xor.c", "xor.h"]
    header = (out_dir / "xor.h").read_text()
    for text in ("#define xor_INPUTS 2", "#define xor_OUTPUTS 1", "#define xor_STATE 0"):
        assert text in header
    assert "#define xor_IN_a 0" in header and "#define xor_IN_b 1" in header
    assert "} xor_state;" in header and "char unused;" in header  # no recurrent jumper
    assert "void xor_step(xor_state *s, const double *in, double *out);" in header
    assert '#include "xor.h"' in (out_dir / "xor.c").read_text()


def test_name_option_and_default_names(tmp_path, capsys):
    assert run(["export", XOR, "--to", "c", "--name", "gate", "-o", str(tmp_path)], capsys)[0] == 0
    assert sorted(os.listdir(tmp_path)) == ["gate.c", "gate.h"]
    unnamed = eantlang.parse("N0/1 Ix")
    assert to_c(unnamed)[0].count("void genome_step(") == 1
    named = eantlang.parse("genome int {\n  N0/1 Ix\n}\n")
    assert "int__step(" in to_c(named)[0]  # a keyword gets a trailing underscore
    assert c_identifier("int") == "int_" and c_identifier("_x") == "g_x"
    assert c_identifier("9lives") == "g9lives" and c_identifier("a-b c") == "a_b_c"


@pytest.mark.parametrize("name", ["1x", "a-b", "int", "_private", ""])
def test_a_bad_name_is_a_usage_error(tmp_path, capsys, name):
    status, out, err = run(
        ["export", XOR, "--to", "c", "--name", name, "-o", str(tmp_path)], capsys
    )
    assert status == 2 and out == "" and err.count("\n") == 1
    assert err.startswith("eant export: error: argument --name:")
    assert os.listdir(tmp_path) == []
    with pytest.raises(ExportError):
        export(eantlang.load(XOR)[0], "c", tmp_path, name=name)


def test_python_writes_one_module(tmp_path, capsys):
    path = tmp_path / "ctrl.py"
    assert run(["export", FIG5, "--to", "python", "-o", str(path)], capsys) == (0, "", "")
    code = (
        "import ctrl\n"
        "assert ctrl.INPUTS == ('x', 'y') and ctrl.OUTPUTS == 1 and ctrl.STATE == 1\n"
        "c = ctrl.Controller()\n"
        "print(c.step([1, 1]), c.step((1.0, 1.0)))\n"
        "c.reset()\n"
        "print(c.step([1, 1]))\n"
        "try:\n"
        "    c.step([1])\n"
        "except ValueError as exc:\n"
        "    print(exc)\n"
    )
    done = subprocess.run(
        [sys.executable, "-I", "-c", f"import sys; sys.path.insert(0, '.'); {code}"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=True,
    )
    lines = done.stdout.splitlines()
    assert lines[0] == "[0.654] [0.68016]"  # the paper's figure 5, two steps
    assert lines[1] == "[0.654]"
    assert lines[2] == "expected 2 inputs ('x', 'y') but got 1"
    source = path.read_text()
    assert "import numpy" not in source and "eantlang." not in source


def test_python_module_imports_only_math(tmp_path):
    import ast

    every = eantlang.parse("N0/3:sigmoid Ix N1/1:gauss Iy N2/1:relu B")
    for g in [*eantlang.load(ROOT / "examples" / "dpole_nv_champion.eant"), every]:
        tree = ast.parse(to_python(g))
        imported = {
            alias.name
            for node in ast.walk(tree)
            if isinstance(node, ast.Import)
            for alias in node.names
        }
        assert imported <= {"math", "sys"}  # sys: only when run as a script
        assert not [n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]


def test_onnx_writes_a_model(tmp_path, capsys):
    onnx = pytest.importorskip("onnx")
    path = tmp_path / "ctrl.onnx"
    assert run(["export", FIG5, "--to", "onnx", "-o", str(path)], capsys) == (0, "", "")
    model = onnx.load(str(path))
    onnx.checker.check_model(model)
    assert [i.name for i in model.graph.input] == ["inputs", "state"]
    assert [o.name for o in model.graph.output] == ["outputs", "next_state"]


def test_an_invalid_genome_prints_eant_checks_diagnostics(write_file, tmp_path, capsys):
    bad = write_file("bad.eant", "genome g {\n  inputs x\n  N0/2 Ix JR5 Iz\n}\n")
    status, _, expected = run(["check", bad], capsys)
    assert status == 1
    for to in ("c", "python", "onnx"):
        status, out, err = run(["export", bad, "--to", to, "-o", str(tmp_path / "o")], capsys)
        assert (status, out, err) == (1, "", expected)
    assert expected.count("\n") == 3  # unknown-source, unknown-input, orphan
    assert not (tmp_path / "o").exists()


def test_a_syntax_error_is_exit_1(write_file, tmp_path, capsys):
    bad = write_file("bad.eant", "N0/2Ix Iy\n")
    status, out, err = run(["export", bad, "--to", "c", "-o", str(tmp_path / "o")], capsys)
    assert status == 1 and "error[syntax]" in err and out == ""


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["export", XOR, "--to", "java", "-o", "x"], "argument --to: invalid choice: 'java'"),
        (["export", XOR, "--to", "c"], "the following arguments are required: -o/--output"),
        (["export", XOR, "-o", "x"], "the following arguments are required: --to"),
        (["export", "--to", "c", "-o", "x"], "the following arguments are required: FILE"),
    ],
)
def test_usage_errors_are_exit_2(capsys, argv, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, out, err = run(argv, capsys)
    assert status == 2 and out == "" and err.count("\n") == 1 and message in err
    assert os.listdir(tmp_path) == []


def test_files_and_genomes_that_cannot_be_used_are_exit_2(write_file, tmp_path, capsys):
    two = write_file("two.eant", "genome a {\n  N0/1 Ix\n}\n\ngenome b {\n  N0/1 Iy\n}\n")
    status, _, err = run(["export", two, "--to", "c", "-o", str(tmp_path / "c")], capsys)
    assert status == 2 and "pick one with --genome NAME" in err
    argv = ["export", two, "--genome", "b", "--to", "c", "-o", str(tmp_path / "c")]
    assert run(argv, capsys)[0] == 0
    assert sorted(os.listdir(tmp_path / "c")) == ["b.c", "b.h"]
    status, _, err = run(["export", str(tmp_path / "none.eant"), "--to", "c", "-o", "x"], capsys)
    assert status == 2 and err.count("\n") == 1
    # -o naming a file for c, a directory for python, a missing directory's file.
    status, _, err = run(["export", XOR, "--to", "c", "-o", two], capsys)
    assert status == 2 and "not a directory" in err and err.count("\n") == 1
    status, _, err = run(["export", XOR, "--to", "python", "-o", str(tmp_path)], capsys)
    assert status == 2 and "is a directory" in err
    missing = tmp_path / "no" / "such" / "x.py"
    status, _, err = run(["export", XOR, "--to", "python", "-o", str(missing)], capsys)
    assert status == 2 and "cannot write" in err and err.count("\n") == 1


def test_unknown_target_in_python_and_not_a_genome():
    g = eantlang.load(XOR)[0]
    with pytest.raises(ExportError, match="to='java'"):
        export(g, "java", "x")
    with pytest.raises(TypeError, match="expected a Genome"):
        to_c("N0/1 Ix")
    with pytest.raises(eantlang.GenomeValidationError):
        to_python(eantlang.parse("N0/2 Ix"))


def test_outputs_are_replaced_through_the_atomic_writer(tmp_path, monkeypatch):
    g = eantlang.load(FIG5)[0]
    target = tmp_path / "real.py"
    target.write_text("old\n")
    target.chmod(0o640)
    link = tmp_path / "link.py"
    link.symlink_to(target)
    written = []
    real = export_module.atomic_write

    def spy(path, data, **kw):
        written.append(Path(path))
        return real(path, data, **kw)

    monkeypatch.setattr(export_module, "atomic_write", spy)
    assert export(g, "python", link) == (link,)
    assert written == [link]
    assert link.is_symlink() and target.read_text() == to_python(g, "fig5")
    assert stat.S_IMODE(target.stat().st_mode) == 0o640  # the old file's mode kept
    assert export(g, "c", tmp_path / "c") == (tmp_path / "c" / "fig5.h", tmp_path / "c" / "fig5.c")
    assert written[1:] == [tmp_path / "c" / "fig5.h", tmp_path / "c" / "fig5.c"]
    assert stray_temporaries(tmp_path) == [] and stray_temporaries(tmp_path / "c") == []


def test_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    import eantlang.fileio as fileio

    target = tmp_path / "x.py"
    target.write_text("old\n")

    def broken(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(fileio.os, "fsync", broken)
    with pytest.raises(ExportError, match="No space left on device"):
        export(eantlang.load(XOR)[0], "python", target)
    assert target.read_text() == "old\n" and stray_temporaries(tmp_path) == []


@pytest.mark.skipif(CC is None, reason="no C compiler (cc)")
def test_the_c_has_no_globals_and_needs_only_math_h(tmp_path):
    # Every genome kind at once: a state, every activation, forward jumpers.
    every = eantlang.parse("N0/4:sigmoid Ix N1/1:gauss Iy N2/2:tanh B JR1 JF1=2\nN3/1:relu Iy")
    for k, g in enumerate([*eantlang.load(ROOT / "examples" / "fig5.eant"), every]):
        name = f"c{k}"
        header, source = to_c(g, name)
        (tmp_path / f"{name}.h").write_text(header)
        (tmp_path / f"{name}.c").write_text(source)
        includes = [line for line in source.splitlines() if line.startswith("#include")]
        assert includes == ["#include <math.h>", f'#include "{name}.h"']
        assert "#include" not in header
        obj = tmp_path / f"{name}.o"
        subprocess.run(
            [CC, *CFLAGS, "-c", "-o", str(obj), str(tmp_path / f"{name}.c")],
            check=True,
            capture_output=True,
        )
        symbols = subprocess.run(
            ["nm", "--defined-only", str(obj)], capture_output=True, text=True, check=True
        ).stdout.split("\n")
        kinds = {line.split()[1] for line in symbols if line.strip()}
        assert kinds <= {"T", "t", "r"}, symbols  # code and read-only constants only
        exported = sorted(line.split()[2] for line in symbols if " T " in line)
        assert exported == [f"{name}_reset", f"{name}_step"]
