"""A controller as an ONNX model: one time step as a graph, the recurrent state explicit.

The graph maps the float64 tensors ``inputs`` (shape ``[n]``, in the order of the genome's
``inputs``) and ``state`` (``[k]``, the recurrent sources' outputs of the previous step;
zeros before the first) to ``outputs`` (``[m]``) and ``next_state`` (``[k]``), to be fed back
as ``state``.  It is built with ``onnx.helper`` from the evaluation plan (seed paper,
section 2) as the numpy plan computes it: one depth level at a time, deepest first, over a
value table (the constant 1 for bias genes, the inputs, the state, then the values of the
levels computed so far that a shallower level, an output or the state still reads, so that
a deep chain keeps a short table).  Within a level the neurons are grouped by activation
and arity; a group's k-th terms are one ``Gather`` from the table times their weights, added in term
order, so every neuron's sum is taken from left to right as the interpreter takes it.

The activations are built on the runtime's ``Exp``, ``Tanh`` and ``Relu`` (``sigmoid`` in
fpmath's two branches, ``gauss`` as ``Exp(-s·s)``), not fpmath's, so outputs agree with
the interpreter to a few ulps rather than bit for bit.  Needs the
optional extra ``eantlang[onnx]`` (``onnx``; ``onnxruntime`` runs the model).
"""

from __future__ import annotations

from typing import Any

from .._version import __version__
from ..evaluation.activations import ACTIVATION_TABLE
from ..evaluation.plan import Plan
from ..model import Genome
from .common import OnnxMissingError, check_genome, check_name, comment_text, default_name

__all__ = ["INSTALL_HINT", "OPSET", "available", "to_onnx"]

#: The default-domain opset the graph uses (every operator it needs is older).
OPSET = 17
#: The ONNX IR version of the model (that of opset 17, which runtimes since 2022 read).
IR_VERSION = 8
#: How to install what the ONNX export needs.
INSTALL_HINT = "pip install 'eantlang[onnx]'"

_ACTIVATIONS = ("linear", "sigmoid", "tanh", "relu", "gauss")
if set(_ACTIVATIONS) != set(ACTIVATION_TABLE):  # pragma: no cover - a developer's slip
    raise ImportError("eantlang.export.onnx_model: every activation needs its ONNX form")


def available() -> bool:
    """Whether ``onnx`` can be imported (the ONNX export's one requirement)."""
    try:
        import onnx  # noqa: F401
    except ImportError:
        return False
    return True


def _onnx() -> Any:
    try:
        import onnx
    except ImportError:
        raise OnnxMissingError(
            f"the ONNX export needs the onnx package, which is not installed; install it with: "
            f"{INSTALL_HINT}"
        ) from None
    return onnx


