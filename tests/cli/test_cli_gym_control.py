"""``--env-kwargs`` of ``eant evolve`` and ``eant trial`` (settings.json, ``--resume``, run
files) and ``eant trial gym:<id> --plot/--animate``."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from eantlang.cli import main

POLE = (
    "genome pole {\n  inputs o0 o1 o2 o3\n  outputs 2\n  N0/2 Io2=-1 Io3=-1\n"
    "  N1/2 Io2=1 Io3=1\n}\n"
)
SUTTON = '{"sutton_barto_reward": true}'
EVOLVE = ["evolve", "gym:CartPole-v1", "--steps", "20", "--episodes", "1", "--budget", "12"]


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_env_kwargs_are_recorded_only_when_given(tmp_path, capsys):
    plain, sutton = tmp_path / "plain", tmp_path / "sutton"
    assert run(capsys, *EVOLVE, "--quiet", "--out", str(plain))[0] == 0
    assert run(capsys, *EVOLVE, "--env-kwargs", SUTTON, "--quiet", "--out", str(sutton))[0] == 0
    recorded = json.loads((sutton / "settings.json").read_text())["task_options"]
    assert recorded["env_kwargs"] == {"sutton_barto_reward": True}
    assert "env_kwargs" not in json.loads((plain / "settings.json").read_text())["task_options"]
    # Sutton and Barto's reward is 0 a step, -1 when the pole falls: another fitness.
    assert json.loads((plain / "summary.json").read_text())["best_fitness"] > 0
    assert json.loads((sutton / "summary.json").read_text())["best_fitness"] <= 0


def test_resume_takes_the_recorded_env_kwargs_and_refuses_others(tmp_path, capsys):
    out = tmp_path / "run"
    assert run(capsys, *EVOLVE, "--env-kwargs", SUTTON, "--quiet", "--out", str(out))[0] == 0
    same = '{"sutton_barto_reward":true}'
    status, _, err = run(capsys, "evolve", "--resume", str(out), "--env-kwargs", same, "--quiet")
    assert status == 0 and err == ""
    status, _, err = run(
        capsys, "evolve", "--resume", str(out), "--env-kwargs", '{"sutton_barto_reward": false}'
    )
    assert status == 2
    assert err.splitlines() == [
        'eant evolve: error: --env-kwargs {"sutton_barto_reward": false} contradicts the '
        f'recorded env_kwargs {{"sutton_barto_reward": true}} in {out / "settings.json"}'
    ]


def test_a_run_without_env_kwargs_refuses_them_on_resume(tmp_path, capsys):
    out = tmp_path / "run"
    assert run(capsys, *EVOLVE, "--quiet", "--out", str(out))[0] == 0
    status, _, err = run(capsys, "evolve", "--resume", str(out), "--env-kwargs", SUTTON)
    assert status == 2 and "contradicts the recorded env_kwargs (not set" in err


def test_dump_config_round_trips_env_kwargs(tmp_path, capsys):
    status, text, _ = run(capsys, *EVOLVE, "--env-kwargs", SUTTON, "--dump-config")
    assert status == 0
    assert 'env_kwargs = {"sutton_barto_reward" = true}' in text.splitlines()
    path = tmp_path / "run.toml"
    path.write_text(text)
    status, again, _ = run(capsys, "evolve", "--config", str(path), "--dump-config")
    assert status == 0 and again == text
    out = tmp_path / "run"
    assert run(capsys, "evolve", "--config", str(path), "--quiet", "--out", str(out))[0] == 0
    recorded = json.loads((out / "settings.json").read_text())["task_options"]
    assert recorded["env_kwargs"] == {"sutton_barto_reward": True}


def test_a_bad_env_kwargs_in_a_run_file_names_its_line(tmp_path, capsys):
    path = tmp_path / "run.toml"
    path.write_text('task = "gym:CartPole-v1"\n[task_options]\nenv_kwargs = {a = [1]}\n')
    status, _, err = run(capsys, "evolve", "--config", str(path))
    assert status == 2 and err.count("\n") == 1
    assert err.startswith(f"eant evolve: error: {path}:3: task_options.env_kwargs: expected")


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("nope", "argument --env-kwargs: expected a JSON object of names to scalars"),
        ('{"a": NaN}', "argument --env-kwargs: expected a JSON object"),
        ('{"a": null}', "expected a boolean, a number or a string for 'a'"),
        ("[1]", "expected a JSON object"),
        ('{"sutton": true}', "CartPole-v1 takes no argument 'sutton'"),
        ('{"render_mode": "human"}', "'render_mode' is not an argument"),
    ],
)
def test_bad_env_kwargs_are_one_line_and_nothing_is_written(tmp_path, capsys, value, words):
    out = tmp_path / "run"
    status, _, err = run(capsys, *EVOLVE, "--env-kwargs", value, "--out", str(out))
    assert status == 2 and err.count("\n") == 1 and words in err
    assert err.startswith("eant evolve: error: ") and not out.exists()


def test_a_task_without_env_kwargs_refuses_them(capsys):
    status, _, err = run(capsys, "evolve", "xor", "--env-kwargs", SUTTON)
    assert status == 2 and err == "eant evolve: error: task xor does not take --env-kwargs\n"


# -- eant trial gym:<id> --plot/--animate ---------------------------------------------------


def test_trial_takes_env_kwargs(tmp_path, capsys):
    genome = tmp_path / "pole.eant"
    genome.write_text(POLE)
    args = ["trial", "gym:CartPole-v1", str(genome), "--steps", "20", "--episodes", "1"]
    assert run(capsys, *args) == (0, "20.0\n", "")
    assert run(capsys, *args, "--env-kwargs", SUTTON) == (0, "0.0\n", "")


def test_trial_plots_and_animates_cartpole(tmp_path, capsys):
    from PIL import Image

    genome = tmp_path / "pole.eant"
    genome.write_text(POLE)
    gif, png = tmp_path / "pole.gif", tmp_path / "pole.png"
    args = ["trial", "gym:CartPole-v1", str(genome), "--steps", "30", "--episodes", "2"]
    status, out, err = run(capsys, *args, "--plot", str(png), "--animate", str(gif))
    assert (status, out, err) == (0, "30.0\n", "")
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames >= 2
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_trial_animation_refusals_are_one_line(tmp_path, capsys):
    genome = tmp_path / "pole.eant"
    genome.write_text(POLE)
    gif = tmp_path / "pole.gif"
    base = ["trial", "gym:CartPole-v1", str(genome), "--animate", str(gif)]
    status, out, err = run(capsys, *base, "--steps", "5000")
    assert status == 2 and out == "" and not gif.exists()
    assert err == (
        "eant trial: error: gym: CartPole-v1 has episodes of up to 5,000 steps; an animation "
        "holds at most 2,000 frames in memory, so give --steps N with N at most 1,999\n"
    )
    status, _, err = run(capsys, *base[:-1], str(tmp_path / "pole.mp4"))
    assert status == 2 and "--animate" in err and err.count("\n") == 1


def test_trial_animates_a_mujoco_environment_headless(tmp_path):
    pytest.importorskip("mujoco", reason="needs the mujoco extra: pip install 'eantlang[mujoco]'")
    genome = tmp_path / "swim.eant"
    genome.write_text("genome s {\n  inputs o0 o1\n  outputs 2\n  N0/1 Io0=1\n  N1/1 Io1=-1\n}\n")
    gif = tmp_path / "swim.gif"
    code = (
        "import sys\nfrom eantlang.cli import main\n"
        f"sys.exit(main(['trial', 'gym:Swimmer-v5', {str(genome)!r}, '--steps', '8', "
        f"'--episodes', '1', '--animate', {str(gif)!r}]))\n"
    )
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    if r.returncode == 2 and "cannot render" in r.stderr:
        pytest.skip(f"MuJoCo cannot render here with MUJOCO_GL={env['MUJOCO_GL']}: {r.stderr}")
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert float(r.stdout) < 1e3 and gif.read_bytes()[:6] == b"GIF89a"
