"""The ONNX export: a model that passes ``onnx.checker`` and that onnxruntime runs step by
step, the state fed back, to the interpreter's outputs within 1e-6 relative (the runtime's
own ``exp``/``tanh``/``sigmoid`` differ from fpmath's in the last bits)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from export_harness import interpreter, largest_relative, random_inputs
from hypothesis import HealthCheck, given, settings
from test_export_bits import SHIPPED

import eantlang
from eantlang.export import to_onnx
from eantlang.testing.strategies import genomes

onnx = pytest.importorskip("onnx")
ort = pytest.importorskip("onnxruntime")

TOLERANCE = 1e-6


def session(genome, **options):
    model = to_onnx(genome, **options)
    onnx.checker.check_model(model, full_check=True)
    return ort.InferenceSession(model.SerializeToString(), providers=["CPUExecutionProvider"])


def run_free(genome, xs: np.ndarray) -> np.ndarray:
    """The model over the steps ``xs``, its ``next_state`` fed back as ``state``."""
    sess = session(genome)
    k = sess.get_inputs()[1].shape[0]
    state = np.zeros(k)
    outs = []
    for x in xs:
        out, state = sess.run(None, {"inputs": np.asarray(x, dtype=np.float64), "state": state})
        outs.append(out)
    return np.array(outs).reshape(len(xs), genome.n_outputs)


def test_the_graph_signature():
    (g,) = eantlang.load("examples/fig5.eant")
    sess = session(g)
    ins = {i.name: (i.type, i.shape) for i in sess.get_inputs()}
    outs = {o.name: (o.type, o.shape) for o in sess.get_outputs()}
    assert ins == {"inputs": ("tensor(double)", [2]), "state": ("tensor(double)", [1])}
    assert outs == {"outputs": ("tensor(double)", [1]), "next_state": ("tensor(double)", [1])}
    model = to_onnx(g)
    assert model.graph.name == "fig5"
    props = {p.key: p.value for p in model.metadata_props}
    assert props["inputs"] == "x,y" and props["recurrent"] == "N0"
    # The worked example of the paper's figure 5: 0.654, then 0.68016.
    assert np.allclose(run_free(g, np.ones((2, 2))).ravel(), [0.654, 0.68016], rtol=1e-15)


def test_no_state_and_no_inputs():
    g = eantlang.parse("N0/2:tanh B=0.5 N1/1:sigmoid B=-1\nN2/1 B=3")
    sess = session(g)
    assert [i.shape for i in sess.get_inputs()] == [[0], [0]]
    out, nxt = sess.run(None, {"inputs": np.zeros(0), "state": np.zeros(0)})
    assert nxt.shape == (0,)
    ref = interpreter(g, np.zeros((1, 0)))[0]
    assert largest_relative(out, ref) <= TOLERANCE


def test_shipped_genomes_within_tolerance():
    worst = 0.0
    for seed, g in enumerate(SHIPPED):
        xs = random_inputs(len(g.inputs), 1000, seed)
        diff = largest_relative(run_free(g, xs), interpreter(g, xs))
        assert diff <= TOLERANCE, (g.name, diff)
        worst = max(worst, diff)
    print(f"largest relative difference: {worst:.3g}")


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(genomes(max_neurons=10, max_depth=4, max_arity=5, max_outputs=3))
def test_drawn_genomes_step_by_step(g):
    # Each step is fed the interpreter's own state, so that a chaotic recurrent network
    # (a gauss neuron reading itself) cannot blow a last-bit difference up over the steps:
    # the model's outputs and next state are compared one step at a time.
    from eantlang.evaluation.plan import Plan

    sess = session(g)
    net = eantlang.Network(g)
    n_rec = len(Plan(g).recurrent)
    xs = random_inputs(len(g.inputs), 200, 11)
    for x in xs:
        state = np.array(net._r if n_rec else (), dtype=np.float64)
        ref = net.step(x)
        out, nxt = sess.run(None, {"inputs": x, "state": state})
        assert largest_relative(out, ref) <= TOLERANCE, str(g)
        assert largest_relative(nxt, np.array(net._r if n_rec else ())) <= TOLERANCE


def test_export_without_onnx_says_which_extra(tmp_path):
    # onnx blocked as if it were not installed: the CLI says how to install it in one line.
    code = (
        "import sys; sys.modules['onnx'] = None\n"
        "from eantlang.cli import main\n"
        f"sys.exit(main(['export', 'examples/xor.eant', '--to', 'onnx', '-o', "
        f"{str(tmp_path / 'x.onnx')!r}]))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr.count("\n") == 1
    assert "pip install 'eantlang[onnx]'" in done.stderr
    assert not (tmp_path / "x.onnx").exists()
    # The Python API raises OnnxMissingError, an ImportError, saying the same.
    code = (
        "import sys; sys.modules['onnx'] = None\n"
        "import eantlang\n"
        "from eantlang.export import OnnxMissingError, to_onnx\n"
        "try:\n"
        "    to_onnx(eantlang.load('examples/xor.eant')[0])\n"
        "except OnnxMissingError as exc:\n"
        "    assert isinstance(exc, ImportError)\n"
        "    print(exc)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "pip install 'eantlang[onnx]'" in done.stdout
