"""Attacks on the run directory: user files, foreign
directories, ``--force``, concurrent runs, stray temporary files.  The CLI is the surface
where a user meets them, so most run ``python -m eantlang`` in a subprocess."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from eantlang.evolution import EvolutionConfig, RunError, evolve, resume, rundir
from eantlang.tasks.registry import make_task

SMALL = EvolutionConfig(budget=60)


def eant(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "eantlang", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_a_users_files_are_never_deleted_or_overwritten(tmp_path):
    u = tmp_path / "u"
    u.mkdir()
    (u / "summary.json").write_text("mine\n")
    (u / "best.eant").write_text("also mine\n")
    proc = eant("evolve", "xor", "--out", "u", "--budget", "60", "--quiet", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert "summary.json" in proc.stderr and "not an eantlang run directory" in proc.stderr
    assert (u / "summary.json").read_text() == "mine\n"
    assert (u / "best.eant").read_text() == "also mine\n"
    assert sorted(p.name for p in u.iterdir()) == ["best.eant", "summary.json"]


def test_force_does_not_replace_a_foreign_settings_file(tmp_path):
    u = tmp_path / "u"
    u.mkdir()
    (u / "settings.json").write_text('{"format": "eantlang-run", "version": 1}\n')
    (u / "checkpoint.json").write_text('{"finished": true}\n')
    proc = eant("evolve", "xor", "--out", "u", "--force", "--budget", "60", "--quiet", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert (u / "settings.json").read_text() == '{"format": "eantlang-run", "version": 1}\n'
    assert (u / "checkpoint.json").read_text() == '{"finished": true}\n'


def test_force_replaces_a_finished_run_of_its_own_and_keeps_other_files(tmp_path):
    d = tmp_path / "r"
    evolve(make_task("xor"), SMALL, seed=1, out=d)
    (d / "notes.txt").write_text("keep me")
    again = evolve(make_task("xor"), SMALL, seed=2, out=d, force=True)
    assert again.seed == 2 and (d / "notes.txt").read_text() == "keep me"
    assert json.loads((d / "summary.json").read_text())["seed"] == 2


def test_force_refuses_an_unfinished_run(tmp_path):
    d = tmp_path / "r"

    class Stop(Exception):
        pass

    def stop(record):
        raise Stop

    with pytest.raises(Stop):
        evolve(make_task("xor"), EvolutionConfig(budget=500), seed=1, out=d, callback=stop)
    with pytest.raises(RunError, match="unfinished"):
        evolve(make_task("xor"), SMALL, seed=1, out=d, force=True)


def test_a_second_run_on_a_locked_directory_is_refused_naming_the_holder(tmp_path):
    d = tmp_path / "busy"
    with rundir.create(d, {"task": "xor", "task_options": {}, "seed": 0, "config": {}}):
        holder = f"in use by another eantlang run \\(process {os.getpid()}\\)"
        with pytest.raises(RunError, match=holder):
            evolve(make_task("xor"), SMALL, seed=0, out=d, force=True)
        with pytest.raises(RunError, match="in use"):
            resume(d)
    # The lock goes with its holder.
    with rundir.reopen(d):
        pass


def test_two_runs_racing_for_one_directory_leave_one_consistent_run(tmp_path):
    def start(seed: int) -> subprocess.Popen[str]:
        args = ["evolve", "xor", "--seed", str(seed), "--out", "race", "--budget", "200"]
        return subprocess.Popen(
            [sys.executable, "-m", "eantlang", *args, "--quiet"],
            cwd=tmp_path,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )

    procs = [start(1), start(2)]
    codes = sorted(p.wait(timeout=300) for p in procs)
    assert codes == [0, 2]
    d = tmp_path / "race"
    seeds = {json.loads((d / n).read_text())["seed"] for n in ("settings.json", "summary.json")}
    seeds.add(json.loads((d / "checkpoint.json").read_text())["seed"])
    assert len(seeds) == 1
    assert not [p for p in d.iterdir() if p.name.startswith(".eant-")]


def test_stray_temporary_files_are_removed_on_resume(tmp_path):
    d = tmp_path / "r"
    evolve(make_task("xor"), SMALL, seed=3, out=d)
    stray = d / ".eant-abc12_45.tmp"  # the names mkstemp makes: 8 characters
    stray.write_text("half a file")
    mine = [d / ".eant-notes", d / ".eant-abc123.tmp", d / ".eant-abc12_45.tmp.bak"]
    for path in mine:
        path.write_text("a user's file")
    resume(d)
    assert not stray.exists()
    assert all(p.read_text() == "a user's file" for p in mine)


def test_files_honour_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        evolve(make_task("xor"), SMALL, seed=3, out=tmp_path / "r")
    finally:
        os.umask(old)
    modes = {p.name: p.stat().st_mode & 0o777 for p in (tmp_path / "r").iterdir()}
    assert set(modes.values()) == {0o644}, modes
