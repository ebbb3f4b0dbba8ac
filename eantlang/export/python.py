"""A controller as one Python module that needs nothing but the standard library.

The step is the interpreter's own one-row code (:func:`eantlang.evaluation.codegen.
step_source`: straight-line Python built from integers and ``repr`` of the weights only, the
neurons in dependency order, each neuron's terms summed from left to right; seed paper,
section 2), and the activations are :mod:`eantlang.evaluation.fpmath`'s scalar functions
copied from their source, with the constants they read written as ``repr`` of their values.
So the module computes what :class:`eantlang.Network` computes, bit for bit, with
``math`` alone: no numpy, no eantlang, any Python 3.

The module holds ``INPUTS`` (the input names in the order of the genome's ``inputs``),
``OUTPUTS`` (their number), ``STATE`` (the number of recurrent values) and ``Controller``,
with ``reset()`` and ``step(inputs) -> list of float``.
"""

from __future__ import annotations

import ast
import inspect
import math
import textwrap
import types

from .._version import __version__
from ..evaluation import fpmath
from ..evaluation.activations import ACTIVATION_TABLE
from ..evaluation.codegen import step_source
from ..evaluation.plan import Plan
from ..model import Genome
from .common import (
    ExportError,
    Schedule,
    check_genome,
    check_name,
    comment_text,
    default_name,
)

__all__ = ["to_python"]

# The functions that the interpreter's inline activations call, by the name they call.
_CALLED = {"_sigmoid": "sigmoid", "_tanh": "tanh", "_gauss": "gauss"}


def to_python(genome: Genome, name: str | None = None) -> str:
    """The controller of ``genome`` (validated) as the text of one Python module (standard
    library only): ``NAME``, ``INPUTS``, ``OUTPUTS``, ``STATE`` and ``class Controller``
    with ``reset()`` and ``step(inputs)``, ``inputs`` a sequence in ``INPUTS`` order.
    ``name`` (default: the genome's name made a C identifier, ``genome`` for an unnamed
    one) is the module's ``NAME``."""
    genome = check_genome(genome, "to_python")
    plan = Plan(genome)
    sched = Schedule.of(genome)
    n_in, n_out, n_rec = len(genome.inputs), len(plan.outputs), len(plan.recurrent)
    step = step_source(plan, [g.weight for g in genome.genes], n_in)
    used = {
        called
        for a in set(plan.activation.values())
        if (inline := ACTIVATION_TABLE[a].inline) is not None
        for called in _CALLED
        if called + "(" in inline
    }
    label = check_name(default_name(genome) if name is None else name, "to_python")
    what = f"genome {comment_text(genome.name)}" if genome.name else "an unnamed genome"
    ids = ", ".join(f"N{i}" for i in sched.recurrent_ids)
    lines = [
        f"# The controller of {what} ({len(genome)} gene{'s' * (len(genome) != 1)}, "
        f"{len(plan.order)} neuron{'s' * (len(plan.order) != 1)}),",
        f"# exported by eantlang {__version__}.  It needs the standard library only.",
        "#",
        "#     c = Controller()",
        "#     outputs = c.step(inputs)   # inputs in INPUTS order; a list of OUTPUTS floats",
        "#     c.reset()                  # recurrent jumpers read 0 again",
        "#",
        "# The same bits as eantlang's interpreter: the step below is its own code, the",
        "# activations its own functions (IEEE arithmetic alone, the same on every CPU).",
        "# Run as a script, it reads one step per line of standard input (INPUTS numbers)",
        "# and prints each step's outputs (Python's exact repr), the state carried on.",
        "",
        *(["import math", ""] if used else []),
        f"NAME = {label!r}",
        f"INPUTS = {tuple(genome.inputs)!r}",
        f"OUTPUTS = {n_out}",
        f"STATE = {n_rec}" + (f"  # the previous step's output of {ids}" if ids else ""),
        "",
    ]
    if used:
        lines += [_fpmath_source(sorted(_CALLED[c] for c in used)), ""]
    lines += [
        "# One step: x the inputs, r the state; returns (outputs, next state).",
        step,
        "",
        "class Controller:",
        '    """The network with its recurrent state: ``step(inputs)`` computes one time step."""',
        "",
        "    def __init__(self):",
        "        self.reset()",
        "",
        "    def reset(self):",
        '        """Forget the past: every recurrent jumper reads 0 at the next step."""',
        f"        self.state = {(0.0,) * n_rec!r}",
        "",
        "    def step(self, inputs):",
        '        """One time step: ``inputs`` a sequence of INPUTS values in that order;',
        '        returns the list of OUTPUTS outputs."""',
        "        x = [float(v) for v in inputs]",
        "        if len(x) != len(INPUTS):",
        "            raise ValueError(",
        '                f"expected {len(INPUTS)} inputs {INPUTS} but got {len(x)}"',
        "            )",
        "        outputs, self.state = _step(x, self.state)",
        "        return outputs",
        "",
        "",
        'if __name__ == "__main__":',
        "    import sys",
        "",
        "    def _number(text):",
        "        try:",
        "            return float(text)",
        "        except ValueError:",
        "            return float.fromhex(text)",
        "",
        "    controller = Controller()",
        "    for line in sys.stdin:",
        "        outputs = controller.step([_number(t) for t in line.split()])",
        '        print(" ".join(repr(v) for v in outputs))',
        "",
    ]
    source = "\n".join(lines)
    compile(source, "<export>", "exec")  # a slip here is eantlang's, never the user's
    return source


def _fpmath_source(names: list[str]) -> str:
    """The source of fpmath's scalar functions ``names`` and of everything they use (other
    functions, float constants), renamed ``_<name>``, as a module body."""
    functions: dict[str, ast.FunctionDef] = {}
    constants: dict[str, float] = {}
    todo = list(names)
    while todo:
        fname = todo.pop()
        if fname in functions:
            continue
        tree = ast.parse(textwrap.dedent(inspect.getsource(getattr(fpmath, fname))))
        (fn,) = tree.body
        assert isinstance(fn, ast.FunctionDef)
        functions[fname] = fn
        local = {a.arg for a in fn.args.args} | {
            n.id for n in ast.walk(fn) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)
        }
        for node in ast.walk(fn):
            if not isinstance(node, ast.Name) or node.id in local:
                continue
            value = getattr(fpmath, node.id, None)
            if isinstance(value, types.FunctionType) and value.__module__ == fpmath.__name__:
                todo.append(node.id)
            elif type(value) is float:
                constants[node.id] = value
            elif value is math or node.id in ("int", "float", "abs"):
                pass
            else:  # pragma: no cover - fpmath changed beyond what a module can copy
                raise ExportError(f"cannot copy fpmath.{fname}: it reads {node.id!r}")

    def renamed(n: str) -> str:
        return n if n.startswith("_") else "_" + n

    class Rename(ast.NodeTransformer):
        def visit_Name(self, node: ast.Name) -> ast.Name:
            if node.id in functions:
                node.id = renamed(node.id)
            return node

    out = [f"{k} = {v!r}" for k, v in sorted(constants.items())]
    # Definitions in fpmath's own order, so that a reader finds them as written there.
    order = sorted(functions, key=lambda n: inspect.getsourcelines(getattr(fpmath, n))[1])
    for fname in order:
        fn = Rename().visit(functions[fname])
        fn.name = renamed(fname)
        fn.returns = None
        for a in fn.args.args:
            a.annotation = None
        out.append("\n\n" + ast.unparse(fn))
    return "# The activations of eantlang.evaluation.fpmath, as written there.\n" + "\n".join(out)
