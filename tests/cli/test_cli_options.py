"""The argument types shared by every command: strict
integers and numbers, bounds stated in --help and enforced as argparse errors, every error
with its command's prefix."""

import pytest

from eantlang.cli import main
from eantlang.cli._options import MAX_STEPS, integer, number, optimum_memory, pair
from eantlang.tasks.crawler import CrawlerParams


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("text", [" 5 ", "5 ", "1_000", "٥", "５", "+5", "5.0", "0x5", "", "1e3"])
def test_integers_are_parsed_strictly(text):
    import argparse

    with pytest.raises(argparse.ArgumentTypeError, match="expected"):
        integer(0)(text)


def test_integer_bounds():
    import argparse

    assert integer(0)("0") == 0 and integer(1, 10)("10") == 10 and integer(0)("007") == 7
    for text in ("-1", "11", "9" * 40):
        with pytest.raises(argparse.ArgumentTypeError):
            integer(0, 10)(text)


@pytest.mark.parametrize("text", ["nan", "inf", "-inf", "1e400", "1_0", " 1", "١", "0x1", "1,"])
def test_numbers_are_finite_and_strict(text):
    import argparse

    with pytest.raises(argparse.ArgumentTypeError):
        number()(text)


def test_numbers_and_pairs():
    assert number()("-2.5e1") == -25.0 and number()(".5") == 0.5 and number()("3.") == 3.0
    assert pair()("75,50") == (75.0, 50.0) and pair()("75.5,-1e1") == (75.5, -10.0)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["evolve", "crawler", "--seed", " 5 "], "argument --seed: expected an integer >= 0"),
        (["evolve", "crawler", "--seed", "1_000"], "argument --seed"),
        (["evolve", "crawler", "--seed", "٣"], "argument --seed"),
        (["evolve", "crawler", "--budget", "-4"], "argument --budget: expected a positive"),
        (["evolve", "crawler", "--target", "1.5"], "argument --target: expected a fraction"),
        (["evolve", "crawler", "--target", "0"], "argument --target: expected a fraction"),
        (["evolve", "crawler", "--delta-max", "-1"], "argument --delta-max: expected a number"),
        (["evolve", "crawler", "--steps", "1000001"], "argument --steps: expected"),
        (["evolve", "crawler", "--theta0", "1,1"], "theta0 must lie in the joint ranges"),
        (["crawl", "--optimum", "--theta0", "1,1"], "theta0 must lie in the joint ranges"),
        (["crawl", "--optimum", "--steps", "10000000"], "argument --steps: expected"),
        (["crawl", "--optimum", "--steps", "100000"], "needs about"),
        (["mutate", "x.eant", "--seed", "1", "--count", "-1"], "argument --count: expected"),
        (["mutate", "x.eant", "--seed", "1", "--count", str(10**20)], "argument --count"),
        (["cross", "a", "b", "--seed", "1.5"], "argument --seed"),
        (["draw", "x.eant", "--dot", "--bogus"], "unrecognized arguments: --bogus"),
        (["crawl", "no-such-file.eant"], "no-such-file.eant: no such file"),
    ],
)
def test_usage_errors_carry_the_command_prefix(capsys, argv, message):
    status, out, err = run(capsys, *argv)
    assert status == 2 and out == ""
    assert err.startswith(f"eant {argv[0]}: error: ") and message in err, err
    assert len(err.splitlines()) == 1


def test_bounds_are_stated_in_help(capsys):
    def help_of(command):
        assert main([command, "--help"]) == 0
        return " ".join(capsys.readouterr().out.split())

    for command in ("crawl", "evolve"):
        assert f"1..{MAX_STEPS:,}" in help_of(command) and "GiB" in help_of(command)
    assert "0..1,000" in help_of("mutate")
    assert "(0, 1]" in help_of("evolve")


def test_the_v_star_table_is_estimated_not_allocated():
    # The default task's table: 51 layers of the 1-degree pose grid, float64.
    assert 51 * 40 * 170 * 8 <= optimum_memory(CrawlerParams()) <= 51 * 42 * 172 * 8


def test_mutate_growth_is_bounded(capsys, examples_dir):
    import time

    began = time.monotonic()
    status, out, err = run(
        capsys,
        "mutate",
        str(examples_dir / "fig5.eant"),
        "--seed",
        "1",
        "--count",
        "1000",
        "--p-m",
        "0.3",
    )
    assert status == 2 and out == "" and "outgrew 20,000 genes" in err
    assert err.startswith("eant mutate: error: ") and len(err.splitlines()) == 1
    assert time.monotonic() - began < 60
