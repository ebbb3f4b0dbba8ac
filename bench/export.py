"""The cost of one step of an exported controller, against the interpreter and the kernel.

Run: ``.venv/bin/python bench/export.py [--repeat N] [--quick]`` (needs ``cc``; ONNX rows
when onnxruntime is installed).

For each genome — the hand-made crawler gait and the double-pole champion of
``examples/``, and random genomes of 100, 1,000 and 10,000 genes (every gene kind, arities
1 to 6, jumpers; ``bench/interpret.py``'s) — one time step is measured, in one run, as:

- ``interpreter``: :meth:`eantlang.Network.step` on one row (the generated straight-line
  Python): the baseline of the ratios;
- ``kernel``: the compiled numba kernel over a run of steps in one call
  (``eantlang.evaluation.kernel.run_pairs``), per step;
- ``C``: the C export compiled with ``cc -std=c99 -O2``, timed inside a C loop over the
  steps (inputs cycling through 1,024 random rows), per step;
- ``Python``: the Python export's ``Controller.step`` in this process;
- ``ONNX``: one ``InferenceSession.run`` of the ONNX export (inputs and state fed).

Times are the best over ``--repeat`` runs.  The second table gives the code sizes: the C
source, the compiled object's text (``size``), the compile time, the Python module and the
ONNX model.  Ratios are ``interpreter / X``: how many times faster than the interpreter.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import interpret  # noqa: E402  (bench/interpret.py, beside this file)

import eantlang  # noqa: E402
from eantlang.evaluation import kernel  # noqa: E402
from eantlang.export import to_c, to_onnx, to_python  # noqa: E402

_MAIN = """\
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "ctrl.h"

static double rows[1024][ctrl_INPUTS + 1];

