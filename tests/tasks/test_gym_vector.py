"""A batch's episodes side by side in gymnasium.vector, the networks by the compiled
kernel: the same returns, bit for bit, as one episode at a time; a trial solves only when
its network also passes the fresh-episode test."""

import numpy as np
import pytest

from eantlang.evaluation import Network
from eantlang.language.parser import parse
from eantlang.tasks import episodes
from eantlang.tasks.gym import GymTask

CHAMPION = """genome best {
  inputs o0 o1 o2 o3
  outputs 2
  N0/4=-0.2492707677398398 Io0=-1.5757557531114947 Io1=-0.17298671896230722
  Io2=0.1955981253605159 Io3=0.2652382836838708
  N1/4=0.6502702067321895 Io0=1.3526353230924157 Io1=2.5789930495258724
  Io2=2.098389091557441 Io3=2.706053476333047
}
"""


def _network(task: GymTask):
    """A network reading every observation component, with a tanh neuron and a recurrent
    jumper per output (so that the recurrent state must be reset with each episode)."""
    ins = " ".join(task.inputs)
    n = len(task.inputs)
    genes = " ".join(
        f"N{k}/{n + 2}=1 " + " ".join(f"I{i}=0.5" for i in task.inputs) + f" N{k + 50}/1=1 "
        f"I{task.inputs[0]}=0.5 JR{k}=0.3"
        for k in range(task.outputs)
    )
    return parse(f"genome g {{\n  inputs {ins}\n  outputs {task.outputs}\n  {genes}\n}}\n")


def _one_episode_at_a_time(task: GymTask, genome, w: np.ndarray, seed: int) -> float:
    """The plainest reference: one environment, one network of one weight row."""
    env = task._make()
    try:
        obs, _ = env.reset(seed=int(seed))
        net = Network(genome.with_weights(w))
        total, done = 0.0, False
        while not done:
            x = np.asarray(obs, dtype=np.float64).reshape(-1)
            out = np.asarray(net.step(x[[task.inputs.index(n) for n in genome.inputs]]))
            obs, r, terminated, truncated, _ = env.step(task.action(out.reshape(-1)))
            total += float(r)
            done = terminated or truncated
        return total
    finally:
        env.close()


