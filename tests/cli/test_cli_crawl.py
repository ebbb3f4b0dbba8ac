"""``eant crawl``: one trial, --json, --optimum, --plot, --animate, bad options."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import eantlang
from eantlang.cli import main
from eantlang.tasks.crawler import CrawlerParams, optimal_velocity, run_trial

HANDMADE = "examples/crawler_handmade.eant"


def crawl(capsys, *argv):
    status = main(["crawl", *argv])
    out, err = capsys.readouterr()
    return status, out, err


def test_prints_the_fitness(capsys):
    status, out, err = crawl(capsys, HANDMADE)
    assert status == 0 and err == ""
    genome = eantlang.load(HANDMADE)[0]
    assert float(out) == run_trial(genome).fitness


def test_json_record(capsys):
    status, out, _ = crawl(capsys, HANDMADE, "--json", "--steps", "12", "--delta-max", "8")
    assert status == 0
    rec = json.loads(out)
    assert set(rec) == {"fitness", "theta1", "theta2", "touch", "x0"}
    for key in ("theta1", "theta2", "touch", "x0"):
        assert len(rec[key]) == 13
    trial = run_trial(eantlang.load(HANDMADE)[0], CrawlerParams(steps=12, delta_max=8))
    assert rec["fitness"] == trial.fitness
    assert rec["theta1"] == trial.theta1.tolist() and rec["x0"] == trial.x0.tolist()
    assert rec["theta1"][:2] == [75.0, 83.0]  # degrees, the first move at 8 degrees
    assert set(rec["touch"]) <= {0, 1}


def test_theta0_option(capsys):
    status, out, _ = crawl(capsys, HANDMADE, "--json", "--theta0", "90,10", "--steps", "3")
    rec = json.loads(out)
    assert status == 0 and rec["theta1"][0] == 90 and rec["theta2"][0] == 10
    assert rec["touch"][0] == 1 and rec["x0"][1] > 0


def test_genome_option(tmp_path, capsys):
    path = tmp_path / "two.eant"
    text = Path(HANDMADE).read_text()
    path.write_text(text + "\ngenome still {\n  N0/1 B=0\n  N1/1 B=0\n}\n")
    assert crawl(capsys, str(path), "--genome", "still")[1].strip() == "0.0"
    status, _, err = crawl(capsys, str(path))
    assert status == 2 and err.count("\n") == 1


def test_optimum(capsys):
    status, out, _ = crawl(capsys, "--optimum")
    assert status == 0 and round(float(out), 4) == 2.2234
    assert float(out) == optimal_velocity()
    status, out, _ = crawl(capsys, "--optimum", "--steps", "20", "--delta-max", "5")
    assert float(out) == optimal_velocity(CrawlerParams(steps=20, delta_max=5))


def test_plot_and_animation_files(tmp_path, capsys):
    png, gif = tmp_path / "w.png", tmp_path / "a.gif"
    status, out, _ = crawl(
        capsys, HANDMADE, "--steps", "4", "--plot", str(png), "--animate", str(gif)
    )
    assert status == 0 and float(out) >= 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from PIL import Image

    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 5


@pytest.mark.parametrize(
    "argv",
    [
        [HANDMADE, "--theta0", "abc"],
        [HANDMADE, "--theta0", "75"],
        [HANDMADE, "--theta0", "75,50,1"],
        [HANDMADE, "--theta0", "100,50"],
        [HANDMADE, "--theta0", "75,nan"],
        [HANDMADE, "--steps", "-3"],
        [HANDMADE, "--steps", "0"],
        [HANDMADE, "--steps", "2.5"],
        [HANDMADE, "--delta-max", "-1"],
        [HANDMADE, "--delta-max", "inf"],
        [HANDMADE, "--plot", "/nonexistent/dir/w.png"],
        [HANDMADE, "--plot", "w.unknownformat"],
        ["--optimum", "--theta0", "50,50"],
        ["--optimum", HANDMADE],
        [],
        ["missing.eant"],
    ],
)
def test_bad_options_one_line_exit_2(capsys, argv):
    status, out, err = crawl(capsys, *argv)
    assert status == 2, err
    assert out == "" and err.count("\n") == 1 and "Traceback" not in err


def test_genome_that_does_not_fit_exits_1(capsys, tmp_path):
    status, out, err = crawl(capsys, "examples/fig5.eant")
    assert status == 1 and out == "" and "'x'" in err and err.count("\n") == 1
    bad = tmp_path / "bad.eant"
    bad.write_text("N0/2 Itheta1\n")
    status, _, err = crawl(capsys, str(bad))
    assert status == 1 and "incomplete" in err
