"""Packaging basics: ``python -m eantlang``, ``py.typed``, the LICENSE,
one version, a CHANGELOG, and the README's genome sample in canonical form."""

import re
import subprocess
import sys
import tomllib
from importlib.metadata import version
from pathlib import Path

import eantlang
from eantlang.language.fmt import format_text

ROOT = Path(__file__).resolve().parents[2]


def test_python_dash_m_eantlang_is_eant():
    r = subprocess.run(
        [sys.executable, "-m", "eantlang", "--version"], capture_output=True, text=True
    )
    assert r.returncode == 0 and r.stdout == f"eant {eantlang.__version__}\n"


def test_one_version_from_pyproject():
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert eantlang.__version__ == version("eantlang") == declared
    # Typed in no other file of the package.
    for path in (ROOT / "eantlang").rglob("*.py"):
        assert f'"{declared}"' not in path.read_text(encoding="utf-8"), path


def test_py_typed_license_changelog():
    assert (ROOT / "eantlang" / "py.typed").exists()
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "py.typed" in meta["tool"]["setuptools"]["package-data"]["eantlang"]
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    assert meta["project"]["license"] == {"text": "MIT"}
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert "## [Unreleased]" in changelog and f"## [{version('eantlang')}]" in changelog


def test_readme_sample_is_canonical():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    (sample,) = re.findall(r"<!-- canonical-sample -->\n```\n(.*?)```", readme, re.S)
    assert format_text(sample) == sample
    # It is figure 5 of the shipped examples, genes and all.
    assert eantlang.loads(sample) == eantlang.load(ROOT / "examples" / "fig5.eant")
