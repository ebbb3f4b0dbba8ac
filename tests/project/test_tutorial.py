"""docs/tutorial.md stays true: its console blocks are run and their output compared."""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "tutorial.md"
EANT = Path(sys.executable).with_name("eant")


def console_commands() -> list[tuple[str, str]]:
    """(command, expected output) for every ``$ `` line of the page's console blocks."""
    out: list[tuple[str, str]] = []
    for block in re.findall(r"```console\n(.*?)```", PAGE.read_text(encoding="utf-8"), re.S):
        for chunk in re.split(r"^\$ ", block, flags=re.M)[1:]:
            command, _, expected = chunk.partition("\n")
            out.append((command, expected))
    return out


def test_the_page_has_commands():
    commands = [c for c, _ in console_commands()]
    assert len(commands) >= 8
    assert any(c.startswith("eant evolve crawler") for c in commands)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    path = tmp_path_factory.mktemp("tutorial")
    for f in [
        *(ROOT / "docs" / "tutorial").glob("*.eant"),
        *(ROOT / "docs" / "tutorial").glob("*.toml"),
    ]:
        shutil.copy(f, path)
    return path


@pytest.mark.parametrize(("command", "expected"), console_commands(), ids=lambda c: c[:40])
def test_command_prints_what_the_page_shows(workdir, command, expected):
    argv = shlex.split(command)
    assert argv[0] == "eant"
    done = subprocess.run(
        [str(EANT), *argv[1:]], cwd=workdir, capture_output=True, text=True, timeout=300
    )
    assert done.stdout + done.stderr == expected
    # Genome problems exit 1 (`FILE:LINE:COL: error[CODE]`, or `FILE: error: TASK: ...` for
    # a genome that does not fit its task), usage errors (`eant CMD: error: ...`) 2.
    unfit = ": error: " in expected and not expected.startswith("eant ")
    status = 1 if "error[" in expected or unfit else 2 if expected.startswith("eant ") else 0
    assert done.returncode == status


def test_a_bad_run_file_value_is_reported_as_the_page_says(tmp_path):
    """The page's example of a bad value in ``run.toml`` (``budget = 0``) is the real message."""
    text = (ROOT / "docs" / "tutorial" / "run.toml").read_text(encoding="utf-8")
    assert text.count("budget = 2000\n") == 1
    (tmp_path / "run.toml").write_text(text.replace("budget = 2000", "budget = 0"))
    done = subprocess.run(
        [str(EANT), "evolve", "--config", "run.toml"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 2 and done.stdout == ""
    (line,) = done.stderr.splitlines()
    assert line.startswith("eant evolve: error: run.toml:11: evolution.budget:")
    page = PAGE.read_text(encoding="utf-8")
    assert f"```toml\n{text}```" in page  # the file the page shows, so its line numbers
    assert "with\n`budget = 0` in the file above" in page
    assert f"`{line}`" in page
