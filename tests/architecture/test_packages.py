"""Every package of eantlang is listed in pyproject.toml's ``packages`` (a package left out
installs from a checkout but not from the wheel), and each once."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_pyproject_lists_every_package_once():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    listed = config["tool"]["setuptools"]["packages"]
    assert len(listed) == len(set(listed))
    found = {
        ".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "eantlang").rglob("__init__.py")
    }
    assert set(listed) == found | {"eantlang.grammar"}
