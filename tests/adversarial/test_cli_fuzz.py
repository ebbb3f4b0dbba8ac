"""A hypothesis-driven fuzz of the command line: random argument vectors over
every command, with random genome-ish and binary files, never give a traceback, never an
exit status outside 0/1/2, and never touch a file outside the run's temporary directory.

Few examples in CI (``max_examples`` below); ``pytest -m slow`` runs many more."""

import io
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eantlang.cli import main

ROOT = Path(__file__).resolve().parents[2]

GENOMES = [
    "genome a {\n  inputs x y\n  N0/2 Ix Iy\n}\n",
    "genome c {\n  inputs theta1 theta2 touch\n  outputs 2\n  N0/1 Itouch=-3\n  N1/1 B=2\n}\n",
    "N0/2=0.6 N1/2=0.8 N3/2=0.9 Ix=0.1 Iy=0.4 Iy=0.5 N2/4=0.2 JF3=0.3 Ix=0.7 Iy=0.8 JR0=0.2\n",
    "genome b {\n  inputs x\n  N0/3 Ix\n}\n",
]
COMMANDS = ["check", "fmt", "eval", "draw", "mutate", "cross", "crawl", "evolve", "nope"]
VALUES = [
    "0",
    "1",
    "-1",
    " 5 ",
    "1_000",
    "٥",
    "nan",
    "1e400",
    "abc",
    "",
    "0.5",
    "2",
    "[[1, 2]]",
    "[[1]]",
    "{}",
    "70,40",
    "x.png",
    "x",
    "a.gif",
    "out.svg",
    "-",
    "run",
    "/dev/null",
]
OPTIONS = [
    "--seed",
    "--count",
    "--op",
    "--p-m",
    "--genome",
    "--inputs",
    "--view",
    "--dot",
    "-o",
    "--write",
    "--check",
    "--steps",
    "--delta-max",
    "--theta0",
    "--json",
    "--plot",
    "--optimum",
    "--budget",
    "--strategy",
    "--out",
    "--target",
    "--episodes",
    "--quiet",
    "--from",
    "--dump-config",
    "--config",
    "--format",
    "--help",
    "--weights",
    "--force",
]
FILES = ["a.eant", "b.eant", "dir", "missing.eant", "run.toml"]

text_or_bytes = st.one_of(
    st.sampled_from(GENOMES),
    st.text(
        alphabet=st.sampled_from(list("NIBJFR0123456789/=.:- \n{}#xyainpuotsgem")), max_size=80
    ),
    st.binary(max_size=40),
)


def _argv():
    token = st.one_of(st.sampled_from(OPTIONS), st.sampled_from(VALUES), st.sampled_from(FILES))
    return st.tuples(st.sampled_from(COMMANDS), st.lists(token, max_size=6)).map(
        lambda t: [t[0], *t[1]]
    )


def _bounded(argv: list[str]) -> list[str]:
    # Keep each example quick: small budgets, few steps and mutations, no worker pools.
    out = list(argv)
    if out[0] == "evolve":
        out += ["--budget", "12", "--quiet"]
    if out[0] in ("crawl", "evolve"):
        out += ["--steps", "20"]
    return out


def _snapshot(path: Path) -> set[str]:
    return {p.name for p in path.iterdir()}


def _check(argv, a, b, stdin, capsys, monkeypatch):
    argv = _bounded(argv)
    with tempfile.TemporaryDirectory() as tmp:
        # The run's directory inside one of its own, so that a stray write beside it shows.
        work = Path(tmp) / "work"
        work.mkdir()
        outside = {ROOT: _snapshot(ROOT), ROOT / "examples": _snapshot(ROOT / "examples")}
        outside[Path(tmp)] = {"work"}
        for name, content in (("a.eant", a), ("b.eant", b)):
            path = work / name
            path.write_bytes(content if isinstance(content, bytes) else content.encode())
        (work / "dir").mkdir()
        (work / "dir" / "c.eant").write_text(GENOMES[0])
        (work / "run.toml").write_text('task = "xor"\n[evolution]\nbudget = 12\n')
        monkeypatch.chdir(work)
        monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(stdin), encoding="utf-8"))
        monkeypatch.delenv("EANT_DEBUG", raising=False)
        status = main(argv)
        _, err = capsys.readouterr()
        assert status in (0, 1, 2), (argv, status, err)
        assert "Traceback" not in err and "internal error" not in err, (argv, err)
        monkeypatch.chdir(ROOT)
        for place, before in outside.items():
            assert _snapshot(place) == before, (argv, place)


_EXAMPLE = {
    "argv": _argv(),
    "a": text_or_bytes,
    "b": text_or_bytes,
    "stdin": st.binary(max_size=40),
}


@pytest.mark.filterwarnings("ignore")
@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
@given(**_EXAMPLE)
def test_random_command_lines_end_cleanly(argv, a, b, stdin, capsys, monkeypatch):
    _check(argv, a, b, stdin, capsys, monkeypatch)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore")
@settings(max_examples=1500, deadline=None, suppress_health_check=list(HealthCheck))
@given(**_EXAMPLE)
def test_many_random_command_lines_end_cleanly(argv, a, b, stdin, capsys, monkeypatch):
    _check(argv, a, b, stdin, capsys, monkeypatch)
