"""The Gymnasium environment eantlang/Crawler-v0."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import eantlang
from eantlang.envs import ENV_ID, CrawlerEnv, render_frame
from eantlang.evaluation import Network
from eantlang.tasks.crawler import CrawlerError, CrawlerParams, run_trial

HANDMADE = eantlang.load("examples/crawler_handmade.eant")[0]


def test_passes_the_gymnasium_checker_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(ENV_ID).unwrapped)
        check_env(gym.make(ENV_ID, render_mode="rgb_array").unwrapped)
        check_env(gym.make(ENV_ID, delta_max=3.0, steps=20, theta0=(60, 0)).unwrapped)


def test_registered_with_the_time_limit():
    env = gym.make(ENV_ID)
    assert env.spec.max_episode_steps == 50
    env.reset(seed=0)
    steps = 0
    while True:
        steps += 1
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert not terminated
        if truncated:
            break
    assert steps == 50


def test_spaces():
    env = CrawlerEnv()
    assert env.observation_space.shape == (3,) and env.observation_space.dtype == np.float64
    assert np.all(env.observation_space.low == 0) and np.all(env.observation_space.high == 1)
    assert env.action_space.shape == (2,)
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)


@pytest.mark.parametrize("kwargs", [{}, {"delta_max": 6.0, "steps": 17, "theta0": (88, 20)}])
def test_an_episode_is_a_trial(kwargs):
    params = CrawlerParams(**kwargs)
    env = CrawlerEnv(**kwargs)
    net = Network(HANDMADE)
    obs, info = env.reset(seed=42)
    assert (info["theta1"], info["theta2"], info["x0"]) == (*params.theta0, 0.0)
    rewards, x0 = [], [0.0]
    truncated = False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(net.step(obs[None, :])[0])
        assert env.observation_space.contains(obs) and not terminated
        rewards.append(reward)
        x0.append(info["x0"])
    trial = run_trial(HANDMADE, params)
    assert len(rewards) == params.steps
    assert np.mean(rewards) == pytest.approx(trial.fitness, abs=1e-12)
    np.testing.assert_array_equal(x0, trial.x0)


def test_params_object_and_keywords():
    env = CrawlerEnv(params=CrawlerParams(steps=5), delta_max=2.0)
    assert env.params == CrawlerParams(steps=5, delta_max=2.0)
    with pytest.raises(CrawlerError, match="steps=0"):
        CrawlerEnv(steps=0)
    with pytest.raises(TypeError):
        CrawlerEnv(speed=3)


def test_reset_seed_and_options():
    env = CrawlerEnv()
    a, _ = env.reset(seed=1)
    b, _ = env.reset(seed=1)
    np.testing.assert_array_equal(a, b)
    assert env.np_random is not None
    obs, info = env.reset(options={"theta0": (90, 10)})
    assert (info["theta1"], info["theta2"], info["touch"]) == (90.0, 10.0, 1)
    assert obs[2] == 1.0
    obs, info = env.reset()  # the option held for one episode only
    assert (info["theta1"], info["theta2"]) == (75.0, 50.0)
    with pytest.raises(CrawlerError, match="theta0"):
        env.reset(options={"theta0": (10, 10)})
    with pytest.raises(CrawlerError, match="unknown options"):
        env.reset(options={"speed": 1})


def test_rendered_frame():
    env = CrawlerEnv(render_mode="rgb_array")
    env.reset()
    frame = env.render()
    assert frame.shape == (200, 360, 3) and frame.dtype == np.uint8
    colours = np.unique(frame.reshape(-1, 3), axis=0)
    assert len(colours) >= 6  # sky, ground, marks, body, edges, arm, tip
    assert CrawlerEnv().render() is None
    with pytest.raises(CrawlerError, match="render_mode"):
        CrawlerEnv(render_mode="human")


def test_frame_shows_touch_and_motion():
    red = np.array([220, 40, 40])

    def reds(img):
        return int(np.all(img == red, axis=-1).sum())

    touching = render_frame(87, 4, 0.0, 18.0)
    free = render_frame(77, -6, 0.0, 18.0)
    assert reds(touching) > 0 and reds(free) == 0
    # The view follows the body, the ground marks do not: a moved robot shifts the marks.
    here, there = render_frame(77, -6, 0.0, 18.0), render_frame(77, -6, 4.0, 18.0)
    assert not np.array_equal(here[170:], there[170:])
    np.testing.assert_array_equal(here[:170], there[:170])
