"""Shared test configuration: hypothesis profiles and the fixtures several folders use.

The tests are grouped in folders by layer (``language/``, ``evaluation/``, ``graph/``,
``operators/``, ``tasks/``, ``evolution/``, ``cli/``, ``bench/``), plus ``contract/`` (the
fixed specifications in prose), ``architecture/`` (the import layers) and ``project/``
(packaging, the documentation site, the tutorial).

``dev`` (default) and ``ci`` (selected when the environment variable CI is set) run without
a deadline: timings on a shared 2-core machine are too noisy for per-example deadlines, and
speed is measured in ``bench/``, not in tests.
"""

import os
import pathlib

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "dev", deadline=None, max_examples=60, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "ci", deadline=None, max_examples=60, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture
def examples_dir() -> pathlib.Path:
    """The directory of the shipped example genomes."""
    return ROOT / "examples"


@pytest.fixture
def write_file(tmp_path):
    """Write ``text`` (str, or bytes as is) to ``tmp_path/name``; return the path as str."""

    def write(name: str, text: str | bytes) -> str:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, encoding="utf-8", newline="")
        return str(path)

    return write


# The genome of figures 2 and 5 of the seed paper, as the language contract writes it: comments,
# every optional header and a line break. examples/fig5.eant holds the same genome canonically.
FIG5 = """\
genome fig5 {
  inputs x y          # optional: the input names, in the order values are fed
  outputs 1           # optional: checked against the genome
  activation linear   # optional: default activation of its neurons (default: linear)
  N0/2=0.6 N1/2=0.8 N3/2=0.9 Ix=0.1 Iy=0.4 Iy=0.5
  N2/4=0.2 JF3=0.3 Ix=0.7 Iy=0.8 JR0=0.2
}
"""


@pytest.fixture
def fig5_text() -> str:
    """The figure-5 genome as the contract writes it (comments and every optional header)."""
    return FIG5


@pytest.fixture
def fig5_canonical() -> str:
    """The canonical text of the figure-5 genome: examples/fig5.eant without its comments."""
    text = (ROOT / "examples" / "fig5.eant").read_text(encoding="utf-8")
    return "".join(line for line in text.splitlines(keepends=True) if not line.startswith("#"))


@pytest.fixture
def fig5(fig5_text):
    """The figure-5 genome."""
    from eantlang import parse

    return parse(fig5_text)
