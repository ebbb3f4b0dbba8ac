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
import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "eantlang"
PAGE = ROOT / "docs" / "architecture.md"

def layers() -> dict[str, float]:
    """Module prefix -> layer number (4.1: a sub-layer of layer 4), from the table of
    docs/architecture.md."""
    text = PAGE.read_text(encoding="utf-8")
    table = text.split("<!-- layers -->", 1)[1].split("<!-- /layers -->", 1)[0]
    out: dict[str, float] = {}
    for row in table.splitlines():
        m = re.match(r"\|\s*(\d+(?:\.\d+)?)\s[^|]*\|(.*)\|\s*$", row)
        if m:
            for name in re.findall(r"`([\w.]+)`", m.group(2)):
                out[name] = float(m.group(1))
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


def layer_of(module: str, table: dict[str, float]) -> float | None:
    """The layer of the longest prefix of ``module`` in the table; the facade ``eantlang``
    stands for itself only."""
    prefixes = [
        p for p in table if module == p or (p != "eantlang" and module.startswith(p + "."))
    ]
    return table[max(prefixes, key=len)] if prefixes else None


def test_the_table_is_read():
    table = layers()

    def at(module: str) -> float:
        layer = layer_of(module, table)
        assert layer is not None, module
        return layer

    assert at("eantlang.model") < at("eantlang.language.parser") < at("eantlang.evaluation")
    assert at("eantlang.evaluation") < at("eantlang.tasks") < at("eantlang.evolution")
    assert at("eantlang.evolution") < at("eantlang.cli") == at("eantlang")
    assert at("eantlang.pictures.plotting") < at("eantlang.pictures.graph")


def test_the_walk_sees_imports_inside_functions():
    edges = imports()
    assert ("eantlang.tasks.xor", "eantlang.evaluation") in edges  # imported in a method
    assert ("eantlang.evaluation.network", "eantlang.evaluation.plan") in edges


def test_every_module_has_a_layer():
    table = layers()
    missing = [m for m in modules() if layer_of(m, table) is None]
    assert not missing, f"declare these modules' layer in docs/architecture.md: {missing}"


def upward_edges(edges, table: dict[str, float]) -> list[str]:
    """The edges that point to a higher layer (or into bench)."""
    upward = []
    for a, b in sorted(edges):
        if b.split(".")[0] == "bench":
            upward.append(f"{a} -> {b} (the package never imports bench)")
            continue
        la, lb = layer_of(a, table), layer_of(b, table)
        if la is not None and lb is not None and lb > la:
            upward.append(f"{a} (layer {la}) -> {b} (layer {lb})")
    return upward


def test_no_upward_edge():
    upward = upward_edges(imports(), layers())
    assert not upward, "imports against the layers:\n" + "\n".join(upward)


@pytest.mark.parametrize(
    ("importer", "imported"),
    [
        ("eantlang.tasks.xor", "eantlang.envs.dpole"),  # 4.1 -> 4.2
        ("eantlang.operators.structural", "eantlang.tasks.base"),  # 4.0 -> 4.1
        ("eantlang.pictures.graph", "eantlang.pictures.draw"),  # 4.0 -> 4.1
        ("eantlang.evolution.strategies.es", "eantlang.evolution.config"),  # 5.1 -> 5.2
        ("eantlang.evolution.config", "eantlang.evolution.exploitation"),  # 5.2 -> 5.4
        ("eantlang.evolution.exploitation", "eantlang.evolution.engine"),  # 5.4 -> 5.5
        ("eantlang.evolution.trials", "bench.evolve"),
    ],
)
def test_an_edge_against_the_sub_layers_is_caught(importer, imported):
    assert upward_edges({(importer, imported)}, layers())
    assert not upward_edges({(imported, importer)}, layers()) or imported.startswith("bench")


def test_only_the_cli_imports_the_facade():
    users = sorted(
        a
        for a, b in imports()
        if b == "eantlang" and not (a.startswith("eantlang.cli") or a == "eantlang.__main__")
    )
    assert not users, f"import the module that defines the name, not the facade: {users}"


def test_the_sub_layers_are_read():
    table = layers()

    def at(module: str) -> float:
        layer = layer_of(module, table)
        assert layer is not None, module
        return layer

    assert at("eantlang.operators") < at("eantlang.tasks") < at("eantlang.envs.dpole")
    assert at("eantlang.pictures.graph") < at("eantlang.pictures.draw") < 5
    config, strategies = at("eantlang.evolution.config"), at("eantlang.evolution.strategies")
    assert strategies < config < at("eantlang.evolution.engine") < at("eantlang.cli")


#: The modules that import a module by a computed name: the facade (its names on first
#: use) and the command line (a subcommand's module when it runs).
COMPUTED_IMPORTS = {"eantlang", "eantlang.cli"}


def _calls(tree: ast.AST, names: set[str]):
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", None)
            if name in names:
                yield node


_IMPORTERS = {"import_module", "__import__"}


