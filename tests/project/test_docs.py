"""The documentation site builds with ``mkdocs build --strict`` (mkdocs.yml): every page of
the navigation exists, no link is broken, and the API reference renders every module."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

needs_mkdocs = pytest.mark.skipif(
    importlib.util.find_spec("mkdocs") is None or importlib.util.find_spec("mkdocstrings") is None,
    reason="mkdocs and mkdocstrings are not installed (pip install -e '.[docs]')",
)


@needs_mkdocs
def test_mkdocs_build_strict(tmp_path):
    site = tmp_path / "site"
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    api = (site / "api.html").read_text(encoding="utf-8")
    for module in ("eantlang.model", "eantlang.evaluation", "eantlang.tasks.crawler",
                   "eantlang.evolution.engine", "eantlang.operators.structural"):  # fmt: skip
        assert f'id="{module}"' in api, module
    assert "evolve" in api and "CrawlerParams" in api
    # The hook turns Sphinx roles into code (linked where the target is on the page).
    assert ":func:<code>" not in api and ":class:<code>" not in api
    assert '<a href="#eantlang.model"><code>eantlang.model</code></a>' in api
    for page in ("index", "tutorial", "results", "language", "cli", "evolution"):
        assert (site / f"{page}.html").is_file(), page
    # Genome blocks are coloured by eantlang's Pygments lexer (docs/mkdocs_highlight.py).
    language = (site / "language.html").read_text(encoding="utf-8")
    assert '<span class="nf">N0</span>' in language and (site / "css" / "pygments.css").is_file()


def test_every_nav_page_exists():
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    pages = [line.split(":", 1)[1].strip() for line in text.splitlines()
             if line.startswith("  - ") and line.rstrip().endswith(".md")]  # fmt: skip
    assert "index.md" in pages and "api.md" in pages and "results.md" in pages
    missing = [p for p in pages if not (ROOT / "docs" / p).is_file()]
    assert missing == []
