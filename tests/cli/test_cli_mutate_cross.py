"""Tests of ``eant mutate`` and ``eant cross`` (contract: docs/cli.md)."""

from __future__ import annotations

import io

import pytest

import eantlang
from eantlang.cli import main
from eantlang.operators import OPERATIONS

FIG6 = "examples/fig6_before.eant"
FIG6_AFTER = "examples/fig6_after.eant"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_mutate_prints_a_valid_block_with_the_original_inputs(capsys):
    status, out, err = run(capsys, "mutate", FIG6, "--seed", "1")
    assert status == 0 and err == ""
    assert out.startswith("genome fig6_before {")
    (g,) = eantlang.loads(out)
    before = eantlang.load(FIG6)[0]
    assert eantlang.problems(g) == [] and g.inputs == before.inputs
    assert g != before and set(before.neuron_ids) <= set(g.neuron_ids)


def test_mutate_same_seed_same_output(capsys):
    outs = {run(capsys, "mutate", FIG6, "--seed", "7", "--count", "4")[1] for _ in range(2)}
    assert len(outs) == 1
    other = run(capsys, "mutate", FIG6, "--seed", "8", "--count", "4")[1]
    assert other not in outs


@pytest.mark.parametrize("op", OPERATIONS)
def test_mutate_op(capsys, op):
    status, out, _ = run(capsys, "mutate", FIG6, "--seed", "3", "--op", op)
    assert status == 0
    g = eantlang.loads(out)[0]
    before = eantlang.load(FIG6)[0]
    assert eantlang.problems(g) == []
    if op == "remove-connection":
        assert len(g) == len(before) - 1
    else:
        assert len(g) > len(before)
    kinds = {
        "add-subnetwork": eantlang.Neuron,
        "add-forward": eantlang.ForwardJumper,
        "add-recurrent": eantlang.RecurrentJumper,
        "add-bias": eantlang.Bias,
    }
    if op in kinds:
        count = lambda genome: sum(type(x) is kinds[op] for x in genome)  # noqa: E731
        assert count(g) > count(before)


def test_mutate_count(capsys):
    status, out, _ = run(
        capsys, "mutate", FIG6, "--seed", "0", "--count", "4", "--op", "add-bias", "--p-m", "0"
    )
    assert status == 0
    g = eantlang.loads(out)[0]
    assert sum(type(x) is eantlang.Bias for x in g) == 4  # one per neuron
    # a fifth bias has nowhere to go
    status, out, err = run(
        capsys, "mutate", FIG6, "--seed", "0", "--count", "5", "--op", "add-bias"
    )
    assert status == 1 and out == "" and "already has a bias" in err
    status, out, _ = run(capsys, "mutate", FIG6, "--seed", "0", "--count", "0")
    assert eantlang.loads(out)[0] == eantlang.load(FIG6)[0]


def test_mutate_ids_start_above_the_whole_file(capsys, tmp_path):
    f = tmp_path / "two.eant"
    f.write_text("genome a { N0/1 Ix }\ngenome b { N40/1 Ix }\n")
    argv = ["mutate", str(f), "--genome", "a", "--seed", "0", "--op", "add-subnetwork"]
    status, out, _ = run(capsys, *argv)
    assert status == 0
    assert eantlang.loads(out)[0].neuron_ids == (0, 41)


def test_mutate_anonymous_genome_gets_a_name(capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO("N0/2 Ix Iy\n"))
    status, out, _ = run(capsys, "mutate", "-", "--seed", "0")
    assert status == 0 and out.startswith("genome mutant {\n  inputs x y\n")


def test_mutate_op_that_applies_nowhere(capsys, tmp_path):
    f = tmp_path / "one.eant"
    f.write_text("N0/1 Ix\n")
    status, out, err = run(capsys, "mutate", str(f), "--seed", "0", "--op", "remove-connection")
    assert status == 1 and out == ""
    assert err.count("\n") == 1 and "remove-connection" in err and str(f) in err


def test_mutate_invalid_genome(capsys, tmp_path):
    f = tmp_path / "bad.eant"
    f.write_text("N0/3 Ix JF7\n")
    status, out, err = run(capsys, "mutate", str(f), "--seed", "0")
    assert status == 1 and out == ""
    lines = err.splitlines()
    assert len(lines) == 2
    assert "error[unknown-source]" in err and "error[incomplete]" in err


