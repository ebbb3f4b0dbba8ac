"""Tests of ``eant evolve`` (contract: docs/cli.md, the evolve row)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from eantlang.cli import main

ROOT = Path(__file__).resolve().parents[2]
MEASURED = ("timings.csv", "timings.json")  # the files of measurements, not results


def _summary(d: Path) -> dict:
    s = json.loads((d / "summary.json").read_text())
    assert "wall_time_s" not in s  # a measurement: printed, in no file
    return s


def test_evolve_crawler_writes_results_and_prints_one_line(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["evolve", "crawler", "--seed", "3", "--out", str(out), "--quiet"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1 and "solved after" in lines[0] and str(out) in lines[0]
    # The same seed prints the same line (no wall time in it).
    assert main(["evolve", "crawler", "--seed", "3", "--out", str(tmp_path / "b"), "--quiet"]) == 0
    assert capsys.readouterr().out.splitlines() == [lines[0].replace(str(out), str(tmp_path / "b"))]
    s = _summary(out)
    assert {"task", "seed", "solved", "interactions", "best_fitness"} <= set(s)
    assert s["task"] == "crawler" and s["seed"] == 3 and s["solved"] is True
    assert isinstance(s["interactions"], int) and isinstance(s["best_fitness"], float)
    for name in ("best.eant", "history.csv", "fitness.png", "best.svg", "waveforms.png"):
        assert (out / name).exists(), name
    assert main(["check", str(out / "best.eant")]) == 0


def test_task_options_reach_the_task(tmp_path):
    out = tmp_path / "run"
    args = ["evolve", "crawler", "--seed", "1", "--budget", "200", "--out", str(out)]
    args += ["--delta-max", "8", "--steps", "30", "--theta0", "70,40", "--target", "1"]
    assert main([*args, "--quiet"]) == 0
    settings = json.loads((out / "settings.json").read_text())
    assert settings["task_options"] == {
        "delta_max": 8.0,
        "steps": 30,
        "theta0": [70.0, 40.0],
        "target": 1.0,
    }
    assert settings["config"]["budget"] == 200
    s = _summary(out)
    assert s["solved"] is False and s["interactions"] == 200


def test_evolve_xor_and_cmaes(tmp_path, capsys):
    out = tmp_path / "x"
    assert main(["evolve", "xor", "--seed", "2", "--strategy", "cmaes", "--out", str(out)]) == 0
    s = _summary(out)
    assert s["task"] == "xor" and s["strategy"] == "cmaes"
    assert "xor seed 2" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["evolve"], "give a TASK"),
        (["evolve", "chess"], "unknown task"),
        (["evolve", "xor", "--steps", "4"], "does not take --steps"),
        (["evolve", "crawler", "--theta0", "70"], "T1,T2"),
        (["evolve", "crawler", "--theta0", "10,10"], "theta0"),
        (["evolve", "crawler", "--budget", "0"], "positive integer"),
        (["evolve", "crawler", "--seed", "-3"], "integer >= 0"),
        (["evolve", "crawler", "--strategy", "ga"], "invalid choice"),
        (["evolve", "gym:NoSuchEnv-v0"], "cannot make environment"),
    ],
)
def test_usage_errors_are_one_line_exit_2(args, message, tmp_path, capsys):
    assert main([*args, "--out", str(tmp_path / "r"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_resume_errors(tmp_path, capsys):
    assert main(["evolve", "--resume", str(tmp_path / "none")]) == 2
    assert "no such run directory" in capsys.readouterr().err
    out = tmp_path / "r"
    assert main(["evolve", "xor", "--budget", "50", "--out", str(out), "--quiet"]) == 0
    assert main(["evolve", "--resume", str(out), "--seed", "4"]) == 2
    assert "--seed 4 contradicts the recorded seed 0" in capsys.readouterr().err
    (out / "checkpoint.json").write_text("{ not json")
    assert main(["evolve", "--resume", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "corrupt" in err and len(err.strip().splitlines()) == 1
    assert main(["evolve", "xor", "--out", str(out), "--quiet"]) == 2
    assert "already holds a run" in capsys.readouterr().err
    assert main(["evolve", "--resume", str(out), "--force"]) == 2
    assert "do not give --force" in capsys.readouterr().err


def test_force_replaces_a_finished_run_but_not_an_unfinished_one(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["evolve", "xor", "--seed", "1", "--out", str(out), "--quiet"]) == 0
    assert main(["evolve", "xor", "--seed", "1", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "already holds a run" in err and "--force" in err and len(err.splitlines()) == 1
    args = ["evolve", "crawler", "--seed", "2", "--budget", "300", "--out", str(out)]
    assert main([*args, "--quiet", "--force"]) == 0
    assert "crawler seed 2" in capsys.readouterr().out
    assert _summary(out)["task"] == "crawler"
    # Unfinished (a checkpoint that is not finished): refused even with --force.
    from eantlang.evolution.checkpoint import digest

    ck = json.loads((out / "checkpoint.json").read_text())
    ck["finished"] = False
    ck["digest"] = digest(ck)  # a valid checkpoint of an unfinished run, not an edited one
    (out / "checkpoint.json").write_text(json.dumps(ck))
    assert main([*args, "--quiet", "--force"]) == 2
    err = capsys.readouterr().err
    assert "unfinished run" in err and "--resume" in err and len(err.splitlines()) == 1
    assert (out / "settings.json").exists() and (out / "summary.json").exists()


def test_force_without_out_replaces_the_default_directory(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    base = ["evolve", "xor", "--seed", "3", "--budget", "60", "--quiet"]
    assert main(base) == 0
    assert main(base) == 0  # the next free name
    assert (tmp_path / "runs" / "xor-3.2" / "summary.json").exists()
    assert main([*base, "--force"]) == 0
    assert capsys.readouterr().out.splitlines()[-1].endswith("results in runs/xor-3")
    assert not (tmp_path / "runs" / "xor-3.3").exists()


def test_resume_of_a_finished_run_prints_its_result_and_recomputes_nothing(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["evolve", "xor", "--seed", "4", "--out", str(out), "--quiet"]) == 0
    first = capsys.readouterr().out.strip()
    stamps = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    assert main(["evolve", "--resume", str(out)]) == 0
    again = capsys.readouterr().out.strip()
    assert again == first.replace("; results", "; finished earlier; results")
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == stamps


def test_sigkilled_run_resumes_to_the_uninterrupted_result(tmp_path):
    """A run killed with SIGKILL after some checkpoints, then ``--resume``d, ends with the
    very files of a run that was never interrupted."""
    # The numpy backend keeps the run slow enough for the kill to land between checkpoints;
    # on the compiled backend it would often land in the writing of the results at the end.
    args = ["evolve", "crawler", "--seed", "5", "--budget", "4000", "--target", "1"]
    args += ["--backend", "numpy"]
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    assert main([*args, "--out", str(whole), "--quiet"]) == 0
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "eantlang.cli", *args, "--out", str(cut), "--quiet"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            # Killed once history.csv has lines past the checkpoint (checkpoints are some
            # seconds apart, history lines one a generation): resume must drop them.
            ck, history = cut / "checkpoint.json", cut / "history.csv"
            if ck.exists() and json.loads(ck.read_text())["generation"] >= 2:
                done = json.loads(ck.read_text())["generation"]
                if len(history.read_text().splitlines()) - 1 > done:
                    break
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run ended before it could be killed"
    assert not (cut / "summary.json").exists()
    assert main(["evolve", "--resume", str(cut), "--quiet", "--backend", "numpy"]) == 0
    assert sorted(p.name for p in cut.iterdir()) == sorted(p.name for p in whole.iterdir())
    for path in whole.iterdir():
        if path.name not in MEASURED:
            assert (cut / path.name).read_bytes() == path.read_bytes(), path.name


def test_two_workers_match_one(tmp_path):
    base = ["evolve", "crawler", "--seed", "6", "--budget", "700", "--target", "1", "--quiet"]
    assert main([*base, "--out", str(tmp_path / "a")]) == 0
    assert main([*base, "--workers", "2", "--out", str(tmp_path / "b")]) == 0
    for path in (tmp_path / "a").iterdir():
        if path.name not in MEASURED:
            assert (tmp_path / "b" / path.name).read_bytes() == path.read_bytes(), path.name


def test_help_names_the_options(capsys):
    try:
        status = main(["evolve", "--help"])
    except SystemExit as exc:
        status = exc.code
    assert status in (0, None)
    text = capsys.readouterr().out
    for flag in ("--seed", "--budget", "--strategy", "--workers", "--out", "--resume", "--force"):
        assert flag in text
    for flag in ("--quiet", "--delta-max", "--steps", "--theta0", "--target"):
        assert flag in text
