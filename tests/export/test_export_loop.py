"""Deployed controllers close the loop: an exported crawler champion, driven step by step
by the crawler's physics, gives ``eant crawl``'s fitness exactly; exported double-pole
champions, driven by the double-pole simulator, balance 100,000 actions along the very
trajectory that ``eant trial`` records.  Both the Python module (imported as a user would)
and the C code (a shared library called through ctypes) are driven."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from export_harness import CC, load_c_library

import eantlang
from eantlang.cli import main
from eantlang.export import export
from eantlang.tasks.crawler import DEFAULT_PARAMS, INPUTS, run_policy
from eantlang.tasks.dpole import physics
from eantlang.tasks.dpole.spec import input_columns, output_is_sigmoid
from eantlang.tasks.dpole.trial import run_trial

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
CRAWLER = HERE / "crawler_champion.eant"

needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc)")


def python_controller(genome, tmp_path: Path):
    """The Python export of ``genome`` imported from its file: ``(reset, step)``."""
    path = tmp_path / "deployed.py"
    export(genome, "python", path)
    spec = importlib.util.spec_from_file_location("deployed", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    assert genome.inputs == module.INPUTS
    controller = module.Controller()
    return controller.reset, controller.step


def crawl(step, genome) -> float:
    """One crawler trial of the defaults driven by ``step`` (inputs in the genome's order)."""
    columns = [INPUTS.index(name) for name in genome.inputs]

    def policy(obs: np.ndarray) -> np.ndarray:
        return np.array([step(obs[0, columns].tolist())])

    return float(run_policy(policy, DEFAULT_PARAMS, batch=1).fitness[0])


def eant_crawl(capsys) -> float:
    assert main(["crawl", str(CRAWLER)]) == 0
    return float(capsys.readouterr().out)


def test_crawler_champion_in_python_gives_eant_crawls_fitness(tmp_path, capsys):
    (genome,) = eantlang.load(CRAWLER)
    _, step = python_controller(genome, tmp_path)
    expected = eant_crawl(capsys)
    assert expected > 2.0
    assert crawl(step, genome) == expected


@needs_cc
def test_crawler_champion_in_c_gives_eant_crawls_fitness(tmp_path, capsys):
    (genome,) = eantlang.load(CRAWLER)
    _, step = load_c_library(genome, tmp_path)
    assert crawl(step, genome) == eant_crawl(capsys)


def balance(step, genome, velocities: bool, actions: int) -> np.ndarray:
    """The double pole from s0 driven by ``step`` for up to ``actions`` actions (stopping
    at the first failure): the states, the start first, as ``eant trial`` records them."""
    columns = input_columns(genome, velocities).tolist()
    sigmoid = output_is_sigmoid(genome)
    s = np.array(physics.START)
    obs = np.empty(6 if velocities else 3)
    states = np.empty((actions + 1, 6))
    states[0] = s
    observe, advance, force, failed = (
        physics.observe,
        physics.advance,
        physics.force,
        physics.failed,
    )
    for t in range(1, actions + 1):
        observe(s, velocities, obs)
        (y,) = step([obs[c] for c in columns])
        advance(s, force(y, sigmoid))
        states[t] = s
        if failed(s):
            return states[: t + 1]
    return states


CHAMPIONS = [
    pytest.param("examples/dpole_nv_champion.eant", False, id="dpole-nv"),
    pytest.param("examples/dpole_linear.eant", True, id="dpole"),
]


@needs_cc
@pytest.mark.parametrize(("file", "velocities"), CHAMPIONS)
def test_double_pole_champion_in_c_balances_100000_actions(tmp_path, file, velocities):
    (genome,) = eantlang.load(ROOT / file)
    _, step = load_c_library(genome, tmp_path)
    states = balance(step, genome, velocities, 100_000)
    assert len(states) == 100_001 and not physics.failed(states[-1])
    recorded = run_trial(genome, velocities=velocities, steps=100_000).states
    assert np.array_equal(states, recorded)  # the same trajectory, bit for bit


@pytest.mark.parametrize(("file", "velocities"), CHAMPIONS)
def test_double_pole_champion_in_python_balances_100000_actions(tmp_path, file, velocities):
    (genome,) = eantlang.load(ROOT / file)
    _, step = python_controller(genome, tmp_path)
    states = balance(step, genome, velocities, 100_000)  # about half a second
    assert len(states) == 100_001 and not physics.failed(states[-1])
    assert np.array_equal(states, run_trial(genome, velocities=velocities, steps=100_000).states)
