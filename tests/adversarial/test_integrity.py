"""Attacks on resume: edited checkpoints and settings,
mismatched files, hostile JSON, module names in task ids."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from eantlang.evolution import CheckpointError, EvolutionConfig, evolve, resume
from eantlang.evolution.checkpoint import digest
from eantlang.tasks.gym import GymTaskError
from eantlang.tasks.registry import make_task

CFG = EvolutionConfig(budget=400)


class _Stop(Exception):
    pass


def _cut(tmp_path: Path, seed: int = 5) -> Path:
    """A crawler run stopped after its first generation's checkpoint."""
    d = tmp_path / "cut"

    def stop(record):
        raise _Stop

    with pytest.raises(_Stop):
        evolve(make_task("crawler", steps=20), CFG, seed=seed, out=d, callback=stop)
    return d


def _edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data, indent=1) + "\n")


@pytest.mark.parametrize(
    "change",
    [
        lambda d: d.update(interactions=10**30),
        lambda d: d.update(finished=True),
        lambda d: d.update(generation=d["generation"] + 1),
        lambda d: d["rng"]["state"].update(state=d["rng"]["state"]["state"] + 1),
        lambda d: d["history"].append(d["history"][-1]),
        lambda d: d["population"].append(d["population"][0]),
    ],
    ids=["interactions", "finished", "generation", "rng", "history", "duplicate-species"],
)
def test_an_edited_checkpoint_is_refused(tmp_path, change):
    d = _cut(tmp_path)
    _edit(d / "checkpoint.json", change)
    with pytest.raises(CheckpointError, match="corrupt checkpoint"):
        resume(d)


def test_an_edited_checkpoint_with_a_recomputed_digest_is_still_checked(tmp_path):
    d = _cut(tmp_path)

    def change(data):
        data["population"].append(data["population"][0])
        data["digest"] = digest(data)

    _edit(d / "checkpoint.json", change)
    with pytest.raises(CheckpointError, match="species id repeats"):
        resume(d)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda d: d["config"].update(budget=10**6), "config.budget"),
        (lambda d: d["config"].update(mu=1), "config.mu"),
        (lambda d: d["task_options"].update(steps=30), "task_options"),
        (lambda d: d.update(config={}), "config."),
    ],
    ids=["budget", "mu", "steps", "empty-config"],
)
def test_edited_settings_are_refused_naming_the_field(tmp_path, change, field):
    d = _cut(tmp_path)
    _edit(d / "settings.json", change)
    with pytest.raises(CheckpointError, match=f"field '{field}"):
        resume(d)


def test_settings_edited_before_any_checkpoint_are_refused(tmp_path):
    d = _cut(tmp_path)
    (d / "checkpoint.json").unlink()
    _edit(d / "settings.json", lambda s: s["config"].update(budget=5))
    with pytest.raises(CheckpointError, match="edited or corrupt"):
        resume(d)


def test_a_checkpoint_of_other_settings_is_refused_naming_the_field(tmp_path):
    d = _cut(tmp_path)
    other = tmp_path / "other"

    def stop(record):
        raise _Stop

    with pytest.raises(_Stop):
        evolve(make_task("crawler", steps=20), CFG.replace(budget=500), seed=5, out=other,
               callback=stop)  # fmt: skip
    (d / "checkpoint.json").write_text((other / "checkpoint.json").read_text())
    with pytest.raises(CheckpointError, match=r"other settings \('config.budget'"):
        resume(d)


@pytest.mark.parametrize("text", ["[" * 100_000, '{"format": ' * 100_000])
def test_deeply_nested_json_is_a_clean_error(tmp_path, text):
    d = _cut(tmp_path)
    (d / "checkpoint.json").write_text(text)
    with pytest.raises(CheckpointError, match=r"nested too deeply|not JSON"):
        resume(d)


def test_version_true_is_not_version_one(tmp_path):
    d = _cut(tmp_path)
    text = (d / "checkpoint.json").read_text().replace('"version": 1', '"version": true')
    (d / "checkpoint.json").write_text(text)
    with pytest.raises(CheckpointError, match="version"):
        resume(d)


def test_a_module_name_in_a_task_id_is_never_imported(tmp_path):
    # A module beside the run that would leave a file behind if it were ever imported.
    (tmp_path / "evilmod.py").write_text("open('IMPORTED', 'w').close()\n")
    with pytest.raises(GymTaskError, match="names a module"):
        make_task("gym:evilmod:X-v0")
    with pytest.raises(GymTaskError, match="not a registered"):
        make_task("gym:NoSuchEnv-v0")
    proc = subprocess.run(
        [sys.executable, "-m", "eantlang", "evolve", "gym:this:X-v0", "--quiet"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2 and "Zen" not in proc.stdout and "Beautiful" not in proc.stdout


def test_resume_never_imports_a_module_named_in_settings(tmp_path):
    d = _cut(tmp_path)
    (tmp_path / "evilmod.py").write_text("open('IMPORTED', 'w').close()\n")

    def change(s):
        s["task"] = "gym:evilmod:X-v0"
        s["task_options"] = {}
        s["digest"] = digest(s)  # even a settings file that passes its digest

    _edit(d / "settings.json", change)
    proc = subprocess.run(
        [sys.executable, "-m", "eantlang", "evolve", "--resume", str(d), "--quiet"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert not (tmp_path / "IMPORTED").exists()


def test_gym_import_is_an_explicit_flag_of_each_command(tmp_path):
    # A module of the user's that registers an environment: imported only behind --gym-module,
    # on the command that names it, never because a settings file names it.
    (tmp_path / "mymod.py").write_text(
        "import gymnasium\nopen('IMPORTED', 'a').close()\n"
        "gymnasium.register('mymod/Pole-v0', "
        "entry_point='gymnasium.envs.classic_control:CartPoleEnv', max_episode_steps=20)\n"
    )
    run = [sys.executable, "-m", "eantlang", "evolve", "--quiet"]
    task = ["gym:mymod:mymod/Pole-v0", "--budget", "10", "--episodes", "1", "--out", "r"]
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}

    def eant(*args):
        return subprocess.run(
            [*run, *args], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
        )

    refused = eant(*task)
    assert refused.returncode == 2 and "--gym-module" in refused.stderr, refused.stderr
    assert not (tmp_path / "IMPORTED").exists() and not (tmp_path / "r").exists()
    ran = eant(*task, "--gym-module")
    assert ran.returncode == 0, ran.stderr
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["task"] == task[0]
    (tmp_path / "IMPORTED").unlink()
    again = eant("--resume", "r")  # the settings name the module: not imported without the flag
    assert again.returncode == 2 and not (tmp_path / "IMPORTED").exists(), again.stderr
    assert eant("--resume", "r", "--gym-module").returncode == 0
