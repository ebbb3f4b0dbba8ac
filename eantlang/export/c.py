"""A controller as C99: a header and a source file computing one time step, no heap, no
globals, only ``<math.h>``.

The network's step (seed paper, section 2) as straight-line C: the neurons in the
interpreter's order (:class:`~.common.Schedule`), each neuron's terms summed from left to
right, the activations by the algorithms of :mod:`eantlang.evaluation.fpmath` written with
the same operations in the same order (IEEE ``+ - * /``, comparisons, and the exact
``floor`` and ``ldexp`` of ``<math.h>``), weights as the shortest decimals that read back to
the same double.  Compiled without contraction into fused multiply-adds (the pragmas at the
top) on a machine whose ``double`` arithmetic is IEEE binary64 without extended precision
(``FLT_EVAL_METHOD`` 0: x86-64, AArch64), a step gives the interpreter's outputs bit for bit.

The recurrent state is explicit: ``NAME_state`` holds the recurrent sources' outputs of the
previous step (a genome without recurrent jumpers still has a state type, with one unused
member, since C99 has no empty struct).  A large genome's step is split into static
functions of at most :data:`PART_TERMS` terms, so that a C compiler never meets one huge
function (compile time grows faster than linearly with a function's size).

fpmath's functions are written here by hand (the Python export copies their source): a
change to fpmath must be made here too, and ``tests/export/test_export_bits.py``, which
compares the two over the whole range of doubles, fails until it is.
"""

from __future__ import annotations

import textwrap

from .._version import __version__
from ..evaluation import fpmath
from ..evaluation.activations import ACTIVATION_TABLE
from ..model import Genome
from .common import Schedule, Term, check_genome, check_name, comment_text, default_name

__all__ = ["PART_TERMS", "to_c"]

#: The most terms one static function of the step computes (larger genomes get several).
PART_TERMS = 2000

# Sums are written as statements of at most this many terms (``v = v + ...`` after the
# first): a left-to-right chain of 100,000 additions is one deep expression tree otherwise.
_CHUNK = 64

# The activations in C, over the value ``{v}`` and the controller's prefix ``{p}``; None: the
# identity.  Each calls the functions of _FUNCTIONS that it names.
_ACTIVATIONS: dict[str, str | None] = {
    "linear": None,
    "sigmoid": "{p}_sigmoid({v})",
    "tanh": "{p}_tanh({v})",
    "relu": "{v} <= 0.0 ? 0.0 : {v}",  # NaN stays NaN, -0 becomes 0, as the interpreter's
    "gauss": "{p}_gauss({v})",
}
# What each activation needs of the fpmath functions below, in order of definition.
_NEEDS = {
    "sigmoid": ("expm1_reduced", "exp", "sigmoid"),
    "tanh": ("expm1_reduced", "expm1_positive", "tanh"),
    "gauss": ("expm1_reduced", "exp", "gauss"),
}

if set(_ACTIVATIONS) != set(ACTIVATION_TABLE):  # pragma: no cover - a developer's slip
    raise ImportError("eantlang.export.c: every activation of the language needs its C form")


def _lit(x: float) -> str:
    """A double literal that C reads back to ``x`` exactly (Python's shortest repr; C
    compilers round decimal constants correctly)."""
    return repr(float(x))


def _functions(p: str) -> dict[str, str]:
    """fpmath's scalar functions in C, prefixed ``p_``: the same operations in the same
    order as the Python (see :mod:`eantlang.evaluation.fpmath`)."""
    f = fpmath
    e = [_lit(getattr(f, f"_E{n}")) for n in range(3, 14)]
    horner = e[-1]
    for c in reversed(e[:-1]):
        horner = f"{c} + r * ({horner})"
    reduce = (
        f"    k = floor(x * {_lit(f._INV_LN2)} + 0.5);\n"
        f"    r = (x - k * {_lit(f._LN2_HI)}) - k * {_lit(f._LN2_LO)};\n"
    )
    return {
        "expm1_reduced": (
            f"/* e^r - 1 for |r| <= ln2/2: r + r^2/2! + ... + r^13/13! by Horner's rule. */\n"
            f"static double {p}_expm1_reduced(double r)\n{{\n"
            f"    return r + r * r * (0.5 + r * ({horner}));\n}}\n"
        ),
        "exp": (
            f"/* e^x: x = k ln2 + r (ln2 split: k ln2 exact), then 2^k (1 + expm1(r)). */\n"
            f"static double {p}_exp(double x)\n{{\n"
            f"    double k, r, y;\n    int ik;\n"
            f"    if (x != x)\n        return x;\n"
            f"    if (x > {_lit(f._EXP_MAX)})\n        return HUGE_VAL;\n"
            f"    if (x < {_lit(f._EXP_MIN)})\n        return 0.0;\n"
            f"{reduce}"
            f"    y = 1.0 + {p}_expm1_reduced(r);\n"
            f"    ik = (int)k;\n"
            f"    if (ik > 1023)\n        return ldexp(y, ik - 1) * 2.0;\n"
            f"    return ldexp(y, ik);\n}}\n"
        ),
        "expm1_positive": (
            f"/* e^x - 1 for 0 <= x <= 44, accurate near 0. */\n"
            f"static double {p}_expm1_positive(double x)\n{{\n"
            f"    double k, r;\n    int ik;\n"
            f"    if (x <= 0.34657359027997264)\n        return {p}_expm1_reduced(x);\n"
            f"{reduce}"
            f"    ik = (int)k;\n"
            f"    return ldexp({p}_expm1_reduced(r), ik) + (ldexp(1.0, ik) - 1.0);\n}}\n"
        ),
        "tanh": (
            f"/* tanh x = E/(E + 2), E = e^(2|x|) - 1, with the sign of x (1 beyond |x| > 22). */\n"
            f"static double {p}_tanh(double x)\n{{\n"
            f"    double a, e, t;\n"
            f"    if (x != x || x == 0.0)\n        return x;\n"
            f"    a = x < 0.0 ? -x : x;\n"
            f"    if (a > 22.0) {{\n        t = 1.0;\n    }} else {{\n"
            f"        e = {p}_expm1_positive(a + a);\n        t = e / (e + 2.0);\n    }}\n"
            f"    return x < 0.0 ? -t : t;\n}}\n"
        ),
        "sigmoid": (
            f"/* 1/(1 + e^-s) as 1/(1 + e) for s >= 0, e/(1 + e) below, e = e^-|s|. */\n"
            f"static double {p}_sigmoid(double s)\n{{\n"
            f"    double e = {p}_exp(s >= 0.0 ? -s : s);\n"
            f"    if (s >= 0.0)\n        return 1.0 / (1.0 + e);\n"
            f"    return e / (1.0 + e);\n}}\n"
        ),
        "gauss": (
            f"/* e^(-s^2). */\n"
            f"static double {p}_gauss(double s)\n{{\n    return {p}_exp(-(s * s));\n}}\n"
        ),
    }


