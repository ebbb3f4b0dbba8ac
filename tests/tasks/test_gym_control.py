"""The control tasks of Gymnasium: an environment's constructor arguments (``env_kwargs``),
the continuous mapping on MuJoCo's and Box2D's action spaces, and one episode recorded for
``eant trial --plot/--animate`` (:mod:`eantlang.tasks.gymtrial`)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
import pytest

import eantlang
from eantlang.limits import MAX_FRAMES
from eantlang.tasks.gym import GymTask, GymTaskError
from eantlang.tasks.gymtrial import (
    FRAME_SIDE,
    animate_episode,
    check_animation,
    first_seed,
    plot_episode,
    record_episode,
)
from eantlang.tasks.options import Kwargs
from eantlang.tasks.registry import explicit_options, make_task

# CartPole's network: push towards the pole's fall (o2 the angle, o3 its velocity).
POLE = (
    "genome pole {\n  inputs o0 o1 o2 o3\n  outputs 2\n  N0/2 Io2=-1 Io3=-1\n  N1/2 Io2=1 Io3=1\n}"
)


def _pole():
    return eantlang.loads(POLE)[0]


# -- env_kwargs ---------------------------------------------------------------------------


def test_env_kwargs_reach_the_environment_and_are_recorded_only_when_given():
    genome = _pole()
    w = genome.weights[None, :]
    plain = GymTask("CartPole-v1", episodes=2, max_steps=20)
    sutton = GymTask(
        "CartPole-v1", episodes=2, max_steps=20, env_kwargs={"sutton_barto_reward": True}
    )
    # The usual reward is 1 a step; Sutton and Barto's is 0, and -1 when the pole falls.
    assert plain.evaluate(genome, w, 3).fitness[0] == 20.0
    assert sutton.evaluate(genome, w, 3).fitness[0] == 0.0
    assert "env_kwargs" not in plain.options
    assert sutton.options["env_kwargs"] == {"sutton_barto_reward": True}
    again = make_task(sutton.name, **sutton.options)
    assert again.env_kwargs == {"sutton_barto_reward": True}
    assert explicit_options(plain.name, plain.options) == {
        "max_steps": 20,
        "episodes": 2,
        "vector": "sync",
    }


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"sutton_barto_rewrd": True},
            r"CartPole-v1 takes no argument 'sutton_barto_rewrd' "
            r"\(did you mean 'sutton_barto_reward'\?",
        ),
        (
            {"render_mode": "human"},
            r"'render_mode' is not an argument .* renders only for an animation",
        ),
        ({"max_episode_steps": 3}, r"give --steps"),
        ({"x": [1]}, r"expected a boolean, a number or a string for 'x'"),
        ({"x": float("nan")}, r"expected a finite number for 'x'"),
        ({"not a name": 1}, r"identifiers"),
        ("continuous", r"expected a JSON object"),
    ],
)
def test_bad_env_kwargs_are_one_line(kwargs, message):
    with pytest.raises(GymTaskError, match=message) as info:
        GymTask("CartPole-v1", env_kwargs=kwargs)
    assert "\n" not in str(info.value)


def test_kwargs_are_recorded_sorted_and_keep_their_types():
    assert list(Kwargs().check({"b": 1, "a": 1.0, "c": "x", "d": False})) == ["a", "b", "c", "d"]
    checked = Kwargs().check({"n": 1, "x": 1.0})
    assert type(checked["n"]) is int and type(checked["x"]) is float


# -- the continuous mapping on the control environments -------------------------------------


def _check_unit_box(task: GymTask) -> None:
    """Actions of a space bounded by ±1: tanh of the outputs (rounded to float32), inside
    the bounds for any output, NaN as 0."""
    out = np.linspace(-30.0, 30.0, 7 * task.outputs).reshape(7, task.outputs)
    a = task.actions(out)
    assert a.dtype == np.float32 and a.shape == (7, task.outputs)
    assert np.allclose(a, np.tanh(out), atol=1e-6)
    assert a.min() == -1.0 and a.max() == 1.0
    nan = task.actions(np.full((1, task.outputs), np.nan))
    assert nan.tolist() == [[0.0] * task.outputs]


@pytest.mark.parametrize(("env_id", "outputs"), [("Hopper-v5", 3), ("Swimmer-v5", 2)])
def test_mujoco_actions_are_tanh_of_the_outputs(env_id, outputs):
    pytest.importorskip("mujoco", reason="needs the mujoco extra: pip install 'eantlang[mujoco]'")
    task = GymTask(env_id, max_steps=5, episodes=1)
    env = task._make()
    try:
        assert env.action_space.low.tolist() == [-1.0] * outputs
        assert env.action_space.high.tolist() == [1.0] * outputs
    finally:
        env.close()
    assert task.outputs == outputs
    _check_unit_box(task)


def test_lunar_lander_continuous_takes_two_outputs_in_its_box():
    pytest.importorskip("Box2D", reason="needs the box2d extra: pip install 'eantlang[box2d]'")
    pytest.importorskip("pygame", reason="needs the box2d extra: pip install 'eantlang[box2d]'")
    discrete = GymTask("LunarLander-v3", max_steps=5, episodes=1)
    task = GymTask("LunarLander-v3", max_steps=5, episodes=1, env_kwargs={"continuous": True})
    assert (
        discrete.outputs == 4
        and task.outputs == 2
        and task.inputs == tuple(f"o{i}" for i in range(8))
    )
    _check_unit_box(task)
    genome = eantlang.loads(
        "genome l {\n  inputs o0 o1\n  outputs 2\n  N0/1 Io0=1\n  N1/1 Io1=1\n}"
    )[0]
    ev = task.evaluate(genome, genome.weights[None, :], 0)
    assert np.isfinite(ev.fitness).all()


# -- one episode recorded ---------------------------------------------------------------------


def test_the_recorded_episode_is_the_trials_first():
    genome = _pole()
    task = GymTask("CartPole-v1", episodes=3, max_steps=60)
    episode = record_episode(task, genome, 5)
    assert episode.seed == first_seed(task, 5) and episode.seed % 2 == 0
    alone = task.returns(genome, genome.weights[None, :], np.array([episode.seed]))
    assert episode.total == alone[0] and len(episode.rewards) == int(alone[0])
    assert episode.frames == []


def test_cartpole_animates_every_step_and_plots_its_rewards(tmp_path):
    from PIL import Image

    genome = _pole()
    task = GymTask("CartPole-v1", episodes=1, max_steps=12)
    check_animation(task)
    episode = record_episode(task, genome, 0, render=True)
    assert len(episode.frames) == len(episode.rewards) + 1 == 13
    assert max(episode.frames[0].size) == FRAME_SIDE and episode.frames[0].mode == "P"
    gif, png = tmp_path / "pole.gif", tmp_path / "pole.png"
    animate_episode(episode, gif)
    plot_episode(episode, png, title="pole")
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames >= 2
        durations = []
        for i in range(im.n_frames):
            im.seek(i)
            durations.append(im.info["duration"])
    # CartPole's 50 frames a second, 20 ms each (identical frames merged by the writer).
    assert sum(durations) == 13 * 20
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_an_animation_is_bounded_and_needs_rgb_array():
    import gymnasium as gym

    with pytest.raises(GymTaskError, match=f"at most {MAX_FRAMES:,} frames.*--steps N"):
        check_animation(GymTask("CartPole-v1", max_steps=MAX_FRAMES))
    check_animation(GymTask("CartPole-v1", max_steps=MAX_FRAMES - 1))

    class Blind(gym.Env):
        metadata: ClassVar[dict] = {"render_modes": ["human"]}
        observation_space = gym.spaces.Box(-1.0, 1.0, (1,))
        action_space = gym.spaces.Discrete(2)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            return np.zeros(1, dtype=np.float32), {}

        def step(self, action):
            return np.zeros(1, dtype=np.float32), 1.0, True, False, {}

    if "eantlangtest/Blind-v0" not in gym.registry:
        gym.register(id="eantlangtest/Blind-v0", entry_point=Blind, max_episode_steps=10)
    with pytest.raises(
        GymTaskError, match=r"Blind-v0 has no rgb_array render mode \(its modes: human\)"
    ):
        check_animation(GymTask("eantlangtest/Blind-v0"))


@pytest.mark.parametrize("missing", ["Box2D", "pygame"])
def test_without_box2d_the_command_names_the_extra(tmp_path, missing):
    import subprocess
    import sys

    out = tmp_path / "run"
    code = (
        "import sys\n"
        f"sys.modules[{missing!r}] = None  # as if not installed\n"
        "from eantlang.cli import main\n"
        "sys.exit(main(['evolve', 'gym:BipedalWalker-v3', '--budget', '10', '--quiet', "
        f"'--out', {str(out)!r}]))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 2 and r.stdout == "" and not out.exists()
    assert r.stderr.strip().splitlines() == [
        "eant evolve: error: gym: BipedalWalker-v3 needs Box2D, which is not installed; "
        "install it with: pip install 'eantlang[box2d]'"
    ]


# -- environments whose reset does not start afresh -------------------------------------------


def test_a_walker_episode_is_a_function_of_its_seed_alone():
    # BipedalWalker keeps one Box2D world across resets: without a new environment per
    # episode, an episode's last bits depend on the episodes the environment ran before.
    pytest.importorskip("Box2D", reason="needs the box2d extra: pip install 'eantlang[box2d]'")
    from eantlang.tasks.gymenv import REMADE_ON_RESET

    assert "BipedalWalker-v3" in REMADE_ON_RESET
    reads = " ".join(f"Io{i}" for i in range(24))
    text = "genome w {\n  inputs " + " ".join(f"o{i}" for i in range(24)) + "\n  outputs 4\n"
    text += "".join(f"  N{k}/24 {reads}\n" for k in range(4)) + "}"
    genome = eantlang.loads(text)[0]
    w = np.random.default_rng(3).normal(0.0, 0.5, (1, len(genome)))
    task = GymTask("BipedalWalker-v3", max_steps=120, episodes=1)
    seeds = np.array([10, 12, 14])
    together = task.returns(genome, np.repeat(w, 3, axis=0), seeds)
    alone = [task.returns(genome, w, seeds[i : i + 1])[0] for i in (2, 0, 1)]
    assert together.tolist() == [alone[1], alone[2], alone[0]]
    fresh = GymTask("BipedalWalker-v3", max_steps=120, episodes=1, vector="none")
    assert fresh.returns(genome, np.repeat(w, 3, axis=0), seeds).tolist() == together.tolist()


def test_mujoco_warnings_become_python_warnings_without_a_log_file(tmp_path, monkeypatch, capfd):
    pytest.importorskip("mujoco", reason="needs the mujoco extra: pip install 'eantlang[mujoco]'")
    import warnings

    monkeypatch.chdir(tmp_path)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        GymTask("HalfCheetah-v5", max_steps=5, episodes=1)
    # Neither MuJoCo's own line on stderr nor its log file in the working directory.
    assert "settotalmass" not in capfd.readouterr().err
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    mine = [w for w in seen if str(w.message).startswith("MuJoCo: ")]
    if not mine:
        pytest.skip("this MuJoCo does not warn about HalfCheetah-v5's model")
    assert all(issubclass(w.category, RuntimeWarning) for w in mine)
    assert "settotalmass" in str(mine[0].message)
