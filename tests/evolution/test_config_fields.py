"""The configuration's groups and their declared checks: every field rejects a bad value with
one line naming it; the flat keywords, attributes and files of a configuration stay flat."""

from __future__ import annotations

import dataclasses
import json
import math
import pickle
import re

import pytest

from eantlang.evolution import checks
from eantlang.evolution.config import (
    FIELDS,
    PRESETS,
    TASK_FIELDS,
    ConfigError,
    EvolutionConfig,
    Exploitation,
    Exploration,
    Restarts,
    Stopping,
)
from eantlang.evolution.strategies import REGISTRY
from eantlang.evolution.strategies.cmaes import CMAESParameters
from eantlang.evolution.strategies.es import ESParameters


def _bad_values(check) -> list:
    """Values the check must refuse."""
    if isinstance(check, checks.Int):
        return [check.low - 1, 2.5, True, "3"]
    if isinstance(check, checks.Number):
        bad = [check.low - 1 if not check.low_open else check.low, math.nan, math.inf, "1", True]
        return bad + ([check.high * 10] if check.high is not None else [])
    if isinstance(check, checks.Probability):
        return [-0.1, 1.5, math.nan, "0.5", True]
    if isinstance(check, checks.Flag):
        return [1, 0, "true"]
    if isinstance(check, checks.OneOf):
        return ["no-such-choice", 3]
    return [{"no-such-operation": 1.0}, {"add-subnetwork": -1.0}, "weights", [("a", 1), ("a", 2)]]


CASES = [
    pytest.param(name, value, id=f"{name}={value!r}")
    for name, (_, f) in FIELDS.items()
    for value in _bad_values(f.metadata["check"])
]


@pytest.mark.parametrize(("name", "value"), CASES)
def test_every_field_rejects_a_bad_value_in_one_line_naming_it(name, value):
    with pytest.raises(ConfigError) as info:
        EvolutionConfig(**{name: value})
    message = str(info.value)
    assert message.startswith("EvolutionConfig: ") and "\n" not in message
    assert re.search(rf"\b{name}[=:]", message), message


def test_every_field_declares_its_check_and_takes_its_default():
    for name, (_, f) in FIELDS.items():
        assert callable(f.metadata["check"]), name
        # None only where it is the default: "the task or the strategy decides".
        if f.default is not None:
            with pytest.raises(ConfigError, match=name):
                EvolutionConfig(**{name: None})
    assert EvolutionConfig() == EvolutionConfig(**{n: f.default for n, (_, f) in FIELDS.items()})


def test_the_groups_are_the_concerns_and_the_strategies():
    config = EvolutionConfig(budget=2000, lam=10, p_m=0.2, stagnation_trials=50, cmaes_runs=2)
    assert config.stopping == Stopping(budget=2000)
    assert config.exploitation == Exploitation()
    assert config.exploration == Exploration(p_m=0.2)
    assert config.restarts == Restarts(stagnation_trials=50)
    assert config.parameters("es") == ESParameters(lam=10)
    assert config.parameters("cmaes") == CMAESParameters(cmaes_runs=2)
    assert [type(p) for p in config.strategies] == [c.parameters for c in REGISTRY.values()]
    # Every field belongs to one group, and the groups' fields are all the fields.
    groups = [Stopping, Exploitation, Exploration, Restarts, ESParameters, CMAESParameters]
    names = [f.name for g in groups for f in dataclasses.fields(g)]
    assert sorted(names) == sorted(FIELDS) and len(set(names)) == len(names)


def test_the_flat_keywords_and_attributes_work():
    config = EvolutionConfig(budget=2000, lam=10)
    assert (config.budget, config.lam, config.mu, config.strategy) == (2000, 10, 2, None)
    assert config.replace(lam=12).lam == 12 and config.lam == 10
    assert config.replace(budget=3000).stopping.budget == 3000
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.lam = 3  # type: ignore[misc]
    with pytest.raises(TypeError, match="lamda"):
        EvolutionConfig(lamda=3)
    assert pickle.loads(pickle.dumps(config)) == config
    assert hash(config) == hash(EvolutionConfig(lam=10, budget=2000))
    assert "lam=10" in repr(config)
    # Across groups: a generation's sizes within the budget; mu <= lam within the ES'.
    with pytest.raises(ConfigError, match="lam <= 1,000 but got lam=1001"):
        EvolutionConfig(budget=1000, lam=1001)
    with pytest.raises(ConfigError, match="cmaes_popsize <= 100 "):
        EvolutionConfig(budget=20, cmaes_popsize=101)
    with pytest.raises(ConfigError, match="mu <= lam"):
        EvolutionConfig(mu=7)
    with pytest.raises(ConfigError, match="cmaes_carry"):
        EvolutionConfig(cmaes_carry=True, cmaes_runs=2)


def test_the_files_keep_their_flat_shape_and_keep_going_only_when_true():
    data = EvolutionConfig().to_dict()
    assert list(data) == [n for n in FIELDS if n != "keep_going"]
    assert EvolutionConfig.from_dict(data) == EvolutionConfig()
    going = EvolutionConfig(keep_going=True)
    assert going.to_dict()["keep_going"] is True and going.keep_going is True
    assert EvolutionConfig.from_dict(json.loads(json.dumps(going.to_dict()))) == going
    thesis = EvolutionConfig.preset("thesis")
    assert EvolutionConfig.from_dict(thesis.to_dict()) == thesis
    assert set(PRESETS["thesis"]) <= set(FIELDS)
    assert set(TASK_FIELDS) == {
        "strategy", "cmaes_carry", "cmaes_popsize", "cmaes_sigma0", "initial_structures",
        "exploitation_generations", "p_m", "force_mutation", "max_structures",
        "operation_weights", "stagnation_trials", "stagnation_growth",
    }  # fmt: skip
