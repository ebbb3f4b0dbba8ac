"""Consistency a user trips over: one rule for a genome that does not fit its task in
``crawl``, ``trial`` and ``evolve --from``; did-you-mean for task names and run-file keys."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EANT = Path(sys.executable).with_name("eant")

SUBSET = "genome g {\n  inputs touch theta1\n  N0/1 Itheta1\n  N1/1 Itouch\n}\n"
UNKNOWN = "genome g {\n  inputs theta1 speed\n  N0/1 Itheta1\n  N1/1 Ispeed\n}\n"
OUTPUTS = "genome g {\n  inputs theta1 theta2 touch\n  N0/1 Itheta1\n}\n"


def eant(*argv, cwd):
    env = {k: v for k, v in os.environ.items() if k != "EANT_DEBUG"}
    return subprocess.run(
        [str(EANT), *map(str, argv)], cwd=cwd, capture_output=True, env=env, timeout=120
    )


COMMANDS = [
    ["crawl", "g.eant"],
    ["trial", "crawler", "g.eant"],
    ["evolve", "crawler", "--from", "g.eant", "--budget", "20", "--quiet", "--out", "r"],
]


@pytest.mark.parametrize("argv", COMMANDS, ids=["crawl", "trial", "evolve"])
@pytest.mark.parametrize(
    ("text", "status", "words"),
    [(SUBSET, 0, ""), (UNKNOWN, 1, "speed"), (OUTPUTS, 1, "1 output")],
    ids=["subset", "unknown-input", "outputs"],
)
def test_one_rule_for_a_genome_and_its_task(tmp_path, argv, text, status, words):
    (tmp_path / "g.eant").write_text(text)
    r = eant(*argv, cwd=tmp_path)
    err = r.stderr.decode()
    assert r.returncode == status, err
    if status:
        assert err.startswith("g.eant: error: crawler: ") and words in err
        assert len(err.splitlines()) == 1


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["evolve", "crawlr", "--quiet"], "did you mean 'crawler'?"),
        (["trial", "dploe", "g.eant"], "did you mean 'dpole'?"),
    ],
)
def test_a_misspelt_task_gets_a_suggestion(tmp_path, argv, words):
    (tmp_path / "g.eant").write_text(SUBSET)
    r = eant(*argv, cwd=tmp_path)
    assert r.returncode == 2 and words in r.stderr.decode()


def test_a_misspelt_run_file_key_gets_a_suggestion(tmp_path):
    (tmp_path / "run.toml").write_text('task = "xor"\nsed = 3\n[evolution]\nbudgte = 5\n')
    r = eant("evolve", "--config", "run.toml", cwd=tmp_path)
    err = r.stderr.decode()
    assert r.returncode == 2 and "did you mean 'seed'?" in err
    (tmp_path / "run.toml").write_text('task = "xor"\n[evolution]\nbudgte = 5\n')
    err = eant("evolve", "--config", "run.toml", cwd=tmp_path).stderr.decode()
    assert "did you mean 'budget'?" in err and "mu," not in err


def test_resume_with_its_own_task_is_accepted(tmp_path):
    assert (
        eant("evolve", "xor", "--budget", "20", "--quiet", "--out", "r", cwd=tmp_path).returncode
        == 0
    )
    r = eant("evolve", "xor", "--resume", "r", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
