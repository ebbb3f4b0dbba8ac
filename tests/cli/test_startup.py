"""Start-up: each subcommand imports what it uses, when it runs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from eantlang import cli

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("numpy", "networkx", "numba", "matplotlib", "graphviz", "cma", "gymnasium")

# Run a command in a fresh interpreter, then name the heavy modules it imported.
PROBE = """
import sys
from eantlang.cli import main
main({argv!r})
print("HEAVY:" + " ".join(m for m in {heavy!r} if m in sys.modules))
"""


def _heavy(argv: list[str]) -> list[str]:
    result = subprocess.run(
        [sys.executable, "-c", PROBE.format(argv=argv, heavy=HEAVY)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    last = result.stdout.splitlines()[-1]
    assert last.startswith("HEAVY:"), result.stdout + result.stderr
    return last[len("HEAVY:") :].split()


@pytest.mark.parametrize(
    ("argv", "allowed"),
    [
        (["--help"], ()),
        (["check", "examples/fig5.eant"], ()),
        (["fmt", "examples/fig5.eant"], ()),
        (["eval", "examples/fig5.eant", "--inputs", "[[1, 1]]", "--backend", "numpy"], ("numpy",)),
    ],
)
def test_commands_import_only_what_they_use(argv, allowed):
    assert [m for m in _heavy(argv) if m not in allowed] == []


def test_the_table_of_commands_matches_the_modules():
    full = cli.build_parser()
    sub = next(a for a in full._actions if a.dest == "command")
    helps = {c.dest: c.help for c in sub._choices_actions}
    for name, text in cli.COMMANDS.items():
        assert helps[name] == text, name
    lazy = cli.build_parser(["check", "x.eant"])
    lazy_sub = next(a for a in lazy._actions if a.dest == "command")
    assert list(lazy_sub.choices) == list(sub.choices)
