"""bench/control.py: every method on one environment with a tiny budget, the same episode
budget for each, its rows and EANT's champions beside them."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench import control  # noqa: E402


def test_an_environment_with_its_arguments_is_parsed():
    assert control.parse_env("Swimmer-v5") == ("Swimmer-v5", {})
    assert control.parse_env("LunarLander-v3:continuous=true,gravity=-9.5") == (
        "LunarLander-v3",
        {"continuous": True, "gravity": -9.5},
    )
    with pytest.raises(SystemExit, match="expected key=value"):
        control.parse_env("LunarLander-v3:continuous")


def test_every_method_runs_on_the_same_budget_and_writes_its_rows(tmp_path):
    pytest.importorskip("neat", reason="needs neat-python (the bench extra)")
    out = tmp_path / "control.json"
    argv = ["--envs", "CartPole-v1:sutton_barto_reward=false", "--budget", "20"]
    argv += ["--seeds", "1", "--episodes", "2", "--out", str(out)]
    assert control.main(argv) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["method"] for r in rows] == list(control.METHODS)
    for row in rows:
        assert {"env", "method", "seed", "episodes", "test_mean"} <= set(row)
        assert row["seed"] == 0 and 0 < row["episodes"] <= 20
        assert row["solved"] or row["episodes"] in (20, 18)  # whole trials of 2 episodes
        assert row["test_mean"] >= 8.0  # CartPole's return: at least 8 steps up
    champions = sorted(p.name for p in tmp_path.glob("*.eant"))
    name = "CartPole-v1_sutton_barto_reward-false"
    assert champions == [f"{name}.0.eant", f"{name}.0.eant2.eant"]
    # A second call finds every row done and runs nothing.
    before = out.read_text()
    assert control.main(argv) == 0 and out.read_text() == before


def _rows(path: Path) -> list[dict]:
    return [
        {k: v for k, v in r.items() if k != "seconds"} for r in json.loads(path.read_text())["rows"]
    ]


def test_rows_do_not_depend_on_the_jobs_and_keep_their_order(tmp_path):
    argv = ["--envs", "CartPole-v1", "--methods", "eant", "cmaes", "random", "--budget", "30"]
    argv += ["--seeds", "2", "--first", "1000", "--episodes", "3"]
    assert control.main([*argv, "--out", str(tmp_path / "one" / "c.json")]) == 0
    assert control.main([*argv, "--jobs", "2", "--out", str(tmp_path / "two" / "c.json")]) == 0
    one, two = _rows(tmp_path / "one" / "c.json"), _rows(tmp_path / "two" / "c.json")
    assert one == two
    assert [(r["method"], r["seed"]) for r in one] == [
        (m, s) for m in ("eant", "cmaes", "random") for s in (1000, 1001)
    ]
    for r in one:  # the learning curve: episodes so far rising, the best so far rising
        xs, fs = [p[0] for p in r["curve"]], [p[1] for p in r["curve"]]
        assert xs == sorted(xs) and fs == sorted(fs) and xs[-1] <= 30
        assert fs[-1] == pytest.approx(r["train_best"])
    assert json.loads((tmp_path / "one" / "c.json").read_text())["protocol"]["seeds"] == [
        1000,
        1001,
    ]


def test_settings_reach_their_method_and_are_recorded(tmp_path):
    out = tmp_path / "c.json"
    argv = ["--envs", "CartPole-v1", "--methods", "cmaes", "--budget", "40", "--seeds", "1"]
    argv += ["--episodes", "2", "--out", str(out)]
    assert control.main([*argv, "--set", "cmaes.sigma0=0.001"]) == 0
    small = json.loads(out.read_text())
    assert small["protocol"]["settings"] == {"CartPole-v1": {"cmaes": {"sigma0": 0.001}}}
    out.unlink()
    assert control.main(argv) == 0
    assert json.loads(out.read_text())["rows"][0]["train_best"] != small["rows"][0]["train_best"]
    tuned = tmp_path / "tuned.json"
    tuned.write_text(json.dumps({"CartPole-v1": {"cmaes": {"sigma0": 0.001}}}))
    out.unlink()
    assert control.main([*argv, "--tuned", str(tuned)]) == 0
    # The same run as with --set: the file's settings reach the method.
    assert _rows(out) == [{k: v for k, v in r.items() if k != "seconds"} for r in small["rows"]]
    tuned.write_text(json.dumps({"Swimmer-v5": {}}))
    with pytest.raises(SystemExit, match="not in --envs"):
        control.main([*argv, "--tuned", str(tuned)])
    out.unlink()
    for bad, words in (
        (["--set", "eant.bogus=1"], "unexpected keyword argument 'bogus'"),
        (["--set", "random.sigma0=1"], "not 'sigma0'"),
        (["--set", "eant.sigma0=-1"], "sigma0"),
    ):
        with pytest.raises(SystemExit, match=words):  # before any run: no file written
            control.main([*argv, "--methods", "eant", "random", *bad])
        assert not out.exists()
    tuned.write_text("{bad")
    with pytest.raises(SystemExit, match="--tuned"):
        control.main([*argv, "--tuned", str(tuned)])
    with pytest.raises(SystemExit, match=r"METHOD\.KEY=VALUE"):
        control.parse_sets(["bogus.scale=1"])
    with pytest.raises(SystemExit, match=r"METHOD\.KEY=VALUE"):
        control.parse_sets(["random=1"])


def test_a_fraction_of_each_budget_in_whole_trials():
    class Args:
        envs = ("LunarLander-v3:continuous=true", "Swimmer-v5")
        budget = episodes = None
        fraction = 0.5

    plan = control._plan(Args())
    assert plan["LunarLander-v3:continuous=true"] == (control.PLAN[Args.envs[0]][0] // 2, 5)
    assert plan["Swimmer-v5"] == (control.PLAN["Swimmer-v5"][0] // 2, 1)


def test_the_table_and_the_curves_of_a_rows_file(tmp_path, capsys):
    rows = []
    for seed, (mean, episodes) in enumerate([(500.0, 40), (300.0, 90)]):
        rows.append(
            {
                "env": "CartPole-v1",
                "method": "eant",
                "seed": seed,
                "episodes": episodes,
                "test_mean": mean,
                "curve": [[10, 100.0], [episodes, mean]],
            }
        )
    path = tmp_path / "rows.json"
    path.write_text(json.dumps({"protocol": {}, "rows": rows}))
    assert control.main(["--table", str(path)]) == 0
    line = capsys.readouterr().out.splitlines()[2]
    # CartPole-v1's threshold is 475: one of the two runs reached it, after 40 episodes.
    assert line == "| CartPole-v1 | eant | 400.0 | 141.4 | 300.0 – 500.0 | 1/2 | 40 |"
    png = tmp_path / "curves.png"
    assert control.main(["--plot", str(png), str(path)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
