"""eantlang/DoublePole-v0: the Gymnasium checker, episodes equal to the task's trials,
options, rendering."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import eantlang
import eantlang.envs  # registers the environments
from eantlang.envs.dpole import ENV_ID, render_frame
from eantlang.tasks.dpole import DoublePoleError, run_trial

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
LINEAR = eantlang.load(EXAMPLES / "dpole_linear.eant")[0]


@pytest.mark.parametrize("velocities", [True, False])
def test_passes_the_gymnasium_checker_without_warnings(velocities):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(ENV_ID, velocities=velocities).unwrapped)
        check_env(gym.make(ENV_ID, velocities=velocities, render_mode="rgb_array").unwrapped)


def episode(env, genome, start=None):
    from eantlang.evaluation import Network

    net = Network(genome)
    obs, info = env.reset(seed=0, options=None if start is None else {"start": start})
    states, total = [info["state"]], 0.0
    while True:
        a = net.step(obs)
        obs, r, terminated, truncated, info = env.step(np.asarray(a, dtype=np.float64))
        states.append(info["state"])
        total += r
        if terminated or truncated:
            return total, np.array(states), terminated


def test_an_episode_is_the_task_trial():
    env = gym.make(ENV_ID, steps=500)
    total, states, terminated = episode(env, LINEAR, start=[0.3, 0.0, -0.05, 0.0])
    trial = run_trial(LINEAR, steps=500, start=(0.3, 0.0, -0.05, 0.0))
    assert total == trial.balanced == 500 and not terminated
    assert np.allclose(states, trial.states, rtol=1e-9, atol=1e-12)
    zero = LINEAR.with_weights(np.r_[1.0, np.zeros(len(LINEAR) - 1)])
    total, states, terminated = episode(gym.make(ENV_ID), zero)
    assert terminated and total == 22 and len(states) == 24  # the failing action earns 0


def test_spaces_and_defaults():
    env = gym.make(ENV_ID, velocities=False)
    assert env.observation_space.shape == (3,) and env.action_space.shape == (1,)
    assert env.unwrapped.steps == 1000 and gym.make(ENV_ID).unwrapped.steps == 100_000
    obs, info = env.reset()
    assert obs.tolist() == [0.0, 0.07 / 0.52, 0.0]
    assert info["state"] == [0.0, 0.0, 0.07, 0.0, 0.0, 0.0]
    with pytest.raises(DoublePoleError):
        env.reset(options={"theta0": 1})
    with pytest.raises(DoublePoleError):
        eantlang.envs.dpole.DoublePoleEnv(render_mode="human")


def test_render():
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset()
    frame = env.render()
    assert frame.shape == (200, 360, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 3
    upright = render_frame([0, 0, 0, 0, 0, 0])
    leaning = render_frame([0, 0, 0.5, 0, -0.5, 0])
    assert not np.array_equal(upright, leaning)
