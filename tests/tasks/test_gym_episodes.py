"""Honest Gymnasium tasks: a trial is K seeded episodes, each one
interaction, its fitness their mean; "solved" needs the champion's mean over 100 fresh
episodes (seeds disjoint from training); eantlang's environment reachable by id."""

import importlib.metadata
import json
import subprocess
import sys

import numpy as np
import pytest

from eantlang.cli import main
from eantlang.evolution import EvolutionConfig, evolve
from eantlang.language.parser import parse
from eantlang.model import Genome
from eantlang.tasks.gym import DEFAULT_EPISODES, TEST_ENTROPY, TEST_EPISODES, GymTask
from eantlang.tasks.xor import XorTask

# Push the cart toward the side the pole leans to (o2 angle, o3 angular velocity).
BALANCER = parse(
    "genome b {\n  inputs o0 o1 o2 o3\n  outputs 2\n  N0/1=1 Io3=-1\n  N1/1=1 Io3=1\n}\n"
)


def test_a_trial_is_the_mean_of_k_seeded_episodes():
    one = GymTask("CartPole-v1", episodes=1)
    five = GymTask("CartPole-v1")
    assert five.episodes == DEFAULT_EPISODES == 5
    assert five.options == {"episodes": 5, "vector": "sync"}
    w = np.asarray(BALANCER.weights)[None, :] * np.array([[1.0], [0.3]])
    ev = five.evaluate(BALANCER, w, seed=3)
    seeds = np.random.SeedSequence(3).generate_state(10, dtype=np.uint32) & ~np.uint32(1)
    each = one.returns(BALANCER, np.repeat(w, 5, axis=0), seeds)
    assert np.allclose(ev.fitness, each.reshape(2, 5).mean(axis=1))
    assert ev.fitness.shape == (2,) and ev.solved.dtype == bool


def test_the_test_uses_fresh_seeds_and_reports_mean_and_count():
    task = GymTask("CartPole-v1")
    report = task.test(BALANCER, seed=0, episodes=20)
    assert set(report) == {"test_mean", "test_min", "test_episodes", "passed"}
    assert report["test_episodes"] == 20 and report["test_min"] <= report["test_mean"]
    assert report["passed"] == (report["test_mean"] >= task.target)
    assert TEST_EPISODES == 100
    # Training seeds are even, test seeds odd: never the same start.
    train = np.random.SeedSequence(0).generate_state(50, dtype=np.uint32) & ~np.uint32(1)
    test = np.random.SeedSequence(TEST_ENTROPY).generate_state(100, dtype=np.uint32) | 1
    assert not set(train.tolist()) & set(test.tolist())
    # The test is a function of the network alone: the same for any run seed.
    assert GymTask("CartPole-v1").test(BALANCER, seed=5, episodes=20) == report


class _FailsTest(XorTask):
    """XOR whose champion never passes the held-out test."""

    def test(self, genome: Genome, seed: int) -> dict:
        return {"test_mean": 0.0, "test_episodes": 3, "passed": False}


class _ThreeEpisodes(XorTask):
    episodes = 3


def test_solved_requires_the_held_out_test():
    plain = evolve(XorTask(), EvolutionConfig(budget=3000), seed=1)
    failed = evolve(_FailsTest(), EvolutionConfig(budget=3000), seed=1)
    assert plain.solved and not failed.solved
    assert failed.interactions == plain.interactions  # the training run is the same
    assert failed.summary()["test_mean"] == 0.0 and failed.summary()["test_episodes"] == 3
    assert "test_mean" not in plain.summary()


def test_every_episode_is_an_interaction():
    r = evolve(_ThreeEpisodes(), EvolutionConfig(budget=100), seed=2)
    assert r.interactions % 3 == 0 and r.interactions <= 100
    assert all(h.interactions % 3 == 0 for h in r.history)


def test_eant_evolve_gym_records_the_test(tmp_path, capsys):
    out = tmp_path / "cp"
    args = ["evolve", "gym:CartPole-v1", "--episodes", "2", "--budget", "40", "--quiet"]
    assert main([*args, "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    line = capsys.readouterr().out
    assert f"test mean {summary['test_mean']:.6g} over 100 fresh episodes" in line
    assert summary["test_episodes"] == 100 and isinstance(summary["test_mean"], float)
    assert summary["interactions"] % 2 == 0
    assert summary["solved"] == (summary["solved"] and summary["test_mean"] >= 475)
    settings = json.loads((out / "settings.json").read_text())
    assert settings["task_options"] == {"episodes": 2, "vector": "sync"}
    assert main(["evolve", "gym:CartPole-v1", "--budget", "3", "--dump-config"]) == 2
    assert "less than one trial of 5 episodes" in capsys.readouterr().err


def test_eantlang_environment_by_id(tmp_path, capsys):
    out = tmp_path / "c"
    args = ["evolve", "gym:eantlang/Crawler-v0", "--episodes", "1", "--budget", "30"]
    assert main([*args, "--out", str(out), "--quiet"]) == 0
    points = importlib.metadata.entry_points(group="gymnasium.envs")
    assert any(p.value == "eantlang.envs:register_envs" for p in points)


def test_plugin_registers_without_importing_eantlang():
    import gymnasium

    if int(gymnasium.__version__.split(".")[0]) >= 1:
        pytest.skip("Gymnasium >= 1.0 loads no plugin entry points")
    code = "import gymnasium, sys; gymnasium.make('eantlang/Crawler-v0'); print('ok')"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


def test_own_environments_are_registered_by_name():
    """The tasks register eantlang's environments by entry-point name: the environment
    modules are imported by ``gym.make``, not by the registration."""
    code = (
        "import sys, gymnasium\n"
        "from eantlang.tasks.gym import OWN_ENVS, register_own\n"
        "register_own(); register_own()\n"
        "print(any(m in sys.modules for m in ('eantlang.envs', 'eantlang.envs.dpole')))\n"
        "print(gymnasium.spec('eantlang/Crawler-v0').max_episode_steps)\n"
        "envs = [gymnasium.make(i) for i in OWN_ENVS]\n"
        "print(sorted(type(e.unwrapped).__name__ for e in envs))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split("\n")[:3] == ["False", "50", "['CrawlerEnv', 'DoublePoleEnv']"]