@pytest.mark.parametrize(
    ("env_id", "steps"), [("CartPole-v1", None), ("Pendulum-v1", 60), ("MountainCar-v0", 60)]
)
def test_vector_returns_are_those_of_one_episode_at_a_time(env_id, steps, monkeypatch):
    # Fewer slots than episodes: finished slots take the waiting episodes.
    monkeypatch.setattr(episodes, "SYNC_SLOTS", 4)
    task = GymTask(env_id, max_steps=steps, episodes=2)
    genome = _network(task)
    rng = np.random.default_rng(1)
    w = rng.normal(size=(5, len(genome)))
    seeds = np.random.SeedSequence(9).generate_state(10, dtype=np.uint32) & ~np.uint32(1)
    vector = task.returns(genome, np.repeat(w, 2, axis=0), seeds)
    each = [_one_episode_at_a_time(task, genome, w[j // 2], seeds[j]) for j in range(10)]
    assert vector.tobytes() == np.array(each).tobytes()
    task.vector = "none"
    assert task.returns(genome, np.repeat(w, 2, axis=0), seeds).tobytes() == vector.tobytes()
    if env_id == "CartPole-v1":  # episodes of different lengths: the slots were refilled
        assert len(set(each)) > 1


def test_async_and_sync_give_the_same_fitness():
    sync = GymTask("CartPole-v1", episodes=3)
    other = GymTask("CartPole-v1", episodes=3, vector="async")
    genome = _network(sync)
    w = np.random.default_rng(2).normal(size=(3, len(genome)))
    a, b = sync.evaluate(genome, w, seed=4), other.evaluate(genome, w, seed=4)
    assert a.fitness.tobytes() == b.fitness.tobytes()
    assert other.options["vector"] == "async"


def test_structures_side_by_side_as_one_by_one():
    task = GymTask("Pendulum-v1", max_steps=40, episodes=2)
    one = _network(task)
    two = parse("genome h {\n  inputs o0 o1 o2\n  outputs 1\n  N0/2=1 Io1=0.4 Io2=-0.7\n}\n")
    rng = np.random.default_rng(3)
    ws = [rng.normal(size=(3, len(one))), rng.normal(size=(2, len(two)))]
    together = task.evaluate_many([one, two], ws, [11, 12])
    apart = [task.evaluate(one, ws[0], 11), task.evaluate(two, ws[1], 12)]
    for x, y in zip(together, apart, strict=True):
        assert x.fitness.tobytes() == y.fitness.tobytes()


def test_a_trial_solves_only_when_its_network_passes_the_test(monkeypatch):
    # An evolved controller (gym:CartPole-v1 seed 0) that balances every episode.
    balancer = parse(CHAMPION)
    w = np.repeat(balancer.weights[None, :], 3, axis=0)
    task = GymTask("CartPole-v1", episodes=2)
    ev = task.evaluate(balancer, w, seed=1)
    assert ev.fitness.tolist() == [500.0] * 3
    assert ev.solved.tolist() == [True, False, False]  # the first solving trial only
    assert task.tests_run == 1  # the three rows are one network: tested once
    assert task.test(balancer)["passed"] and task.tests_run == 1  # the champion's: kept
    calls = []

    def failing(genome, seed=0, episodes=100):
        calls.append(genome)
        return {"test_mean": 0.0, "test_min": 0.0, "test_episodes": episodes, "passed": False}

    monkeypatch.setattr(task, "test", failing)
    ev = task.evaluate(balancer, w, seed=1)
    assert not ev.solved.any() and len(calls) == 3  # each row reaching the target is tested


def test_no_target_no_test():
    task = GymTask("Pendulum-v1", max_steps=20, episodes=1)
    assert task.target is None
    genome = _network(task)
    ev = task.evaluate(genome, np.zeros((2, len(genome))), seed=0)
    assert not ev.solved.any() and task.tests_run == 0


def test_swimmer_runs_with_the_continuous_mapping(tmp_path):
    pytest.importorskip("mujoco")
    import json

    from eantlang.cli import main

    task = GymTask("Swimmer-v5", max_steps=30, episodes=1)
    assert task.inputs == tuple(f"o{i}" for i in range(8)) and task.outputs == 2
    a = task.actions(np.array([[0.0, 50.0], [-50.0, np.nan]]))
    assert a.dtype == np.float32 and a.tolist() == [[0.0, 1.0], [-1.0, 0.0]]
    out = tmp_path / "sw"
    args = ["evolve", "gym:Swimmer-v5", "--steps", "30", "--episodes", "1", "--budget", "12"]
    assert main([*args, "--quiet", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interactions"] == 12 and summary["test_episodes"] == 100


def test_without_mujoco_the_command_names_the_extra():
    import subprocess
    import sys

    code = (
        "import sys\n"
        "sys.modules['mujoco'] = None  # as if not installed\n"
        "from eantlang.cli import main\n"
        "sys.exit(main(['evolve', 'gym:Swimmer-v5', '--budget', '10', '--quiet']))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip().splitlines() == [
        "eant evolve: error: gym: Swimmer-v5 needs MuJoCo, which is not installed; install "
        "it with: pip install 'eantlang[mujoco]'"
    ]


def test_async_in_a_daemonic_process_says_so(monkeypatch):
    import multiprocessing

    from eantlang.tasks.gym import GymTaskError

    task = GymTask("CartPole-v1", episodes=1, vector="async")
    genome = _network(task)
    monkeypatch.setattr(multiprocessing.current_process(), "daemon", True, raising=False)
    with pytest.raises(GymTaskError, match=r"daemonic process.*use vector 'sync'"):
        task.evaluate(genome, np.zeros((1, len(genome))), seed=0)


class _NeverPasses(GymTask):
    """CartPole whose networks all fail the held-out test."""

    def test(self, genome, seed=0, episodes=100):
        return {"test_mean": 0.0, "test_min": 0.0, "test_episodes": episodes, "passed": False}


def test_a_run_whose_trials_fail_their_test_goes_on_to_its_budget():
    from eantlang.evolution import EvolutionConfig, evolve

    plain = evolve(GymTask("CartPole-v1", episodes=1), EvolutionConfig(budget=60), seed=0)
    failing = evolve(_NeverPasses("CartPole-v1", episodes=1), EvolutionConfig(budget=60), seed=0)
    assert plain.solved and plain.interactions < 60 and plain.test["test_mean"] >= 475
    assert not failing.solved and failing.interactions == 60
    assert failing.best_fitness == 500.0  # the threshold was reached, the test decided


def test_eantlangs_environments_are_registered_to_be_solved_and_sample():
    import gymnasium as gym

    from eantlang.tasks.crawler import CrawlerParams, optimal_velocity
    from eantlang.tasks.gym import register_own

    register_own()
    crawler, pole = gym.spec("eantlang/Crawler-v0"), gym.spec("eantlang/DoublePole-v0")
    assert crawler.max_episode_steps == 50 and pole.max_episode_steps == 100_000
    assert crawler.reward_threshold == 0.8 * optimal_velocity(CrawlerParams()) * 50
    assert pole.reward_threshold == 100_000.0
    assert GymTask("eantlang/DoublePole-v0").target == 100_000.0
    for velocities in (True, False):
        env = gym.make("eantlang/DoublePole-v0", velocities=velocities)
        space = env.observation_space
        space.seed(0)
        assert all(np.isfinite(space.sample()).all() for _ in range(20))
        obs, _ = env.reset(seed=0)
        done = False
        while not done:  # a constant push: every state of the episode lies in the space
            obs, _, terminated, truncated, _ = env.step(np.array([0.3]))
            assert space.contains(obs)
            done = terminated or truncated
    # A float64 action space gets float64 actions: the episode is the task's trial.
    assert GymTask("eantlang/DoublePole-v0").actions(np.zeros((1, 1))).dtype == np.float64