def to_onnx(genome: Genome, name: str | None = None) -> Any:
    """The controller of ``genome`` (validated) as an ``onnx.ModelProto`` computing one time
    step: inputs ``inputs`` [n] and ``state`` [k], outputs ``outputs`` [m] and
    ``next_state`` [k], all float64.  ``name`` names the graph (default: the genome's name
    made a C identifier, ``genome`` for an unnamed one).  Raises
    :class:`~.common.OnnxMissingError` without ``onnx``."""
    genome = check_genome(genome, "to_onnx")
    label = check_name(default_name(genome) if name is None else name, "to_onnx")
    onnx = _onnx()
    import numpy as np
    from onnx import TensorProto, helper, numpy_helper

    plan = Plan(genome)
    genes = genome.genes
    n_in, n_rec = len(genome.inputs), len(plan.recurrent)
    nodes: list[Any] = []
    inits: list[Any] = []
    count = [0]

    def fresh(stem: str) -> str:
        count[0] += 1
        return f"{stem}{count[0]}"

    def const(values: Any, dtype: Any, stem: str) -> str:
        tensor = numpy_helper.from_array(np.asarray(values, dtype=dtype), fresh(stem))
        inits.append(tensor)
        return tensor.name

    def node(op: str, inputs: list[str], stem: str, **attrs: Any) -> str:
        out = fresh(stem)
        nodes.append(helper.make_node(op, inputs, [out], name=out, **attrs))
        return out

    # The table: slot 0 the constant 1, then the inputs and the state, then the values of
    # the levels computed so far that a shallower level, an output or the state still reads.
    one = const([1.0], np.float64, "one")
    scalars: dict[float, str] = {1.0: one}

    def scalar(value: float) -> str:
        if value not in scalars:
            scalars[value] = const([value], np.float64, "c")
        return scalars[value]

    table = node("Concat", [one, "inputs", "state"], "table", axis=0)
    base: list[tuple[str, int]] = [("b", 0)]
    base += [("x", k) for k in range(n_in)] + [("r", k) for k in range(n_rec)]
    keys: list[tuple[str, int]] = list(base)  # the table's slots, in order
    # The shallowest depth that reads each neuron's value (-1: an output or the state).
    needed: dict[int, int] = {}
    for i, terms in plan.terms.items():
        for kind, op, _ in terms:
            if kind == "v":
                needed[op] = min(needed.get(op, plan.depth[op]), plan.depth[i])  # type: ignore
    for i in (*plan.outputs, *plan.recurrent):
        needed[i] = -1

    by_depth: dict[int, list[int]] = {}
    for i in plan.order:
        by_depth.setdefault(plan.depth[i], []).append(i)  # type: ignore[arg-type]
    for d in sorted(by_depth, reverse=True):
        slot = {key: k for k, key in enumerate(keys)}
        groups: dict[tuple[str, int], list[int]] = {}
        for i in by_depth[d]:
            groups.setdefault((plan.activation[i], len(plan.terms[i])), []).append(i)
        level: list[str] = []
        computed: list[tuple[str, int]] = []
        for (act, arity), members in sorted(groups.items()):
            total = None
            for k in range(arity):
                idx = [slot[_key(*plan.terms[i][k][:2])] for i in members]
                w = [genes[plan.terms[i][k][2]].weight for i in members]
                t = node("Gather", [table, const(idx, np.int64, "idx")], "read", axis=0)
                if any(x != 1.0 for x in w):
                    t = node("Mul", [t, const(w, np.float64, "w")], "term")
                total = t if total is None else node("Add", [total, t], "sum")
            assert total is not None
            level.append(_activate(node, act, total, scalar))
            computed += [("v", i) for i in members]
        values = level[0] if len(level) == 1 else node("Concat", level, "level", axis=0)
        kept = [key for key in keys if key[0] != "v" or needed[key[1]] < d]
        if len(kept) < len(keys):
            idx = const([slot[key] for key in kept], np.int64, "idx")
            table = node("Gather", [table, idx], "kept", axis=0)
        table = node("Concat", [table, values], "table", axis=0)
        keys = kept + computed

    slot = {key: k for k, key in enumerate(keys)}
    out_idx = const([slot["v", i] for i in plan.outputs], np.int64, "idx")
    picked = node("Gather", [table, out_idx], "read", axis=0)
    out_w = const([genes[i].weight for i in plan.outputs], np.float64, "w")
    nodes.append(helper.make_node("Mul", [picked, out_w], ["outputs"], name="outputs"))
    if n_rec:
        rec_idx = const([slot["v", i] for i in plan.recurrent], np.int64, "idx")
        nodes.append(
            helper.make_node("Gather", [table, rec_idx], ["next_state"], name="next_state", axis=0)
        )
    else:
        nodes.append(helper.make_node("Identity", ["state"], ["next_state"], name="next_state"))

    f64 = TensorProto.DOUBLE
    names = ", ".join(comment_text(x) for x in genome.inputs) or "none"
    ids = ", ".join(f"N{genes[i].id}" for i in plan.recurrent) or "none"
    graph = helper.make_graph(
        nodes,
        label,
        [
            helper.make_tensor_value_info("inputs", f64, [n_in], doc_string=f"inputs: {names}"),
            helper.make_tensor_value_info(
                "state", f64, [n_rec], doc_string=f"previous outputs of {ids}; zeros at first"
            ),
        ],
        [
            helper.make_tensor_value_info("outputs", f64, [len(plan.outputs)]),
            helper.make_tensor_value_info("next_state", f64, [n_rec]),
        ],
        initializer=inits,
    )
    what = f"genome {comment_text(genome.name)}" if genome.name else "an unnamed genome"
    model = helper.make_model(
        graph,
        opset_imports=[helper.make_opsetid("", OPSET)],
        producer_name="eantlang",
        producer_version=__version__,
        doc_string=f"One time step of the controller of {what} ({len(genome)} genes).",
    )
    model.ir_version = IR_VERSION
    helper.set_model_props(
        model, {"inputs": ",".join(genome.inputs), "recurrent": ids, "name": label}
    )
    onnx.checker.check_model(model)
    return model


def _key(kind: str, operand: int) -> tuple[str, int]:
    """The table key of a term's value: the constant 1, an input, a state value, a neuron."""
    return ("b", 0) if kind == "b" else (kind, operand)


def _activate(node: Any, act: str, total: str, scalar: Any) -> str:
    if act == "linear":
        return total
    if act == "sigmoid":
        # fpmath's two branches, 1/(1 + e) for s >= 0 and e/(1 + e) below, e = e^-|s|: the
        # runtime's own Sigmoid flushes results below about 1e-45 to 0.
        e = node("Exp", [node("Neg", [node("Abs", [total], "abs")], "neg")], "exp")
        d = node("Add", [e, scalar(1.0)], "denominator")
        up = node("Div", [scalar(1.0), d], "upper")
        down = node("Div", [e, d], "lower")
        positive = node("GreaterOrEqual", [total, scalar(0.0)], "positive")
        return node("Where", [positive, up, down], "sigmoid")
    if act == "tanh":
        return node("Tanh", [total], "tanh")
    if act == "relu":
        return node("Relu", [total], "relu")
    square = node("Mul", [total, total], "square")  # gauss: e^(-s^2)
    return node("Exp", [node("Neg", [square], "neg")], "gauss")
