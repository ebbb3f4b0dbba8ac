"""What users name keeps working whatever the layout: the facade's public names, the
environments' package (Gymnasium's ``module:id`` form), the Pygments lexer's entry point,
the ``eant`` console script and the testing tools' paths."""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys

import pytest

import eantlang

#: The facade's public names, as users have them (a name leaves only on purpose).
FACADE_NAMES = (
    "ACTIVATIONS", "Bias", "CheckpointError", "EantError", "EvolutionConfig", "FileError",
    "ForwardJumper", "Gene", "Genome", "GenomeSyntaxError", "GenomeValidationError",
    "GraphError", "IdSource", "Input", "InputError", "LineageError", "Network", "Neuron",
    "OperatorError", "PrintError", "Problem", "RecurrentJumper", "Result", "SelectionError",
    "SourceMap", "Structure", "StructureError", "WeightsError", "__version__", "crossover",
    "dumps", "evaluate_reference", "evolve", "from_networkx", "load", "loads", "make_task",
    "mutate_structure", "parse", "problems", "resume", "select", "to_networkx", "to_tree",
    "validate",
)  # fmt: skip


@pytest.mark.parametrize("name", FACADE_NAMES)
def test_the_facade_keeps_its_names(name):
    assert name in eantlang.__all__
    assert getattr(eantlang, name) is not None


def test_the_environments_by_gymnasiums_module_id_form():
    code = (
        "import gymnasium as gym\n"
        "a = gym.make('eantlang.envs:eantlang/Crawler-v0')\n"
        "b = gym.make('eantlang.envs:eantlang/DoublePole-v0')\n"
        "print(type(a.unwrapped).__name__, type(b.unwrapped).__name__)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["CrawlerEnv", "DoublePoleEnv"]
    from eantlang.envs import CrawlerEnv, DoublePoleEnv, register_envs  # noqa: F401


def _entry_point(group: str, name: str) -> importlib.metadata.EntryPoint:
    (point,) = [p for p in importlib.metadata.entry_points(group=group) if p.name == name]
    return point


def test_the_entry_points_load():
    from eantlang.cli import run
    from eantlang.language.highlight import EantLexer

    assert _entry_point("console_scripts", "eant").load() is run
    assert _entry_point("pygments.lexers", "eant").load() is EantLexer
    assert _entry_point("gymnasium.envs", "eantlang").value == "eantlang.envs:register_envs"


def test_the_testing_tools_paths():
    from eantlang.testing import check_lineage, lineage_machine  # noqa: F401
    from eantlang.testing.strategies import genome_texts, genomes  # noqa: F401


def test_the_hypothesis_extra_brings_hypothesis_alone():
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    project = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    extra = project["optional-dependencies"]["hypothesis"]
    assert [d.split(">")[0].split("=")[0] for d in extra] == ["hypothesis"]