int main(int argc, char **argv)
{
    long steps = atol(argv[1]), t;
    int repeat = atoi(argv[2]), k, r;
    unsigned long seed = 12345;
    double best = 1e300, sink = 0.0, out[ctrl_OUTPUTS];
    ctrl_state s;
    struct timespec t0, t1;
    for (t = 0; t < 1024; t++)
        for (k = 0; k < ctrl_INPUTS; k++) {
            seed = seed * 6364136223846793005UL + 1442695040888963407UL;
            rows[t][k] = (double)(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0;
        }
    for (r = 0; r < repeat; r++) {
        ctrl_reset(&s);
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (t = 0; t < steps; t++) {
            ctrl_step(&s, rows[t & 1023], out);
            sink += out[0];
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / steps;
        if (ns < best)
            best = ns;
    }
    printf("%.3f %g\\n", best, sink);
    return 0;
}
"""


def best_of(repeat: int, number: int, fn: Callable[[], object]) -> float:
    """:func:`interpret.best_of` after ten untimed calls (CPython specialises the generated
    code after a few)."""
    return interpret.best_of(repeat, number, fn, warmup=10)


def genomes(quick: bool) -> list[tuple[str, eantlang.Genome]]:
    from interpret import random_genome  # bench/interpret.py's generator

    out = [
        ("crawler gait", eantlang.load(ROOT / "examples" / "crawler_handmade.eant")[0]),
        ("dpole-nv champion", eantlang.load(ROOT / "examples" / "dpole_nv_champion.eant")[0]),
    ]
    rng = np.random.default_rng(0)
    for n in (100, 1_000) if quick else (100, 1_000, 10_000):
        out.append((f"random {n:,}", random_genome(n, rng)))
    return out


def c_step(genome: eantlang.Genome, directory: Path, steps: int, repeat: int) -> dict:
    """The C export's step time (s), inside a C loop; its source size, object text size and
    compile time."""
    header, source = to_c(genome, "ctrl")
    (directory / "ctrl.h").write_text(header, encoding="utf-8")
    (directory / "ctrl.c").write_text(source, encoding="utf-8")
    (directory / "main.c").write_text(_MAIN, encoding="utf-8")
    cc = shutil.which("cc")
    assert cc is not None, "bench/export.py needs a C compiler (cc)"
    flags = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"]
    t0 = time.perf_counter()
    subprocess.run([cc, *flags, "-c", "-o", str(directory / "ctrl.o"), str(directory / "ctrl.c")],
                   check=True)  # fmt: skip
    compile_s = time.perf_counter() - t0
    subprocess.run(
        [cc, "-std=c99", "-O2", "-o", str(directory / "timer"), str(directory / "main.c"),
         str(directory / "ctrl.o"), "-lm"],
        check=True,
    )  # fmt: skip
    done = subprocess.run(
        [str(directory / "timer"), str(steps), str(repeat)],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    text = None
    if shutil.which("size"):
        lines = subprocess.run(
            ["size", str(directory / "ctrl.o")], capture_output=True, text=True
        ).stdout.splitlines()
        text = int(lines[1].split()[0]) if len(lines) > 1 else None
    return {
        "step": float(done.stdout.split()[0]) * 1e-9,
        "source": len(source) + len(header),
        "text": text,
        "compile": compile_s,
    }


def kernel_step(genome: eantlang.Genome, steps: int, repeat: int) -> float:
    """The kernel's time per step over a run of ``steps`` steps in one compiled call."""
    packed = kernel.pack([genome])
    pairs = kernel.flat_weights(packed, [genome.weights[None, :]])
    xs = np.random.default_rng(1).uniform(-1, 1, (steps, 1, len(genome.inputs)))
    kernel.run_pairs(packed, pairs, xs[:10])  # compile or load the kernel
    return best_of(repeat, 1, lambda: kernel.run_pairs(packed, pairs, xs)) / steps


def python_controller(genome: eantlang.Genome, directory: Path):
    path = directory / "ctrl_module.py"
    source = to_python(genome)
    path.write_text(source, encoding="utf-8")
    spec = importlib.util.spec_from_file_location("ctrl_module", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module.Controller(), len(source)


def onnx_session(genome: eantlang.Genome):
    try:
        import onnxruntime as ort
    except ImportError:
        return None, None
    model = to_onnx(genome).SerializeToString()
    sess = ort.InferenceSession(model, providers=["CPUExecutionProvider"])
    return sess, len(model)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per measurement (best)")
    parser.add_argument("--quick", action="store_true", help="smaller genomes, fewer steps")
    args = parser.parse_args(argv)
    repeat = max(1, args.repeat if not args.quick else min(args.repeat, 3))
    print(f"bench/export.py on {platform.processor() or platform.machine()}, "
          f"Python {platform.python_version()}, {os.cpu_count()} cores")  # fmt: skip
    rows = []
    with tempfile.TemporaryDirectory(prefix="eant-bench-export-") as tmp:
        for k, (label, g) in enumerate(genomes(args.quick)):
            directory = Path(tmp) / str(k)
            directory.mkdir()
            x = np.random.default_rng(2).uniform(-1, 1, len(g.inputs))
            xl = x.tolist()
            net = eantlang.Network(g)
            number = max(20, int(2e4 / max(len(g), 1)))
            t_interp = best_of(repeat, number, lambda n=net, v=x: n.step(v))
            steps = max(1000, int(2e6 / max(len(g), 1)))
            t_kernel = kernel_step(g, steps, repeat)
            c = c_step(g, directory, steps * (1 if args.quick else 10), repeat)
            ctrl, py_size = python_controller(g, directory)
            t_python = best_of(repeat, number, lambda c_=ctrl, v=xl: c_.step(v))
            sess, onnx_size = onnx_session(g)
            t_onnx = None
            if sess is not None:
                k_state = sess.get_inputs()[1].shape[0]
                feed = {"inputs": x, "state": np.zeros(k_state)}
                t_onnx = best_of(repeat, number, lambda s=sess, f=feed: s.run(None, f))
            rows.append((label, len(g), t_interp, t_kernel, c, t_python, t_onnx, py_size,
                         onnx_size))  # fmt: skip

    def us(t: float | None) -> str:
        return "-" if t is None else f"{t * 1e6:.3f}"

    def ratio(base: float, t: float | None) -> str:
        return "-" if t is None else f"{base / t:.1f}x"

    print("\n1. one step, microseconds (ratio: interpreter / X, times faster)")
    print(f"{'genome':>18} {'genes':>6} {'interp':>9} {'kernel':>9} {'C':>9} {'Python':>9} "
          f"{'ONNX':>9} {'kernel':>7} {'C':>8} {'Python':>7} {'ONNX':>6}")  # fmt: skip
    for label, n, ti, tk, c, tp, to, _, _ in rows:
        print(f"{label:>18} {n:>6} {us(ti):>9} {us(tk):>9} {us(c['step']):>9} {us(tp):>9} "
              f"{us(to):>9} {ratio(ti, tk):>7} {ratio(ti, c['step']):>8} {ratio(ti, tp):>7} "
              f"{ratio(ti, to):>6}")  # fmt: skip
    print("\n2. code size (bytes) and C compile time (cc -O2, seconds)")
    print(f"{'genome':>18} {'genes':>6} {'C source':>9} {'C text':>8} {'compile':>8} "
          f"{'Python':>8} {'ONNX':>8}")  # fmt: skip
    for label, n, _, _, c, _, _, py_size, onnx_size in rows:
        text = "-" if c["text"] is None else str(c["text"])
        print(f"{label:>18} {n:>6} {c['source']:>9} {text:>8} {c['compile']:>8.2f} "
              f"{py_size:>8} {onnx_size if onnx_size is not None else '-':>8}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
