"""Files lost or written where they should not be: eantlang deletes only what its run
wrote, writes only into its own files, and never replaces a file that a rename would
betray (``docs/reliability.md``, "Ownership" and "Atomicity")."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from eantlang.evolution import EvolutionConfig, evolve, rundir
from eantlang.tasks.registry import make_task

ROOT = Path(__file__).resolve().parents[2]
EANT = Path(sys.executable).with_name("eant")
SMALL = EvolutionConfig(budget=30)


def eant(*argv, cwd):
    env = {k: v for k, v in os.environ.items() if k != "EANT_DEBUG"}
    return subprocess.run(
        [str(EANT), *map(str, argv)], cwd=cwd, capture_output=True, env=env, timeout=120
    )


def one_line(r, status=2):
    err = r.stderr.decode("utf-8", "replace")
    assert r.returncode == status, err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    return err


MINE = ("waveforms.png", "dpole.png", ".eant-notes", ".eant-abc123.tmp", "notes.txt")


def test_force_keeps_the_files_a_run_of_its_task_never_wrote(tmp_path):
    d = tmp_path / "r"
    evolve(make_task("xor"), SMALL, seed=1, out=d)
    for name in MINE:
        (d / name).write_text("mine\n")
    evolve(make_task("xor"), SMALL, seed=2, out=d, force=True)
    assert all((d / name).read_text() == "mine\n" for name in MINE)
    assert json.loads((d / "summary.json").read_text())["seed"] == 2


def test_force_deletes_the_task_files_its_run_wrote(tmp_path):
    d = tmp_path / "r"
    evolve(make_task("crawler", steps=10), SMALL, seed=1, out=d)
    assert (d / "waveforms.png").exists()
    (d / "dpole.png").write_text("mine\n")  # no crawler run writes it
    evolve(make_task("xor"), SMALL, seed=2, out=d, force=True)
    assert not (d / "waveforms.png").exists()
    assert (d / "dpole.png").read_text() == "mine\n"


def test_resume_keeps_a_users_dot_eant_files(tmp_path):
    d = tmp_path / "r"
    evolve(make_task("xor"), SMALL, seed=1, out=d)
    (d / "checkpoint.json").unlink()
    for name in MINE:
        (d / name).write_text("mine\n")
    assert eant("evolve", "--resume", d, "--quiet", cwd=tmp_path).returncode == 0
    assert all((d / name).read_text() == "mine\n" for name in MINE)


@pytest.mark.parametrize("name", ["history.csv", "summary.json", "checkpoint.json", "best.eant"])
def test_a_run_file_replaced_by_a_symlink_is_refused_and_its_target_untouched(tmp_path, name):
    d = tmp_path / "r"
    evolve(make_task("xor"), EvolutionConfig(budget=60), seed=1, out=d)
    victim = tmp_path / "elsewhere" / "victim"
    victim.parent.mkdir()
    victim.write_text("precious\n")
    if name != "checkpoint.json":
        (d / "checkpoint.json").unlink()  # so that resume would write every file again
    (d / name).unlink()
    os.symlink(victim, d / name)
    err = one_line(eant("evolve", "--resume", d, "--quiet", cwd=tmp_path))
    # (a checkpoint that is not JSON is refused as corrupt before the directory is opened)
    assert name in err and ("symbolic link" in err or "corrupt" in err)
    assert victim.read_text() == "precious\n"
    err = one_line(eant("evolve", "xor", "--budget", "30", "--out", d, "--force", cwd=tmp_path))
    assert victim.read_text() == "precious\n"


@pytest.mark.parametrize("stop", range(len(rundir.run_files("crawler")) - 1))
def test_an_interrupted_force_is_taken_up_by_force_and_by_resume(tmp_path, stop, monkeypatch):
    # --force deletes the old run's files one by one (the results, then the checkpoint) and
    # writes the new settings over the old: interrupted after any deletion, the directory is
    # a run's that both --force and --resume take (a finished one, or settings alone).
    d = tmp_path / "r"
    evolve(make_task("crawler", steps=10), SMALL, seed=1, out=d)
    (d / "notes.txt").write_text("mine\n")
    names = rundir.run_files("crawler")
    for name in names[: stop + 1]:
        (d / name).unlink(missing_ok=True)
    again = tmp_path / "again"
    shutil.copytree(d, again)
    r = eant("evolve", "xor", "--budget", "30", "--quiet", "--out", d, "--force", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = eant("evolve", "--resume", again, "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (d / "notes.txt").read_text() == "mine\n"


def test_fmt_write_refuses_a_read_only_file(tmp_path):
    f = tmp_path / "g.eant"
    f.write_text("N0/2   Ix Iy\n")
    f.chmod(0o444)
    err = one_line(eant("fmt", "--write", f, cwd=tmp_path))
    assert err.startswith("eant fmt: error:") and "read-only" in err
    assert f.read_text() == "N0/2   Ix Iy\n"
    assert f.stat().st_mode & 0o777 == 0o444


def test_fmt_write_refuses_a_hard_linked_file(tmp_path):
    f = tmp_path / "g.eant"
    f.write_text("N0/2   Ix Iy\n")
    other = tmp_path / "other.eant"
    os.link(f, other)
    err = one_line(eant("fmt", "--write", f, cwd=tmp_path))
    assert "2 hard links" in err
    assert f.read_text() == other.read_text() == "N0/2   Ix Iy\n"
    assert os.stat(f).st_ino == os.stat(other).st_ino
