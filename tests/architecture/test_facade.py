"""The facade's three name lists stay equal: the lazy imports that type checkers see
(``if TYPE_CHECKING:``), the ``_LAZY`` table that ``__getattr__`` serves, and ``__all__``."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import eantlang

FACADE = Path(eantlang.__file__)


def _imports(body: list[ast.stmt]) -> dict[str, str]:
    """name -> module (relative, without the dot) of the ``from .x import ...`` in body."""
    names: dict[str, str] = {}
    for node in body:
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
            for alias in node.names:
                name = alias.asname or alias.name
                if not name.startswith("_"):
                    names[name] = node.module
    return names


def _tree() -> ast.Module:
    return ast.parse(FACADE.read_text(encoding="utf-8"))


def test_type_checking_imports_are_the_lazy_table():
    (block,) = [
        n for n in _tree().body if isinstance(n, ast.If) and ast.unparse(n.test) == "TYPE_CHECKING"
    ]
    assert _imports(block.body) == eantlang._LAZY


def test_all_is_the_eager_and_the_lazy_names():
    eager = _imports(_tree().body)
    assert set(eager).isdisjoint(eantlang._LAZY)
    assert sorted(eantlang.__all__) == sorted({*eager, *eantlang._LAZY, "__version__"})
    assert len(set(eantlang.__all__)) == len(eantlang.__all__)


def test_every_lazy_name_resolves_to_its_module():
    for name, module in eantlang._LAZY.items():
        value = getattr(eantlang, name)
        assert value is getattr(importlib.import_module(f"eantlang.{module}"), name), name
    assert set(eantlang._LAZY) <= set(dir(eantlang))


def test_import_eantlang_stays_light():
    code = "import sys, eantlang; print(sorted({'numpy', 'networkx', 'cma'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
