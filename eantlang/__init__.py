"""eantlang: neuroevolution by EANT (Evolutionary Acquisition of Neural Topologies).

A small facade over single-purpose modules: the genome language (:mod:`eantlang.model`,
:mod:`eantlang.language.parser`, :mod:`eantlang.language.printer`,
:mod:`eantlang.language.validate`), and, built on it, the evaluation
(:mod:`eantlang.evaluation`), the drawings, the genetic operators, the tasks and the
evolution engine (the layers: ``docs/architecture.md``).  Nothing inside the
package imports this facade but the command line.  See the seed paper: Y. Kassahun and
G. Sommer, "Evolutionary Reinforcement Learning for Simulated Locomotion of a Robot with a
Two-link Arm".
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .errors import (
    EantError,
    FileError,
    GenomeSyntaxError,
    GenomeValidationError,
    InputError,
    PrintError,
    Problem,
    SelectionError,
    WeightsError,
)
from .language.parser import load, loads, parse, select
from .language.printer import dumps
from .language.validate import problems, validate
from .model import (
    ACTIVATIONS,
    Bias,
    ForwardJumper,
    Gene,
    Genome,
    Input,
    Neuron,
    RecurrentJumper,
    SourceMap,
    Structure,
)
from .model import install_hook as _install_hook


def _repr_svg(genome: Genome) -> str | None:
    try:
        from .pictures.draw import repr_svg
    except ImportError:  # pragma: no cover - graphviz (the Python package) missing
        return None
    return repr_svg(genome)


# The model imports nothing above it; the notebook drawing of a genome is installed here
# (the printer and the validator install str(genome) and Genome.is_valid themselves).
_install_hook("svg", _repr_svg)

if TYPE_CHECKING:  # the lazy names, for type checkers and editors
    from .evaluation import Network, evaluate_reference
    from .evolution import EANT, STOP, CheckpointError, EvolutionConfig, Result, evolve, resume
    from .export import ExportError, export_genome, to_c, to_onnx, to_python
    from .operators import (
        IdSource,
        LineageError,
        OperatorError,
        StructureError,
        crossover,
        mutate_structure,
    )
    from .pictures.graph import GraphError, from_networkx, to_networkx, to_tree
    from .tasks.registry import make_task

# The rest of the facade is imported on first use (PEP 562), so that `import eantlang` and
# the language commands (`eant check`, `eant fmt`) do not pay for numpy, networkx and
# matplotlib.
_LAZY = {
    "EANT": "evolution",
    "STOP": "evolution",
    "CheckpointError": "evolution",
    "EvolutionConfig": "evolution",
    "Result": "evolution",
    "evolve": "evolution",
    "resume": "evolution",
    "Network": "evaluation",
    "evaluate_reference": "evaluation",
    "GraphError": "pictures.graph",
    "from_networkx": "pictures.graph",
    "to_networkx": "pictures.graph",
    "to_tree": "pictures.graph",
    "IdSource": "operators",
    "LineageError": "operators",
    "OperatorError": "operators",
    "StructureError": "operators",
    "crossover": "operators",
    "mutate_structure": "operators",
    "make_task": "tasks.registry",
    "ExportError": "export",
    "export_genome": "export",
    "to_c": "export",
    "to_onnx": "export",
    "to_python": "export",
}


def __getattr__(name: str) -> object:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'eantlang' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


from ._version import __version__  # noqa: E402  (the one source: pyproject.toml)

__all__ = [
    "ACTIVATIONS",
    "EANT",
    "STOP",
    "Bias",
    "CheckpointError",
    "EantError",
    "EvolutionConfig",
    "ExportError",
    "FileError",
    "ForwardJumper",
    "Gene",
    "Genome",
    "GenomeSyntaxError",
    "GenomeValidationError",
    "GraphError",
    "IdSource",
    "Input",
    "InputError",
    "LineageError",
    "Network",
    "Neuron",
    "OperatorError",
    "PrintError",
    "Problem",
    "RecurrentJumper",
    "Result",
    "SelectionError",
    "SourceMap",
    "Structure",
    "StructureError",
    "WeightsError",
    "__version__",
    "crossover",
    "dumps",
    "evaluate_reference",
    "evolve",
    "export_genome",
    "from_networkx",
    "load",
    "loads",
    "make_task",
    "mutate_structure",
    "parse",
    "problems",
    "resume",
    "select",
    "to_c",
    "to_networkx",
    "to_onnx",
    "to_python",
    "to_tree",
    "validate",
]
