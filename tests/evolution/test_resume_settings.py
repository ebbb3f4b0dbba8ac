"""A resumed run keeps every recorded setting: the task's options (its backend among them)."""

from __future__ import annotations

import pytest

from eantlang.evolution import CheckpointError, EvolutionConfig, evolve, resume
from eantlang.tasks.registry import explicit_options, make_task


class _Stop(Exception):
    pass


def _stop_after(k):
    def callback(record):
        if record.generation == k:
            raise _Stop

    return callback


def _files(d):
    return {p.name: p.read_bytes() for p in sorted(d.iterdir())}


def _cut(out, task, config, seed, after=1):
    """A run stopped after the checkpoint of generation ``after``."""
    with pytest.raises(_Stop):
        evolve(task, config, seed=seed, out=out, callback=_stop_after(after))
    return out


# -- the task's options ------------------------------------------------------------------------


def test_explicit_options_fill_in_the_defaults():
    assert explicit_options("crawler", {"target": 0.8}) == {
        "delta_max": 10.0,
        "steps": 50,
        "theta0": [75.0, 50.0],
        "target": 0.8,
        "backend": "compiled",
    }
    assert explicit_options("crawler", make_task("crawler", steps=10, backend="numpy").options)[
        "backend"
    ] == ("numpy")
    assert explicit_options("dpole-nv", {}) == {"backend": "compiled"}
    assert explicit_options("xor", {}) == {}
    assert explicit_options("gym:CartPole-v1", {"episodes": 5}) == {"episodes": 5}


def test_the_crawler_records_its_backend_when_it_is_not_the_default():
    assert "backend" not in make_task("crawler").options
    numpy = make_task("crawler", backend="numpy")
    assert numpy.backend == "numpy" and numpy.options["backend"] == "numpy"
    assert make_task("crawler", **numpy.options).backend == "numpy"


def test_a_task_with_other_options_is_refused_naming_the_option(tmp_path):
    """A crawler run resumed with a task of other options would report what no run under
    the recorded settings can reach (fitness 9.87 over 10 steps of 40 degrees)."""
    d = _cut(tmp_path / "r", make_task("crawler"), EvolutionConfig(budget=300), seed=3)
    other = make_task("crawler", steps=10, delta_max=40)
    with pytest.raises(CheckpointError) as info:
        resume(d, task=other)
    message = str(info.value)
    assert "delta_max=40.0" in message and "delta_max=10.0" in message
    assert "given" in message and "recorded" in message and len(message.splitlines()) == 1
    with pytest.raises(CheckpointError, match=r"steps=10 but the run recorded steps=50"):
        resume(d, task=make_task("crawler", steps=10))
    with pytest.raises(CheckpointError, match=r"target=0.9 but the run recorded target=0.8"):
        resume(d, task=make_task("crawler", target=0.9))
    # The recorded options, spelt out or not, are accepted.
    assert resume(d, task=make_task("crawler", steps=50, delta_max=10)).interactions <= 300


def test_a_task_on_another_backend_is_refused(tmp_path):
    d = _cut(tmp_path / "r", make_task("dpole-nv", backend="numpy"), EvolutionConfig(budget=200), 2)
    with pytest.raises(CheckpointError, match=r"backend='compiled' but the run recorded "):
        resume(d, task=make_task("dpole-nv"))
    whole = tmp_path / "whole"
    evolve(make_task("dpole-nv", backend="numpy"), EvolutionConfig(budget=200), seed=2, out=whole)
    resume(d)  # rebuilt from settings.json: on numpy, as recorded
    assert _files(d) == _files(whole)