@pytest.mark.parametrize(
    "argv",
    [
        ["mutate", FIG6],
        ["mutate", FIG6, "--seed", "x"],
        ["mutate", FIG6, "--seed", "-3"],
        ["mutate", FIG6, "--seed", "1", "--op", "grow"],
        ["mutate", FIG6, "--seed", "1", "--count", "-1"],
        ["mutate", FIG6, "--seed", "1", "--p-m", "2"],
        ["mutate", "missing.eant", "--seed", "1"],
        ["mutate", FIG6, "--seed", "1", "--genome", "nope"],
        ["cross", FIG6, "--seed", "1"],
        ["cross", FIG6, "missing.eant", "--seed", "1"],
    ],
)
def test_usage_errors(capsys, argv):
    status, out, err = run(capsys, *argv)
    assert status == 2 and out == "" and err.count("\n") == 1 and "Traceback" not in err


def test_cross_prints_the_union(capsys):
    status, out, err = run(capsys, "cross", FIG6, FIG6_AFTER, "--seed", "5")
    assert status == 0 and err == ""
    (child,) = eantlang.loads(out)
    assert child.name == "fig6_before" and eantlang.problems(child) == []
    n1 = child.neuron_index(1)
    assert child.genes[n1].arity == 3  # N3, Iy and JR1
    assert out == run(capsys, "cross", FIG6, FIG6_AFTER, "--seed", "5")[1]


def test_cross_with_itself(capsys):
    status, out, _ = run(capsys, "cross", FIG6, FIG6, "--seed", "5")
    assert status == 0 and eantlang.loads(out)[0] == eantlang.load(FIG6)[0]


def test_cross_picks_blocks(capsys, tmp_path):
    f = tmp_path / "pop.eant"
    f.write_text("genome p { N0/2 Ix Iy }\ngenome q { N0/3 Ix Iy N1/1 Iz }\n")
    argv = ["cross", str(f), str(f), "--seed", "0", "--genome-a", "p", "--genome-b", "q"]
    status, out, _ = run(capsys, *argv)
    assert status == 0
    child = eantlang.loads(out)[0]
    assert child.neuron_ids == (0, 1) and child.inputs == ("x", "y", "z")


@pytest.mark.parametrize("command", ["mutate", "cross"])
def test_a_file_of_several_genomes_asks_for_genome(capsys, tmp_path, command):
    f = tmp_path / "pop.eant"
    f.write_text("genome p { N0/2 Ix Iy }\ngenome q { N0/3 Ix Iy N1/1 Iz }\n")
    files = [str(f)] * (2 if command == "cross" else 1)
    status, out, err = run(capsys, command, *files, "--seed", "0")
    assert status == 2 and out == ""
    hint = "holds 2 genomes (p, q); pick one with --genome NAME"
    assert err == f"eant {command}: error: {f}: {hint}\n"


def test_cross_not_of_one_lineage(capsys, tmp_path):
    a = tmp_path / "a.eant"
    b = tmp_path / "b.eant"
    a.write_text("N0/2 N1/1 Ix N2/1 Iy\n")
    b.write_text("N0/1 N2/1 N1/1 Ix\n")
    status, out, err = run(capsys, "cross", str(a), str(b), "--seed", "0")
    assert status == 1 and out == ""
    assert err.count("\n") == 1 and "not of one lineage" in err and "N1" in err


def test_cross_anonymous_child_and_invalid_parent(capsys, tmp_path):
    a = tmp_path / "a.eant"
    a.write_text("N0/1 Ix\n")
    status, out, _ = run(capsys, "cross", str(a), str(a), "--seed", "0")
    assert status == 0 and out.startswith("genome child {")
    bad = tmp_path / "bad.eant"
    bad.write_text("N0/1 Ix Iy\n")
    status, out, err = run(capsys, "cross", str(a), str(bad), "--seed", "0")
    assert status == 1 and out == "" and "error[orphan]" in err


def test_cross_siblings_mutated_in_separate_runs(capsys, tmp_path):
    # Each `eant mutate` numbers new neurons from the file's highest id + 1: siblings of
    # separate runs share ids for different neurons, and `eant cross` must still work.
    children = []
    for seed in (0, 3):
        status, out, _ = run(capsys, "mutate", "examples/fig5.eant", "--seed", str(seed))
        assert status == 0
        path = tmp_path / f"m{seed}.eant"
        path.write_text(out)
        children.append(str(path))
    status, out, err = run(capsys, "cross", *children, "--seed", "0")
    assert status == 0, err
    child = eantlang.parse(out)
    assert eantlang.problems(child) == []
    assert len(set(child.neuron_ids)) >= 6
