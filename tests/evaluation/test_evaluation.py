"""The evaluation on hand-computed cases: figure 5, each gene kind, each activation, errors."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from eantlang import EantError, GenomeValidationError, InputError, load, parse
from eantlang.evaluation import Network, WeightsError, activation_function, evaluate_reference
from eantlang.model import Genome, Neuron

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def fig5() -> Genome:
    return load(EXAMPLES / "fig5.eant")[0]


def all_paths(genome: Genome, xs: list[list[float]]) -> list[np.ndarray]:
    """The outputs over ``xs`` by every implementation, each of shape (T, n_out)."""
    ref = evaluate_reference(genome, xs)
    net = Network(genome)
    one = np.stack([net.step(x) for x in xs])
    batched = Network(genome).run(np.asarray(xs, dtype=float)[:, None, :])[:, 0, :]
    pop = Network(genome, weights=genome.weights[None, :]).run(xs)[:, 0, :]
    return [ref, one, batched, pop]


# -- figure 5 ----------------------------------------------------------------------------------


def test_fig5_worked_example_every_path():
    for out in all_paths(fig5(), [[1.0, 1.0], [1.0, 1.0]]):
        assert out.shape == (2, 1)
        np.testing.assert_allclose(out[:, 0], [0.654, 0.68016], rtol=0, atol=1e-12)


def test_fig5_by_hand_third_step_and_other_inputs():
    # x=2, y=-1: N3 = 0.2 - 0.4 = -0.2; N1 = -0.18 - 0.5 = -0.68;
    # N2 = -0.06 + 1.4 - 0.8 + 0.2*o0_prev; N0 = 0.8*N1 + 0.2*N2; out = 0.6*N0.
    o_prev = 0.0
    expected = []
    for _ in range(3):
        n2 = -0.2 * 0.3 + 2 * 0.7 - 0.8 + 0.2 * o_prev
        o0 = 0.8 * -0.68 + 0.2 * n2
        expected.append(0.6 * o0)
        o_prev = o0
    for out in all_paths(fig5(), [[2.0, -1.0]] * 3):
        np.testing.assert_allclose(out[:, 0], expected, rtol=1e-12, atol=1e-12)


def test_fig5_reset_restores_first_step():
    net = Network(fig5())
    first = net.step([1, 1])
    net.step([1, 1])
    net.reset()
    np.testing.assert_array_equal(net.step([1, 1]), first)


def test_run_continues_unless_reset():
    net = Network(fig5())
    a = net.run([[1, 1]])
    b = net.run([[1, 1]])
    c = net.run([[1, 1]], reset=True)
    assert a[0, 0] == pytest.approx(0.654, abs=1e-12)
    assert b[0, 0] == pytest.approx(0.68016, abs=1e-12)
    np.testing.assert_array_equal(a, c)


# -- gene kinds and activations -------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "s", "expected"),
    [
        ("linear", -2.5, -2.5),
        ("sigmoid", 0.0, 0.5),
        ("sigmoid", 2.0, 1 / (1 + math.exp(-2.0))),
        ("sigmoid", -3.0, 1 / (1 + math.exp(3.0))),
        ("sigmoid", -1e6, 0.0),
        ("sigmoid", 1e6, 1.0),
        ("tanh", 0.7, math.tanh(0.7)),
        ("relu", -1.5, 0.0),
        ("relu", 1.5, 1.5),
        ("gauss", 0.0, 1.0),
        ("gauss", 1.5, math.exp(-2.25)),
        ("gauss", 1e200, 0.0),
    ],
)
def test_each_activation_on_every_path(name, s, expected):
    # N0/1:<act> Ix: o = g(x); output = o * 1.
    g = parse(f"N0/1:{name} Ix")
    for out in all_paths(g, [[s]]):
        assert out[0, 0] == pytest.approx(expected, rel=1e-12, abs=1e-300)
    assert activation_function(name)(s) == pytest.approx(expected, rel=1e-12, abs=1e-300)


def test_default_activation_and_own_activation():
    g = parse("genome g {\n inputs x\n activation tanh\n N0/2 N1/1:linear=2 Ix=3 Ix=0.5\n}")
    x = 0.2
    expected = math.tanh(2 * (3 * x) + 0.5 * x)
    for out in all_paths(g, [[x]]):
        assert out[0, 0] == pytest.approx(expected, rel=1e-12)


def test_bias_input_weights_and_output_weight():
    g = parse("N0/3=-2 B=0.25 Ia=3 Ib=-1")
    for out in all_paths(g, [[1.0, 4.0]]):
        assert out[0, 0] == pytest.approx(-2 * (0.25 + 3 - 4), rel=1e-12)


def test_forward_jumper_uses_jumper_weight_not_source_weight():
    # N1 = 2x (weight 10 on its own link to N0); JF1=0.5 reads o(N1) * 0.5.
    g = parse("N0/2 N3/1 N1/1=10 Ix=2 JF1=0.5")
    x = 1.5
    n1 = 2 * x
    expected = 10 * n1 + 0.5 * n1  # N3 = N1*10 ... N0 = N3 + JF
    for out in all_paths(g, [[x]]):
        assert out[0, 0] == pytest.approx(expected, rel=1e-12)


def test_recurrent_jumper_reads_previous_output_before_weight():
    # Self-recurrent output neuron with weight 3: o_t = x_t + 0.5 o_{t-1}; output = 3 o_t.
    g = parse("N0/2=3 Ix JR0=0.5")
    xs = [[1.0], [2.0], [-1.0], [0.0]]
    o, expected = 0.0, []
    for (x,) in xs:
        o = x + 0.5 * o
        expected.append(3 * o)
    for out in all_paths(g, xs):
        np.testing.assert_allclose(out[:, 0], expected, rtol=1e-12, atol=1e-12)


def test_recurrent_jumper_to_a_neuron_computed_later_in_the_step():
    # JR2 sits in N1, shallower than N2... read the previous step regardless of order.
    g = parse("N0/2 N1/2 Ix JR2 N2/1 Ix=2")
    xs = [[1.0], [3.0], [5.0]]
    prev2, expected = 0.0, []
    for (x,) in xs:
        n1 = x + prev2
        n2 = 2 * x
        expected.append(n1 + n2)
        prev2 = n2
    for out in all_paths(g, xs):
        np.testing.assert_allclose(out[:, 0], expected, rtol=1e-12, atol=1e-12)


def test_several_outputs_in_order_and_nested_forward_jumpers():
    # JF1's sub-genome holds JF3, so the reference re-evaluates a jumper inside a jumper.
    # x=4: N3 = 8, N2 = 8, N1 = N2 + 3 N3 = 32, N0 = N1 + 0.5 N1 = 48; N5 = -N1, out = 2 N5.
    g = parse("N0/2 N1/2 N2/1 N3/1 Ix=2 JF3=3 JF1=0.5 N5/1=2 JF1=-1")
    for out in all_paths(g, [[4.0]]):
        np.testing.assert_allclose(out[0], [48.0, -64.0], rtol=1e-12)
    assert Network(g).n_outputs == 2


def test_declared_but_unused_inputs_are_fed_in_header_order():
    g = parse("genome g {\n inputs a b c\n N0/1 Ic=2\n}")
    net = Network(g)
    assert net.inputs == ("a", "b", "c")
    assert net.n_inputs == 3
    assert net.step([100.0, 200.0, 1.5])[0] == pytest.approx(3.0)
    assert net.step({"c": 1.5, "a": 0, "b": 0})[0] == pytest.approx(3.0)


def test_no_inputs_at_all():
    g = parse("N0/1 B=0.75")
    net = Network(g)
    assert net.n_inputs == 0
    assert net.step([])[0] == pytest.approx(0.75)
    assert net.run([[], []]).shape == (2, 1)
    assert evaluate_reference(g, [[]])[0, 0] == pytest.approx(0.75)


# -- batches, mappings and populations ---------------------------------------------------------


def test_batch_rows_keep_their_own_state():
    g = parse("N0/2 Ix JR0=0.5")
    net = Network(g)
    xs = np.array([[[1.0], [2.0]], [[1.0], [0.0]]])  # T=2, B=2
    out = net.run(xs)
    assert out.shape == (2, 2, 1)
    np.testing.assert_allclose(out[:, :, 0], [[1.0, 2.0], [1.5, 1.0]])


def test_mapping_batch_and_scalar_broadcast():
    g = parse("N0/2 Ix Iy=10")
    net = Network(g)
    out = net.step({"x": np.array([1.0, 2.0, 3.0]), "y": 1.0})
    np.testing.assert_allclose(out[:, 0], [11.0, 12.0, 13.0])


def test_population_rows_use_their_weights():
    g = fig5()
    w = np.stack([g.weights, g.weights * 2, -g.weights])
    pop = Network(g, weights=w)
    assert pop.population == 3
    out = pop.run([[1, 1], [0.5, -1], [2, 0]])
    for p in range(3):
        single = Network(g.with_weights(w[p])).run([[1, 1], [0.5, -1], [2, 0]])
        np.testing.assert_allclose(out[:, p, :], single, rtol=1e-12, atol=1e-12)
    # A 1-d weight vector is just one network with those weights.
    one = Network(g, weights=g.weights * 2)
    assert one.population is None
    np.testing.assert_allclose(one.step([1, 1]), out[0, 1], rtol=1e-12)


def test_population_accepts_one_row_per_weight_vector():
    g = parse("N0/1 Ix")
    pop = Network(g, weights=[[1.0, 2.0], [1.0, -1.0]])
    np.testing.assert_allclose(pop.step([[1.0], [3.0]])[:, 0], [2.0, -3.0])
    with pytest.raises(InputError, match="2 weight vectors"):
        pop.step([[1.0], [2.0], [3.0]])


# -- errors ------------------------------------------------------------------------------------


def test_invalid_genome_is_refused():
    g = parse("N0/2 Ix")  # incomplete
    with pytest.raises(GenomeValidationError):
        Network(g)
    with pytest.raises(GenomeValidationError):
        evaluate_reference(g, [[1.0]])


@pytest.mark.parametrize(
    ("x", "match"),
    [
        ([1.0], "expected 2 input values"),
        ([1.0, 2.0, 3.0], "expected 2 input values"),
        ([[1.0, 2.0, 3.0]], "rows of 2"),
        (np.zeros((1, 1, 2)), "shape"),
        (["a", "b"], "numbers"),
        ({"x": 1.0}, "missing value.*'y'"),
        ({"x": 1.0, "y": 2.0, "z": 3.0}, "unknown input 'z'"),
        ({"x": [1.0, 2.0], "y": [1.0, 2.0, 3.0]}, "differ in length"),
        ({"x": "a", "y": 1.0}, "'x' must be a number"),
    ],
)
def test_bad_inputs_raise_input_error(x, match):
    net = Network(fig5())
    with pytest.raises(InputError, match=match) as info:
        net.step(x)
    assert isinstance(info.value, EantError)


def test_bad_sequences_raise_input_error():
    net = Network(fig5())
    with pytest.raises(InputError, match="per row"):
        net.run([[1.0, 2.0, 3.0]])
    with pytest.raises(InputError, match="shape"):
        net.run([1.0, 2.0])
    with pytest.raises(InputError, match="step 1"):
        net.run([{"x": 1, "y": 1}, {"x": 1}])
    with pytest.raises(InputError, match="step 0: expected 2"):
        evaluate_reference(fig5(), [[1.0]])


def test_changing_the_number_of_rows_needs_a_reset():
    net = Network(fig5())
    net.step(np.ones((3, 2)))
    with pytest.raises(InputError, match="reset"):
        net.step(np.ones((4, 2)))
    with pytest.raises(InputError, match="reset"):
        net.step(np.ones(2))
    net.reset()
    assert net.step(np.ones(2)).shape == (1,)
    # Without recurrent jumpers there is no state to mix up.
    free = Network(parse("N0/1 Ix"))
    free.step(np.ones((3, 1)))
    assert free.step(np.ones((4, 1))).shape == (4, 1)


@pytest.mark.parametrize(
    "weights",
    [np.ones(3), np.ones((2, 3)), np.ones((0, 12)), [[1.0] * 11 + [float("nan")]], "abc"],
)
def test_bad_weights(weights):
    with pytest.raises(WeightsError):
        Network(fig5(), weights=weights)


def test_network_needs_a_genome():
    with pytest.raises(TypeError, match="Genome"):
        Network("N0/1 Ix")  # type: ignore[arg-type]


# -- numerics ------------------------------------------------------------------------------------


def _no_warnings(fn):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return fn()


@pytest.mark.parametrize("act", ["sigmoid", "tanh", "gauss", "relu", "linear"])
def test_huge_finite_inputs_give_no_warning_and_no_nan(act):
    g = parse(f"N0/2:{act} N1/2:{act}=3 Ix=1e5 Iy=-1e5 Ix=-7")
    xs = [[1e300, -1e300], [-1e300, 1e300], [1e10, 3.0]]
    for out in _no_warnings(lambda g=g: all_paths(g, xs)):
        if act != "linear":
            assert not np.isnan(out).any()
    # Bounded activations stay in range.
    if act in ("sigmoid", "tanh", "gauss"):
        out = Network(g).run(xs)
        assert np.all(np.abs(out) <= 7 * 1e300 + 3)


def test_sigmoid_extremes_exact():
    g = parse("N0/1:sigmoid Ix")
    out = _no_warnings(lambda: Network(g).run(np.array([[1e308], [-1e308], [800.0], [-800.0]])))
    np.testing.assert_array_equal(out[:, 0], [1.0, 0.0, 1.0, 0.0])


@pytest.mark.parametrize("act", ["sigmoid", "tanh", "gauss", "relu", "linear"])
def test_nan_inputs_propagate(act):
    g = parse(f"N0/2:{act} Ix Iy")
    for out in _no_warnings(lambda g=g: all_paths(g, [[float("nan"), 1.0], [1.0, 1.0]])):
        assert math.isnan(out[0, 0])
        assert not math.isnan(out[1, 0])


def test_nan_flows_through_recurrent_state():
    g = parse("N0/2:sigmoid Ix JR0")
    for out in _no_warnings(lambda: all_paths(g, [[float("nan")], [1.0]])):
        assert math.isnan(out[0, 0]) and math.isnan(out[1, 0])


@pytest.mark.parametrize(
    ("act", "x", "expected"),
    [
        ("sigmoid", math.inf, 1.0),
        ("sigmoid", -math.inf, 0.0),
        ("tanh", -math.inf, -1.0),
        ("gauss", math.inf, 0.0),
        ("relu", -math.inf, 0.0),
        ("relu", math.inf, math.inf),
        ("linear", math.inf, math.inf),
    ],
)
def test_infinite_inputs_follow_ieee(act, x, expected):
    g = parse(f"N0/1:{act} Ix")
    for out in _no_warnings(lambda g=g: all_paths(g, [[x]])):
        assert out[0, 0] == expected


def test_infinity_times_zero_weight_is_nan():
    g = parse("N0/1:sigmoid Ix=0")
    for out in _no_warnings(lambda: all_paths(g, [[math.inf]])):
        assert math.isnan(out[0, 0])


def test_outputs_are_float64_and_fresh_arrays():
    net = Network(fig5())
    a = net.step(np.ones(2, dtype=np.float32))
    assert a.dtype == np.float64
    b = net.step([1, 1])
    assert a[0] != b[0]


def test_generated_code_contains_no_text_from_the_file():
    # Input names and genome name never reach the generated source: only indices.
    g = parse("genome evil {\n inputs __import__ os\n N0/2 I__import__ Ios=2\n}")
    assert isinstance(g.genes[0], Neuron)
    net = Network(g)
    assert net.step([1.0, 2.0])[0] == pytest.approx(5.0)
    from eantlang.evaluation.codegen import step_source
    from eantlang.evaluation.plan import Plan

    src = step_source(Plan(g), [x.weight for x in g.genes], 2)
    assert "import" not in src and "os" not in src.replace("pos", "")


def test_batched_infinite_input_does_not_leak_into_other_neurons():
    # N1 reads only x, N2 only y: an infinite x must not make N2 NaN (0 * inf) in the batch.
    g = parse("N0/2 N1/1:tanh Ix N2/1:tanh Iy")
    rows = np.array([[math.inf, 0.5], [1.0, 0.5], [math.nan, -0.5]])
    out = _no_warnings(lambda: Network(g).step(rows))
    expected = [Network(g).step(r)[0] for r in rows]
    np.testing.assert_allclose(out[:, 0], expected, rtol=1e-12, equal_nan=True)
    assert out[0, 0] == pytest.approx(1.0 + math.tanh(0.5))
    assert math.isnan(out[2, 0])


def test_layer_of_a_batch_matches_one_by_one():
    # A level reading every input: each row of the batch as the reference computes it.
    g = parse(
        "N0/4:sigmoid N1/4:tanh=0.5 Ia=0.3 Ib=-0.2 Ic=0.9 B=0.1 "
        "N2/4:relu=-1.5 Ia=1.1 Ib=0.4 Ic=-0.7 B=-0.3 JF1=2 B=0.05"
    )
    rng = np.random.default_rng(3)
    xs = rng.normal(size=(6, 5, 3))  # T=6, B=5
    batched = Network(g).run(xs)
    for b in range(5):
        np.testing.assert_allclose(batched[:, b], evaluate_reference(g, xs[:, b]), rtol=1e-12)


def test_a_batch_sums_left_to_right_as_one_row_does():
    # merging the two reads of x into one weight (a matrix product) gives 1;
    # the contract's left-to-right sum gives (-1e300 + 1) + 1e300 = 0, in a batch as alone.
    g = parse("genome {\n  inputs x y\n  N0/3 Ix=-1 Iy Ix\n}")
    one = Network(g).step([1e300, 1.0])
    two = Network(g).step(np.array([[1e300, 1.0], [1e300, 1.0]]))
    assert one.tolist() == [0.0]
    assert two.tolist() == [[0.0], [0.0]]
    assert evaluate_reference(g, [[1e300, 1.0]]).tolist() == [[0.0]]


def test_every_row_of_a_batch_has_the_bits_of_one_row():
    # Linear and relu neurons use no vectorised libm function: the batch is bit-exact.
    g = parse(
        "genome {\n  inputs a b c\n  N0/4:relu N1/5 Ia=0.3 Ib=-0.2 Ia=1e-17 Ic=0.9 B=0.1 "
        "N2/4:relu=-1.5 Ia=1.1 Ib=0.4 Ic=-0.7 B=-0.3 JF1=2 JR0=0.5\n}"
    )
    xs = np.random.default_rng(5).normal(size=(4, 7, 3)) * 1e8
    batched = Network(g).run(xs)
    for b in range(7):
        assert batched[:, b].tolist() == Network(g).run(xs[:, b]).tolist()
