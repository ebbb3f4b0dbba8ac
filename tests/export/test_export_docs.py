"""The examples of docs/export.md work as written: the C main compiles with the exported
crawler champion and prints the interpreter's outputs, the Python loop prints eant crawl's
fitness, the five onnxruntime lines run the model."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from export_harness import CC, CFLAGS, interpreter

import eantlang
from eantlang.cli import main
from eantlang.export import export

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "export.md"
CHAMPION = Path(__file__).resolve().parent / "crawler_champion.eant"
OBSERVATIONS = [[0.5128, 0.4970, 0.0], [0.5385, 0.4379, 0.0], [0.8, 0.2, 1.0], [0.3, 0.9, 1.0]]


def block(marker: str) -> str:
    """The code block that follows ``<!-- marker -->`` in the page."""
    text = PAGE.read_text(encoding="utf-8")
    after = text.split(f"<!-- {marker} -->\n", 1)[1]
    assert after.startswith("```")
    return after.split("\n", 1)[1].split("\n```\n", 1)[0] + "\n"


@pytest.mark.skipif(CC is None, reason="no C compiler (cc)")
def test_the_c_main(tmp_path):
    (genome,) = eantlang.load(CHAMPION)
    export(genome, "c", tmp_path, name="crawler")
    (tmp_path / "main.c").write_text(block("export-c-main"), encoding="utf-8")
    subprocess.run(
        [CC, *CFLAGS, "-o", "crawler", "main.c", "crawler.c", "-lm"],
        cwd=tmp_path, check=True, capture_output=True, text=True,
    )  # fmt: skip
    feed = "".join(" ".join(map(str, row)) + "\n" for row in OBSERVATIONS)
    done = subprocess.run(
        [str(tmp_path / "crawler")], input=feed, capture_output=True, text=True, check=True
    )
    printed = np.array([[float(v) for v in line.split()] for line in done.stdout.splitlines()])
    assert np.array_equal(printed, interpreter(genome, np.array(OBSERVATIONS)))


def test_the_python_loop(tmp_path, capsys, monkeypatch):
    (genome,) = eantlang.load(CHAMPION)
    export(genome, "python", tmp_path / "crawler.py")
    assert main(["crawl", str(CHAMPION)]) == 0
    expected = capsys.readouterr().out.strip()
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "crawler", raising=False)
    exec(compile(block("export-python"), "export.md", "exec"), {})
    assert float(capsys.readouterr().out) == float(expected)


def test_the_module_as_a_script(tmp_path):
    (genome,) = eantlang.load(CHAMPION)
    export(genome, "python", tmp_path / "crawler.py")
    feed = "".join(" ".join(map(str, row)) + "\n" for row in OBSERVATIONS)
    done = subprocess.run(
        [sys.executable, "-I", "crawler.py"],
        cwd=tmp_path, input=feed, capture_output=True, text=True, check=True,
        env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"},
    )  # fmt: skip
    printed = np.array([[float(v) for v in line.split()] for line in done.stdout.splitlines()])
    assert np.array_equal(printed, interpreter(genome, np.array(OBSERVATIONS)))


def test_the_onnxruntime_lines(tmp_path, monkeypatch):
    pytest.importorskip("onnxruntime")
    (genome,) = eantlang.load(CHAMPION)
    export(genome, "onnx", tmp_path / "crawler.onnx")
    code = block("export-onnx")
    assert len(code.strip().splitlines()) == 5
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(code, "export.md", "exec"), scope)
    ref = interpreter(genome, np.array(OBSERVATIONS[:2]))
    assert np.allclose(scope["outputs"], ref[-1], rtol=1e-6, atol=0)
