"""The package's imports point one way: no cycle among its modules, no edge to a higher layer.

The layers are the table of ``docs/architecture.md`` (between ``<!-- layers -->`` markers),
read here, so the page and the test cannot disagree.  Every ``import`` and ``from ... import``
of every module counts, at module level, inside functions and under ``if TYPE_CHECKING:``.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "eantlang"
PAGE = ROOT / "docs" / "architecture.md"

def layers() -> dict[str, int]:
    """Module prefix -> layer number, from the table of docs/architecture.md."""
    text = PAGE.read_text(encoding="utf-8")
    table = text.split("<!-- layers -->", 1)[1].split("<!-- /layers -->", 1)[0]
    out: dict[str, int] = {}
    for row in table.splitlines():
        m = re.match(r"\|\s*(\d+)\s[^|]*\|(.*)\|\s*$", row)
        if m:
            for name in re.findall(r"`([\w.]+)`", m.group(2)):
                out[name] = int(m.group(1))
    return out


def modules() -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (file, is a package)."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        package = parts[-1] == "__init__"
        if package:
            parts.pop()
        out[".".join(parts)] = (path, package)
    return out


def imports() -> set[tuple[str, str]]:
    """Every (importer, imported) pair of modules of the package."""
    mods = modules()

    def known(name: str) -> str:
        while name not in mods:
            name = name.rsplit(".", 1)[0]
        return name

    edges = set()
    for name, (path, package) in mods.items():
        here = name.split(".") if package else name.split(".")[:-1]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = here[: len(here) - node.level + 1]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                # ``from pkg import sub`` imports the module pkg.sub; any other name is an
                # attribute of pkg (for the facade: a use of the facade itself).
                subs = [f"{module}.{a.name}" for a in node.names if f"{module}.{a.name}" in mods]
                targets = subs if len(subs) == len(node.names) else [module, *subs]
            for target in targets:
                if target == "eantlang" or target.startswith("eantlang."):
                    target = known(target)
                    if target != name:
                        edges.add((name, target))
                elif target == "bench" or target.startswith("bench."):
                    edges.add((name, target))
    return edges


def layer_of(module: str, table: dict[str, int]) -> int | None:
    """The layer of the longest prefix of ``module`` in the table; the facade ``eantlang``
    stands for itself only."""
    prefixes = [
        p for p in table if module == p or (p != "eantlang" and module.startswith(p + "."))
    ]
    return table[max(prefixes, key=len)] if prefixes else None


def test_the_table_is_read():
    table = layers()
    assert table["eantlang.model"] < table["eantlang.parser"] < table["eantlang.evaluation"]
    assert table["eantlang.evaluation"] < table["eantlang.tasks"] < table["eantlang.evolution"]
    assert table["eantlang.evolution"] < table["eantlang.cli"] == table["eantlang"]


def test_the_walk_sees_imports_inside_functions():
    edges = imports()
    assert ("eantlang.tasks.xor", "eantlang.evaluation") in edges  # imported in a method
    assert ("eantlang.evaluation.network", "eantlang.evaluation.plan") in edges


def test_every_module_has_a_layer():
    table = layers()
    missing = [m for m in modules() if layer_of(m, table) is None]
    assert not missing, f"declare these modules' layer in docs/architecture.md: {missing}"


def test_no_upward_edge():
    table = layers()
    upward = []
    for a, b in sorted(imports()):
        if b.split(".")[0] == "bench":
            upward.append(f"{a} -> {b} (the package never imports bench)")
            continue
        la, lb = layer_of(a, table), layer_of(b, table)
        if la is not None and lb is not None and lb > la:
            upward.append(f"{a} (layer {la}) -> {b} (layer {lb})")
    assert not upward, "imports against the layers:\n" + "\n".join(upward)


def test_nothing_below_the_cli_imports_the_facade():
    table = layers()
    users = sorted(
        a
        for a, b in imports()
        if b == "eantlang" and (layer_of(a, table) or 0) < table["eantlang.cli"]
    )
    assert not users


def test_no_import_cycle():
    graph = nx.DiGraph(sorted(imports()))
    cycles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert not cycles, f"import cycles: {cycles}"
