"""The language server through a real editor's client: Neovim's built-in LSP client,
headless (``tests/adversarial/data/nvim_lsp.lua``). Skipped where ``nvim`` is not installed
(CI installs it: ``.ci/run``)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("pygls")

NVIM = shutil.which("nvim")
EANT = Path(sys.executable).with_name("eant")
SCRIPT = Path(__file__).with_name("data") / "nvim_lsp.lua"

pytestmark = pytest.mark.skipif(NVIM is None, reason="needs Neovim (apt-get install neovim)")


def test_neovim_gets_diagnostics_hover_tokens_formatting_and_a_clean_exit(tmp_path):
    genome = tmp_path / "bad.eant"
    genome.write_text("# é, then a typo\ngenome g {\n  inputs x y\n  N0/2   Ix Itouhc\n}\n")
    out = tmp_path / "out.json"
    env = {
        **{k: v for k, v in os.environ.items() if k != "EANT_DEBUG"},
        "EANT": str(EANT),
        "FILE": str(genome),
        "OUT": str(out),
        "XDG_STATE_HOME": str(tmp_path / "state"),
        "XDG_DATA_HOME": str(tmp_path / "data"),
        "XDG_CONFIG_HOME": str(tmp_path / "config"),
    }
    proc = subprocess.Popen(
        [NVIM, "--headless", "--clean", "-n", "-u", "NONE", "-c", f"luafile {SCRIPT}"],
        cwd=tmp_path,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        proc.communicate(timeout=90)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, 9)
        proc.communicate(timeout=10)
        pytest.fail("Neovim did not finish")
    data = json.loads(out.read_text())
    assert data["attached"], data
    (d,) = data["diagnostics"]
    assert d["code"] == "unknown-input" and (d["lnum"], d["col"]) == (3, 12), d
    assert data["hover"]["answered"] and data["hover"]["result"], data
    assert data["far"]["answered"], data
    assert data["tokens"]["answered"] and data["tokens"]["result"]["data"], data
    edits = data["formatting"]["result"]
    assert edits and "N0/2 Ix Itouhc" in edits[0]["newText"], data
    assert data["exit_code"] == 0, data