def to_c(genome: Genome, name: str | None = None) -> tuple[str, str]:
    """The controller of ``genome`` (validated) as C99: ``(header, source)``, the texts of
    ``NAME.h`` and ``NAME.c``.

    ``name`` (default: the genome's name made a C identifier, ``genome`` for an unnamed one)
    prefixes every identifier: the macros ``NAME_INPUTS``, ``NAME_OUTPUTS``, ``NAME_STATE``
    (the number of recurrent values) and ``NAME_IN_<input>`` (each input's position), the
    type ``NAME_state`` and the functions ``NAME_reset`` and ``NAME_step``.
    """
    genome = check_genome(genome, "to_c")
    p = check_name(default_name(genome) if name is None else name, "to_c")
    sched = Schedule.of(genome)
    return _header(genome, sched, p), _source(genome, sched, p)


def _about(genome: Genome, sched: Schedule) -> str:
    what = f"genome {comment_text(genome.name)}" if genome.name else "an unnamed genome"
    return (
        f"{what} ({len(genome)} gene{'s' * (len(genome) != 1)}, {len(sched.neurons)} "
        f"neuron{'s' * (len(sched.neurons) != 1)}), "
        f"exported by eantlang {__version__}"
    )


def _header(genome: Genome, sched: Schedule, p: str) -> str:
    n_in, n_out, n_rec = len(genome.inputs), len(sched.outputs), len(sched.recurrent)
    inputs = ", ".join(f"in[{k}] {comment_text(x)}" for k, x in enumerate(genome.inputs))
    outputs = ", ".join(f"out[{k}] N{i}" for k, i in enumerate(sched.output_ids))
    lines = [
        f"/* {p}.h: the controller of {_about(genome, sched)}.",
        " *",
        f" * {p}_step(&s, in, out) computes one time step: it reads {p}_INPUTS values in[],",
        f" * writes {p}_OUTPUTS values out[] and carries the recurrent state in s; call",
        f" * {p}_reset(&s) before the first step (and to start again).",
    ]
    for text in (
        f"Inputs: {inputs or 'none'}.",
        f"Outputs: {outputs} (output neuron times its weight).",
    ):
        lines += [" * " + line for line in textwrap.wrap(text, 84)]
    if n_rec:
        ids = ", ".join(f"N{i}" for i in sched.recurrent_ids)
        text = f"State: r[k] is the previous step's output of, in order, {ids}."
        lines += [" * " + line for line in textwrap.wrap(text, 84)]
    lines += [
        " */",
        f"#ifndef EANT_{p}_H",
        f"#define EANT_{p}_H",
        "",
        "#ifdef __cplusplus",
        'extern "C" {',
        "#endif",
        "",
        f"#define {p}_INPUTS {n_in}",
        f"#define {p}_OUTPUTS {n_out}",
        f"#define {p}_STATE {n_rec}",
    ]
    lines += [
        f"#define {p}_IN_{x} {k}"
        for k, x in enumerate(genome.inputs)
        if comment_text(x) == x  # a name of the language: a macro name too
    ]
    member = (
        f"double r[{n_rec}]; /* the recurrent values: see above */"
        if n_rec
        else "char unused; /* no recurrent jumper: no state */"
    )
    lines += [
        "",
        f"typedef struct {{\n    {member}\n}} {p}_state;",
        "",
        f"void {p}_reset({p}_state *s);",
        f"void {p}_step({p}_state *s, const double *in, double *out);",
        "",
        "#ifdef __cplusplus",
        "}",
        "#endif",
        "",
        f"#endif /* EANT_{p}_H */",
    ]
    return "\n".join(lines) + "\n"