def computed_imports(tree: ast.AST) -> list[int]:
    """The lines that reach an importer by a name: a call or any other use of
    ``import_module`` or ``__import__`` (``importlib.import_module(name)``, an alias taken
    by ``from importlib import import_module as load``, ``getattr(importlib,
    "import_module")``); a module imported this way is no edge of the layer walk."""
    lines = []
    for node in ast.walk(tree):
        names = (
            [node.id] if isinstance(node, ast.Name)
            else [node.attr] if isinstance(node, ast.Attribute)
            else [a.name for a in node.names] if isinstance(node, ast.ImportFrom)
            else [node.value] if isinstance(node, ast.Constant) and isinstance(node.value, str)
            else []
        )  # fmt: skip
        if _IMPORTERS.intersection(names):
            lines.append(node.lineno)
    return sorted(set(lines))


def test_computed_imports_stand_only_in_their_places():
    found = []
    for name, (path, _) in modules().items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        if name not in COMPUTED_IMPORTS:
            found += [f"{path.relative_to(ROOT)}:{line}" for line in computed_imports(tree)]
    assert not found, f"imports by a computed name outside {sorted(COMPUTED_IMPORTS)}: {found}"


def test_the_computed_imports_are_seen():
    tree = ast.parse((PACKAGE / "cli" / "__init__.py").read_text(encoding="utf-8"))
    assert computed_imports(tree)


@pytest.mark.parametrize(
    "source",
    [
        "import importlib\nmod = importlib.import_module(name)\n",
        "from importlib import import_module as load\nmod = load(name)\n",
        "mod = __import__(name)\n",
        "import builtins\nmod = builtins.__import__(name)\n",
        "import importlib\nmod = getattr(importlib, 'import_module')(name)\n",
        "import importlib as il\nf = il.import_module\n",
    ],
)
def test_a_computed_import_is_caught(source):
    assert computed_imports(ast.parse(source))


def test_a_plain_import_is_no_computed_one():
    assert not computed_imports(ast.parse("import importlib.resources\nfrom . import x\n"))


def _reads_a_task(node: ast.Call) -> bool:
    if not node.args:
        return False
    first = node.args[0]
    name = first.attr if isinstance(first, ast.Attribute) else getattr(first, "id", "")
    return name in ("task", "inner") or name.endswith("_task")


def reads_of_a_task(tree: ast.AST) -> list[int]:
    """The lines that read a task by ``getattr`` or ``hasattr``."""
    return [n.lineno for n in _calls(tree, {"getattr", "hasattr"}) if _reads_a_task(n)]


def test_evolution_reads_no_task_by_name():
    found = []
    for name, (path, _) in modules().items():
        if not name.startswith("eantlang.evolution"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        found += [f"{path.relative_to(ROOT)}:{line}" for line in reads_of_a_task(tree)]
    assert not found, f"declare the field in tasks.base.Task instead: {found}"


@pytest.mark.parametrize(
    "source",
    [
        "x = getattr(task, 'weight_scale', 2.0)\n",
        "x = hasattr(self.task, 'episodes')\n",
        "x = getattr(job.inner, 'test')\n",
        "x = getattr(the_task, 'artifacts', None)\n",
    ],
)
def test_a_read_of_a_task_by_name_is_caught(source):
    assert reads_of_a_task(ast.parse(source))


def test_no_import_cycle():
    graph = nx.DiGraph(sorted(imports()))
    cycles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert not cycles, f"import cycles: {cycles}"


def test_every_file_is_written_through_fileio():
    """A writer's ``save``/``savefig`` stands inside ``with atomic_path(...)`` (or is the
    one in ``fileio`` itself): a file eantlang writes appears whole or not at all."""
    found = []
    for name, (path, _) in modules().items():
        if name == "eantlang.fileio":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        inside: set[int] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.With) and any(
                list(_calls(item.context_expr, {"atomic_path"})) for item in node.items
            ):
                inside |= {id(n) for n in ast.walk(node)}
        for node in _calls(tree, {"save", "savefig"}):
            if id(node) not in inside and isinstance(node.func, ast.Attribute):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not found, f"write through eantlang.fileio.atomic_path: {found}"


def test_the_top_level_holds_few_modules():
    # The layers show in the layout: a module belongs to the package of its part.
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(top) <= 10, top


def test_the_strategy_names_are_the_registrys(monkeypatch):
    # The registry is the one list of the strategies' names: the configuration's check of
    # ``strategy`` reads it when it checks, and its fields are the registered strategies'.
    from eantlang.evolution.config import FIELDS, STRATEGIES, ConfigError, EvolutionConfig
    from eantlang.evolution.strategies import REGISTRY

    assert tuple(REGISTRY) == STRATEGIES
    owners = {group for group, _ in FIELDS.values()}
    assert set(REGISTRY) <= owners
    for name, cls in REGISTRY.items():
        assert EvolutionConfig().parameters(name) == cls.parameters()
    monkeypatch.setitem(REGISTRY, "mine", REGISTRY["es"])
    assert EvolutionConfig(strategy="mine").strategy == "mine"
    monkeypatch.delitem(REGISTRY, "mine")
    with pytest.raises(ConfigError, match="strategy"):
        EvolutionConfig(strategy="mine")
