"""Running exported controllers as a user does: the C compiled by ``cc`` with a small main,
the Python module in a clean interpreter (``-I -S``: no site-packages, so no numpy and no
eantlang), the ONNX model by onnxruntime; and comparing their outputs with the
interpreter's, bit for bit."""

from __future__ import annotations

import ctypes
import math
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from eantlang import Genome, Network
from eantlang.export import to_c, to_python

CC = shutil.which("cc")
CFLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"]

_RUNNER = """\
static int run_{p}(void)
{{
    {p}_state s;
    double in[{p}_INPUTS + 1], out[{p}_OUTPUTS];
    long t, steps;
    int k;
    if (scanf("%ld", &steps) != 1)
        return 1;
    {p}_reset(&s);
    for (t = 0; t < steps; t++) {{
        for (k = 0; k < {p}_INPUTS; k++)
            if (scanf("%la", &in[k]) != 1)
                return 1;
        {p}_step(&s, in, out);
        for (k = 0; k < {p}_OUTPUTS; k++)
            printf(k ? " %a" : "%a", out[k]);
        printf("\\n");
    }}
    return 0;
}}
"""


def random_inputs(n: int, steps: int, seed: int, specials: bool = False) -> np.ndarray:
    """``steps`` rows of ``n`` inputs: mostly normal numbers of scale 2, some of 1e3 and 1e-3,
    some exact zeros; with ``specials``, NaN and infinities in the last tenth."""
    rng = np.random.default_rng(seed)
    xs = rng.normal(0.0, 2.0, (steps, n))
    scale = rng.choice([1.0, 1.0, 1.0, 1e3, 1e-3, 0.0], size=(steps, 1))
    xs = xs * scale
    if specials and steps >= 10:
        tail = xs[-(steps // 10) :]
        mask = rng.random(tail.shape) < 0.2
        tail[mask] = rng.choice([np.nan, np.inf, -np.inf], size=int(mask.sum()))
    return xs


def interpreter(genome: Genome, xs: np.ndarray) -> np.ndarray:
    """The interpreter's outputs over the steps ``xs``: :class:`Network`'s one-row step."""
    net = Network(genome)
    return np.array([net.step(np.asarray(x, dtype=np.float64)) for x in xs]).reshape(
        len(xs), genome.n_outputs
    )


def write_c(genome: Genome, directory: Path, name: str) -> Path:
    header, source = to_c(genome, name)
    (directory / f"{name}.h").write_text(header, encoding="utf-8")
    (directory / f"{name}.c").write_text(source, encoding="utf-8")
    return directory / f"{name}.c"


def compile_program(genomes: Sequence[Genome], directory: Path) -> Path:
    """The genomes exported as ``g0``, ``g1``... and one program running each in turn on
    steps read from stdin (a count, then the inputs as hex floats); the program's path.

    The sources are compiled as one translation unit (the main includes them): one
    compiler run for hundreds of controllers, and a check that controllers of different
    names live side by side."""
    directory.mkdir(parents=True, exist_ok=True)
    names = [f"g{k}" for k in range(len(genomes))]
    for g, n in zip(genomes, names, strict=True):
        write_c(g, directory, n)
    main = ["#include <stdio.h>"]
    main += [f'#include "{n}.c"' for n in names]
    main += [_RUNNER.format(p=n) for n in names]
    main.append("int main(void)\n{")
    main += [f"    if (run_{n}())\n        return 1;" for n in names]
    main.append("    return 0;\n}")
    (directory / "main.c").write_text("\n".join(main) + "\n", encoding="utf-8")
    program = directory / "controllers"
    subprocess.run(
        [CC, *CFLAGS, "-o", str(program), str(directory / "main.c"), "-lm"],
        check=True,
        capture_output=True,
        text=True,
    )
    return program


def _hex(x: float) -> str:
    return float(x).hex()


def run_c(
    genomes: Sequence[Genome], runs: Sequence[np.ndarray], directory: Path
) -> list[np.ndarray]:
    """Each genome's C export over its steps ``runs[i]``: the outputs, one array each."""
    program = compile_program(genomes, directory)
    feed = []
    for xs in runs:
        feed.append(str(len(xs)))
        feed += [" ".join(map(_hex, row)) for row in xs]
    done = subprocess.run(
        [str(program)], input="\n".join(feed) + "\n", capture_output=True, text=True, check=True
    )
    lines = done.stdout.splitlines()
    out, at = [], 0
    for g, xs in zip(genomes, runs, strict=True):
        rows = [[float.fromhex(v) for v in line.split()] for line in lines[at : at + len(xs)]]
        at += len(xs)
        out.append(np.array(rows, dtype=np.float64).reshape(len(xs), g.n_outputs))
    assert at == len(lines)
    return out


def run_python(genome: Genome, xs: np.ndarray, directory: Path) -> np.ndarray:
    """The Python export run as a script by a clean interpreter (``-I -S``, from a
    directory without eantlang) on the steps ``xs``: its outputs."""
    directory.mkdir(parents=True, exist_ok=True)
    module = directory / "controller.py"
    module.write_text(to_python(genome), encoding="utf-8")
    feed = "".join(" ".join(map(_hex, row)) + "\n" for row in xs)
    done = subprocess.run(
        [sys.executable, "-I", "-S", str(module)],
        input=feed,
        capture_output=True,
        text=True,
        check=True,
        cwd=directory,
    )
    rows = [[float(v) for v in line.split()] for line in done.stdout.splitlines()]
    return np.array(rows, dtype=np.float64).reshape(len(xs), genome.n_outputs)


def load_c_library(genome: Genome, directory: Path, name: str = "ctrl"):
    """The C export built as a shared library and loaded by ctypes: ``(reset, step)`` where
    ``step(inputs) -> list of float`` calls ``NAME_step`` on a state kept here."""
    directory.mkdir(parents=True, exist_ok=True)
    source = write_c(genome, directory, name)
    lib_path = directory / f"lib{name}.so"
    subprocess.run(
        [CC, *CFLAGS, "-fPIC", "-shared", "-o", str(lib_path), str(source), "-lm"],
        check=True,
        capture_output=True,
        text=True,
    )
    lib = ctypes.CDLL(str(lib_path))
    n_in, n_out = len(genome.inputs), genome.n_outputs
    state_size = _state_values(genome)
    state = (ctypes.c_double * max(1, state_size))()
    inp = (ctypes.c_double * max(1, n_in))()
    out = (ctypes.c_double * n_out)()
    reset_fn = getattr(lib, f"{name}_reset")
    step_fn = getattr(lib, f"{name}_step")
    reset_fn.restype = step_fn.restype = None

    def reset() -> None:
        reset_fn(state)

    def step(inputs: Sequence[float]) -> list[float]:
        for k, v in enumerate(inputs):
            inp[k] = v
        step_fn(state, inp, out)
        return list(out)

    reset()
    return reset, step


def _state_values(genome: Genome) -> int:
    from eantlang.export.common import Schedule

    return len(Schedule.of(genome).recurrent)


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """The same doubles, bit for bit (any NaN equals any NaN)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        return False
    nan = np.isnan(a)
    if not np.array_equal(nan, np.isnan(b)):
        return False
    return bool(np.array_equal(a[~nan].view(np.int64), b[~nan].view(np.int64)))


def largest_relative(a: np.ndarray, b: np.ndarray) -> float:
    """The largest relative difference of finite pairs (0 where both are equal)."""
    a = np.asarray(a, dtype=np.float64).ravel()
    b = np.asarray(b, dtype=np.float64).ravel()
    worst = 0.0
    for x, y in zip(a.tolist(), b.tolist(), strict=True):
        if x == y or (math.isnan(x) and math.isnan(y)):
            continue
        if not (math.isfinite(x) and math.isfinite(y)):
            return math.inf
        worst = max(worst, abs(x - y) / max(abs(x), abs(y)))
    return worst