def _source(genome: Genome, sched: Schedule, p: str) -> str:
    acts = {n.activation for n in sched.neurons}
    functions = _functions(p)
    needed = sorted(  # in order of definition: each after what it calls
        {f for a in acts for f in _NEEDS.get(a, ())}, key=list(functions).index
    )
    out = [
        f"/* {p}.c: the controller of {_about(genome, sched)}.",
        " *",
        " * Bit for bit the interpreter's step where double is IEEE binary64 evaluated without",
        " * extended precision (FLT_EVAL_METHOD 0) and nothing is contracted into fused",
        " * multiply-adds (the pragmas below ask for that). Never compile it with -ffast-math.",
        " */",
        "#if defined(__GNUC__) && !defined(__clang__)",
        '#pragma GCC optimize ("fp-contract=off")',
        "#else",
        "#pragma STDC FP_CONTRACT OFF",
        "#endif",
        "",
        "#include <math.h>",
        "",
        f'#include "{p}.h"',
        "",
    ]
    out += [functions[f] for f in needed]
    n_rec = len(sched.recurrent)
    out.append(
        f"void {p}_reset({p}_state *s)\n{{\n"
        + (
            f"    int k;\n    for (k = 0; k < {p}_STATE; k++)\n        s->r[k] = 0.0;\n"
            if n_rec
            else "    s->unused = 0;\n"
        )
        + "}\n"
    )
    parts = _parts(sched)
    reads_inputs = any(t.kind == "x" for n in sched.neurons for t in n.terms)
    if len(parts) == 1:
        body = _body(sched.neurons, p, lambda k: f"v{k}", "s->r")
        step = [f"void {p}_step({p}_state *s, const double *in, double *out)", "{"]
        step.append("    double " + ", ".join(f"v{k}" for k in range(sched.registers)) + ";")
        if not reads_inputs:
            step.append("    (void)in;")
        if not n_rec:
            step.append("    (void)s;")
        step += body
        reg = lambda k: f"v{k}"  # noqa: E731
    else:
        for j, part in enumerate(parts):
            out.append(
                f"static void {p}_part{j}(const double *restrict in, const double *restrict r,\n"
                f"    double *restrict v)\n{{\n"
                "    (void)in;\n    (void)r;\n"
                + "\n".join(_body(part, p, lambda k: f"v[{k}]", "r"))
                + "\n}\n"
            )
        step = [f"void {p}_step({p}_state *s, const double *in, double *out)", "{"]
        step.append(f"    double v[{sched.registers}];")
        state = "s->r" if n_rec else "(const double *)0"
        if not n_rec:
            step.append("    (void)s;")
        step += [f"    {p}_part{j}(in, {state}, v);" for j in range(len(parts))]
        reg = lambda k: f"v[{k}]"  # noqa: E731
    for k, (r, w) in enumerate(sched.outputs):
        step.append(f"    out[{k}] = {reg(r)}{'' if w is None else ' * ' + _lit(w)};")
    for k, r in enumerate(sched.recurrent):
        step.append(f"    s->r[{k}] = {reg(r)};")
    step.append("}")
    out.append("\n".join(step) + "\n")
    return "\n".join(out)


def _parts(sched: Schedule) -> list[tuple]:
    """The neurons in runs of at most :data:`PART_TERMS` terms (a neuron of more terms is a
    run of its own)."""
    parts: list[list] = [[]]
    size = 0
    for n in sched.neurons:
        if parts[-1] and size + len(n.terms) > PART_TERMS:
            parts.append([])
            size = 0
        parts[-1].append(n)
        size += len(n.terms)
    return [tuple(part) for part in parts]


def _body(neurons, p: str, reg, state: str) -> list[str]:
    """The statements computing ``neurons``: registers spelt by ``reg``, the recurrent
    values read from the array ``state``."""

    def term(t: Term) -> str:
        if t.kind == "b":
            return _lit(t.weight)  # type: ignore[arg-type]
        value = {"x": "in[{}]", "r": state + "[{}]", "v": None}[t.kind]
        v = reg(t.operand) if value is None else value.format(t.operand)
        return v if t.weight is None else f"{v} * {_lit(t.weight)}"

    lines = []
    for n in neurons:
        v = reg(n.register)
        parts = [term(t) for t in n.terms]
        note = "" if n.activation == "linear" else f" ({n.activation})"
        lines.append(f"    /* N{n.id}{note} */")
        for start in range(0, len(parts), _CHUNK):
            chunk = " + ".join(parts[start : start + _CHUNK])
            lines.append(f"    {v} = {chunk};" if start == 0 else f"    {v} = {v} + {chunk};")
        form = _ACTIVATIONS[n.activation]
        if form is not None:
            lines.append(f"    {v} = {form.format(p=p, v=v)};")
    return lines
