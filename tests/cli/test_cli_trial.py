"""``eant trial TASK FILE``: one trial on any task; the double pole's JSON record, the
generalisation test, starts, steps, animation, errors and exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import eantlang
from eantlang.cli import main
from eantlang.tasks.crawler import run_trial as crawler_trial
from eantlang.tasks.dpole import generalization_starts, reference, run_trial

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
LINEAR = str(EXAMPLES / "dpole_linear.eant")
NV = str(EXAMPLES / "dpole_nv_champion.eant")


def trial(capsys, *argv):
    status = main(["trial", *argv])
    out, err = capsys.readouterr()
    return status, out, err


def test_dpole_prints_the_fitness(capsys):
    status, out, err = trial(capsys, "dpole", LINEAR)
    assert status == 0 and err == "" and float(out) == 100_000.0


def test_dpole_json_record(capsys):
    status, out, _ = trial(capsys, "dpole", LINEAR, "--json", "--steps", "5")
    assert status == 0
    rec = json.loads(out)
    assert set(rec) == {"fitness", "balanced", "states"}
    assert rec["balanced"] == 5 and rec["fitness"] == 5.0 and len(rec["states"]) == 6
    assert rec["states"][0] == [0.0, 0.0, 0.07, 0.0, 0.0, 0.0]


def test_failing_state_last_and_start(capsys):
    status, out, _ = trial(capsys, "dpole-nv", NV, "--json", "--start", "0.1,0.2,-0.03,0.04")
    rec = json.loads(out)
    assert status == 0 and rec["states"][0] == [0.1, 0.2, -0.03, 0.04, 0.0, 0.0]
    assert rec["balanced"] == 1000 and len(rec["states"]) == 1001
    status, out, _ = trial(capsys, "dpole", LINEAR, "--json", "--start", "0,0,0.5,0,0.3,1")
    rec = json.loads(out)
    t = rec["balanced"]
    assert len(rec["states"]) == t + 2 and reference.failed(rec["states"][-1])
    assert not reference.failed(rec["states"][-2])
    assert rec["fitness"] == float(t)


def test_dpole_nv_damping_fitness(capsys):
    status, out, _ = trial(capsys, "dpole-nv", NV)
    want = run_trial(eantlang.load(NV)[0], velocities=False)
    assert status == 0 and float(out) == want.fitness


def test_generalization(capsys):
    status, out, _ = trial(capsys, "dpole-nv", NV, "--generalization")
    assert status == 0 and int(out) == 383
    status, out, _ = trial(capsys, "dpole-nv", NV, "--generalization", "--json")
    rec = json.loads(out)
    assert rec["score"] == 383 and len(rec["trials"]) == 625
    assert sum(t["passed"] for t in rec["trials"]) == 383
    assert [t["start"] for t in rec["trials"]] == generalization_starts().tolist()
    assert all(t["passed"] == (t["balanced"] == 1000) for t in rec["trials"])


def test_animate_and_plot(capsys, tmp_path):
    gif, png = tmp_path / "a.gif", tmp_path / "a.png"
    status, out, _ = trial(
        capsys, "dpole", LINEAR, "--steps", "40", "--animate", str(gif), "--plot", str(png)
    )
    assert status == 0 and float(out) == 40.0
    assert gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a") and png.stat().st_size > 0


def test_other_tasks(capsys):
    status, out, _ = trial(capsys, "crawler", str(EXAMPLES / "crawler_handmade.eant"), "--json")
    rec = json.loads(out)
    assert status == 0 and set(rec) == {"fitness", "theta1", "theta2", "touch", "x0"}
    assert (
        rec["fitness"]
        == crawler_trial(eantlang.load(EXAMPLES / "crawler_handmade.eant")[0]).fitness
    )
    status, out, _ = trial(capsys, "xor", str(EXAMPLES / "xor.eant"))
    assert status == 0 and float(out) > 3.9
    status, out, _ = trial(capsys, "xor", str(EXAMPLES / "xor.eant"), "--json")
    assert json.loads(out)["solved"] is True


def test_gym(capsys, tmp_path):
    path = tmp_path / "cp.eant"
    path.write_text(
        "genome g {\n  inputs o0 o1 o2 o3\n  outputs 2\n  N0/2 Io2=1 Io3=1\n"
        "  N1/2 Io2=-1 Io3=-1\n}\n"
    )
    status, out, _ = trial(capsys, "gym:CartPole-v1", str(path), "--seed", "3", "--json")
    rec = json.loads(out)
    assert status == 0 and set(rec) == {"fitness", "solved"} and rec["fitness"] >= 1
    status, _, err = trial(capsys, "gym:CartPole-v1", str(path), "--start", "1,2")
    assert status == 2 and "--start" in err


@pytest.mark.parametrize(
    ("argv", "code", "needle"),
    [
        (["dpole-nv", LINEAR], 1, "x_dot"),
        (["dpole", LINEAR, "--start", "1,2,3"], 2, "4 or 6"),
        (["dpole", LINEAR, "--start", "a,b,c,d"], 2, "numbers"),
        (["dpole", LINEAR, "--steps", "0"], 2, "--steps"),
        (["nope", LINEAR], 2, "unknown task"),
        (["xor", LINEAR, "--steps", "3"], 2, "--steps"),
        (["dpole", "/no/such/file.eant"], 2, "file.eant"),
        (["dpole", str(EXAMPLES / "crawler_initial.eant")], 1, "input"),
    ],
)
def test_errors_are_one_line(capsys, argv, code, needle):
    status, out, err = trial(capsys, *argv)
    assert status == code and out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err


def test_states_agree_with_the_reference(capsys):
    status, out, _ = trial(capsys, "dpole", LINEAR, "--json", "--steps", "200")
    assert status == 0
    rec = json.loads(out)
    g = eantlang.load(LINEAR)[0]
    want = run_trial(g, steps=200)
    assert np.array_equal(np.array(rec["states"]), want.states)


@pytest.mark.parametrize(
    "argv",
    [
        ("crawler", str(EXAMPLES / "crawler_handmade.eant"), "--json"),
        ("dpole", LINEAR, "--json", "--steps", "300"),
        ("dpole-nv", NV, "--generalization"),
        ("xor", str(EXAMPLES / "xor.eant")),
    ],
)
def test_backend_option(capsys, argv):
    """``--backend`` as on eval, crawl and evolve: the same record on both backends, to the
    last bit of ``tanh`` (the double pole's output neuron) where that is computed."""
    got = {}
    for backend in ("compiled", "numpy"):
        status, out, err = trial(capsys, *argv, "--backend", backend)
        assert status == 0 and err == ""
        got[backend] = out
    if argv[0] == "dpole":
        a, b = json.loads(got["compiled"]), json.loads(got["numpy"])
        assert a["balanced"] == b["balanced"] == 300
        np.testing.assert_allclose(a["states"], b["states"], rtol=1e-12, atol=1e-12)
    else:
        assert got["compiled"] == got["numpy"]
    status, _, err = trial(capsys, *argv, "--backend", "fortran")
    assert status == 2 and "invalid choice" in err


def test_a_registered_task_is_a_trial_with_its_schemas_flags(monkeypatch, capsys, tmp_path):
    # A new task is its module's KIND and its entry in the registry's KINDS: eant trial then
    # runs it, with a flag for each option of its schema, checked by the option's kind.
    from eantlang.tasks import registry
    from eantlang.tasks.base import Evaluation, Task
    from eantlang.tasks.options import Int, Option, TaskKind

    class Level(Task):
        inputs = ("x",)
        outputs = 1

        def __init__(self, level: int = 1) -> None:
            self.level = level

        def evaluate(self, genome, weights, seed):
            n = len(weights)
            return Evaluation(np.full(n, self.level + seed / 10), np.full(n, self.level > 5))

    option = Option("level", Int(1, 9, "a level"), 1, "the level", "--level", "N")
    kind = TaskKind("level", (option,), lambda name, options, allow_imports: Level(**options))
    monkeypatch.setattr(registry, "KINDS", (*registry.KINDS, kind))
    path = tmp_path / "g.eant"
    path.write_text("N0/1 Ix=0.5\n")
    status, out, err = trial(capsys, "level", str(path), "--level", "7", "--seed", "2", "--json")
    assert status == 0, err
    assert json.loads(out) == {"fitness": 7.2, "solved": True}
    status, out, _ = trial(capsys, "level", str(path))
    assert status == 0 and float(out) == 1.0
    status, _, err = trial(capsys, "level", str(path), "--level", "0")
    assert status == 2 and "--level" in err and len(err.splitlines()) == 1
    status, _, err = trial(capsys, "xor", str(EXAMPLES / "xor.eant"), "--level", "3")
    assert status == 2 and err.strip() == "eant trial: error: task xor does not take --level"
