"""``eant evolve --resume DIR``: every recorded setting wins; a flag that would change one is
refused in one line naming the flag and the recorded value; a larger ``--budget`` extends
the run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from eantlang.cli import main
from eantlang.evolution import EvolutionConfig, evolve
from eantlang.tasks.registry import make_task

ROOT = Path(__file__).resolve().parents[2]
HANDMADE = str(ROOT / "examples" / "crawler_handmade.eant")
INITIAL = str(ROOT / "examples" / "crawler_initial.eant")


class _Stop(Exception):
    pass


def _stop_after(k):
    def callback(record):
        if record.generation == k:
            raise _Stop

    return callback


def _files(d: Path) -> dict[str, bytes]:
    # Every file but the measurements (timings.*): the same bytes for one seed.
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.stem != "timings"}


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


# dpole-nv, seed 2, 600 trials on the numpy backend.  The two backends give the same bits
# (eantlang.evaluation.fpmath), so the resume test also makes the compiled path raise: a
# run that changes backend on resume shows.
NV = ["evolve", "dpole-nv", "--seed", "2", "--budget", "600", "--backend", "numpy", "--quiet"]


@pytest.fixture(scope="module")
def nv_whole(tmp_path_factory):
    """The uninterrupted numpy run of NV."""
    out = tmp_path_factory.mktemp("nv") / "whole"
    assert main([*NV, "--out", str(out)]) == 0
    return out


def _nv_cut(out: Path) -> Path:
    """NV stopped after its second checkpoint (as if killed there)."""
    task = make_task("dpole-nv", backend="numpy")
    with pytest.raises(_Stop):
        evolve(task, EvolutionConfig(budget=600), seed=2, out=out, callback=_stop_after(1))
    return out


def test_the_recorded_backend_wins_on_resume(tmp_path, capsys, nv_whole, monkeypatch):
    settings = json.loads((nv_whole / "settings.json").read_text())
    assert settings["task_options"] == {"backend": "numpy"}
    cut = _nv_cut(tmp_path / "cut")
    assert _files(cut)["settings.json"] == _files(nv_whole)["settings.json"]
    from eantlang.tasks.dpole import compiled

    def compiled_path(*args, **kwargs):
        raise AssertionError("the resumed run left the recorded numpy backend")

    for name in ("run_pairs", "resume", "grid", "record"):
        monkeypatch.setattr(compiled, name, compiled_path)
    status, _, err = run(capsys, "evolve", "--resume", cut, "--quiet")
    assert status == 0, err
    assert _files(cut) == _files(nv_whole)


def test_the_crawler_records_a_numpy_backend(tmp_path, capsys):
    out = tmp_path / "r"
    args = ["evolve", "crawler", "--seed", "1", "--budget", "100", "--out", out, "--quiet"]
    assert run(capsys, *args, "--backend", "numpy")[0] == 0
    assert json.loads((out / "settings.json").read_text())["task_options"]["backend"] == "numpy"
    status, _, err = run(capsys, "evolve", "--resume", out, "--backend", "compiled")
    assert status == 2
    assert err == (
        f"eant evolve: error: --backend compiled contradicts the recorded backend numpy in "
        f"{out / 'settings.json'}\n"
    )


@pytest.fixture(scope="module")
def crawler_run(tmp_path_factory):
    """A finished crawler run of some options, from a genome of its own."""
    out = tmp_path_factory.mktemp("crawler") / "r"
    args = ["evolve", "crawler", "--seed", "3", "--budget", "200", "--steps", "40"]
    args += ["--theta0", "70,40", "--target", "0.9", "--from", HANDMADE]
    assert main([*args, "--out", str(out), "--quiet"]) == 0
    return out


@pytest.mark.parametrize(
    "flags",
    [
        ["--workers", "2"],
        ["--quiet"],
        ["crawler"],
        ["--seed", "3"],
        ["--budget", "200"],
        ["--strategy", "es"],
        ["--preset", "default"],
        ["--backend", "compiled"],
        ["--steps", "40"],
        ["--theta0", "70,40"],
        ["--target", "0.9"],
        ["--delta-max", "10"],
        ["--from", HANDMADE],
        ["crawler", "--seed", "3", "--steps", "40", "--backend", "compiled", "--workers", "1"],
    ],
    ids=lambda f: " ".join(Path(x).name for x in f),
)
def test_flags_that_agree_with_the_record_are_accepted(crawler_run, capsys, flags):
    before = _files(crawler_run)
    status, out, err = run(capsys, "evolve", "--resume", crawler_run, "--quiet", *flags)
    assert status == 0, err
    assert out.strip().endswith(f"; finished earlier; results in {crawler_run}")
    assert _files(crawler_run) == before


def test_out_naming_the_run_directory_is_accepted(crawler_run, capsys):
    assert run(capsys, "evolve", "--resume", crawler_run, "--out", crawler_run, "--quiet")[0] == 0


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["xor"], "TASK xor contradicts the recorded task crawler in"),
        (["--seed", "4"], "--seed 4 contradicts the recorded seed 3 in"),
        (["--strategy", "cmaes"], "--strategy cmaes contradicts the recorded strategy es in"),
        (["--preset", "thesis"], "--preset thesis contradicts the recorded operation_weights in"),
        (["--backend", "numpy"], "--backend numpy contradicts the recorded backend compiled in"),
        (["--steps", "10"], "--steps 10 contradicts the recorded steps 40 in"),
        (["--delta-max", "40"], "--delta-max 40 contradicts the recorded delta_max 10 in"),
        (["--theta0", "75,50"], "--theta0 75,50 contradicts the recorded theta0 70,40 in"),
        (["--target", "0.8"], "--target 0.8 contradicts the recorded target 0.9 in"),
        (["--budget", "199"], "--budget 199 is less than the recorded budget 200 in"),
        (["--episodes", "2"], "task crawler does not take --episodes"),
        (["--from", INITIAL], "contradicts the recorded initial genome in"),
        (["--genome", "x"], "--genome picks a block of --from's file; give --from"),
        (["--out", "elsewhere"], "--out elsewhere contradicts the run directory"),
        (["--force"], "do not give --force"),
        (["--config", "run.toml"], "do not give --config"),
    ],
    ids=lambda v: " ".join(Path(str(x)).name for x in v) if isinstance(v, list) else "",
)
def test_flags_that_would_change_a_recorded_setting_are_refused(
    crawler_run, capsys, flags, message
):
    before = _files(crawler_run)
    status, out, err = run(capsys, "evolve", "--resume", crawler_run, *flags)
    assert status == 2 and out == ""
    assert message in err and err.startswith("eant evolve: error: "), err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    if "contradicts the recorded" in message:
        assert f"in {crawler_run / 'settings.json'}" in err
    assert _files(crawler_run) == before


def test_a_task_without_a_backend_takes_either_backend(tmp_path, capsys):
    out = tmp_path / "x"
    assert run(capsys, "evolve", "xor", "--budget", "60", "--out", out, "--quiet")[0] == 0
    for backend in ("compiled", "numpy"):
        assert run(capsys, "evolve", "--resume", out, "--backend", backend, "--quiet")[0] == 0


# -- --budget: extending a run -----------------------------------------------------------------

HARD = ["evolve", "crawler", "--seed", "5", "--target", "1", "--quiet"]  # never learned


@pytest.fixture(scope="module")
def longer(tmp_path_factory):
    out = tmp_path_factory.mktemp("longer") / "r"
    assert main([*HARD, "--budget", "800", "--out", str(out)]) == 0
    return out


def test_a_larger_budget_extends_a_stopped_run(tmp_path, capsys, longer):
    cut = tmp_path / "cut"
    with pytest.raises(_Stop):
        evolve(
            make_task("crawler", target=1.0),
            EvolutionConfig(budget=300),
            seed=5,
            out=cut,
            callback=_stop_after(1),
        )
    status, out, err = run(capsys, "evolve", "--resume", cut, "--budget", "800", "--quiet")
    assert status == 0, err
    assert "not solved in 800 interactions" in out
    assert _files(cut) == _files(longer)
    # Recorded: a later resume is of the run to 800, finished.
    status, out, _ = run(capsys, "evolve", "--resume", cut, "--quiet")
    assert status == 0 and "800 interactions" in out and "finished earlier" in out


def test_a_larger_budget_extends_a_finished_run(tmp_path, capsys, longer):
    short = tmp_path / "short"
    assert run(capsys, *HARD, "--budget", "300", "--out", short)[0] == 0
    status, out, err = run(capsys, "evolve", "--resume", short, "--budget", "800")
    assert status == 0
    assert "ended at 300 of 300 interactions; it continues from the start of generation" in err
    assert "(which the budget cut short), to 800" in err
    assert "finished earlier" not in out
    assert _files(short) == _files(longer)
    # The dumped run file of the extension is the longer run's.
    status, dumped, _ = run(capsys, "evolve", "--dump-config", "--resume", short)
    assert status == 0 and "budget = 800" in dumped.splitlines()


def test_a_solved_run_is_not_extended(tmp_path, capsys):
    out = tmp_path / "solved"
    assert run(capsys, "evolve", "crawler", "--seed", "3", "--out", out, "--quiet")[0] == 0
    before = _files(out)
    status, _, err = run(capsys, "evolve", "--resume", out, "--budget", "20000", "--quiet")
    assert status == 2 and len(err.splitlines()) == 1
    assert err.startswith("eant evolve: error: --budget 20000 does not continue the run in ")
    assert "solved" in err and _files(out) == before


# -- --keep-going and --time-limit -------------------------------------------------------------

XOR = ["evolve", "xor", "--seed", "0", "--quiet"]


def test_keep_going_spends_the_budget_and_is_recorded(tmp_path, capsys):
    status, out, _ = run(capsys, *XOR, "--budget", "900", "--keep-going", "--out", tmp_path / "k")
    # summary.json's interactions count the trials up to the first solving one, as a run
    # that stops there counts them; interactions_spent every trial of the budget.
    assert status == 0 and "solved after 771 interactions (900 spent)" in out
    assert json.loads((tmp_path / "k" / "settings.json").read_text())["config"]["keep_going"]
    kept = json.loads((tmp_path / "k" / "summary.json").read_text())
    assert (kept["interactions"], kept["interactions_spent"]) == (771, 900)
    status, out, _ = run(capsys, *XOR, "--budget", "900", "--out", tmp_path / "s")
    assert status == 0 and "solved after 771 interactions," in out
    assert "interactions_spent" not in (tmp_path / "s" / "summary.json").read_text()
    assert "keep_going" not in (tmp_path / "s" / "settings.json").read_text()
    # The run file says it too, and beside --resume the flag must agree with the record.
    status, dumped, _ = run(capsys, "evolve", "--dump-config", "--resume", tmp_path / "k")
    assert status == 0 and "keep_going = true" in dumped.splitlines()
    status, _, err = run(capsys, "evolve", "--resume", tmp_path / "s", "--keep-going")
    assert status == 2 and len(err.splitlines()) == 1
    assert err.startswith("eant evolve: error: --keep-going contradicts the recorded run")


def test_a_time_limit_stops_at_a_generation_and_resumes_to_the_same_files(tmp_path, capsys):
    cut, whole = tmp_path / "cut", tmp_path / "whole"
    status, out, err = run(capsys, *XOR, "--budget", "500", "--time-limit", "1e-9", "--out", cut)
    assert status == 0 and out == ""
    assert err == (
        "eant evolve: time limit of 1e-09 s reached after generation 0; continue with: "
        f"eant evolve --resume {cut}\n"
    )
    data = json.loads((cut / "checkpoint.json").read_text())
    assert data["generation"] == 1 and not data["finished"]
    assert not (cut / "summary.json").exists()
    assert "time_limit" not in (cut / "settings.json").read_text()
    assert run(capsys, "evolve", "--resume", cut, "--quiet")[0] == 0
    assert run(capsys, *XOR, "--budget", "500", "--out", whole)[0] == 0
    assert _files(cut) == _files(whole)


def test_a_bad_time_limit_is_a_usage_error(tmp_path, capsys):
    for bad in ("0", "-1", "nan", "soon", "inf"):
        status, _, err = run(capsys, *XOR, "--time-limit", bad, "--out", tmp_path / "x")
        assert status == 2 and "--time-limit" in err and "seconds > 0" in err
        assert not (tmp_path / "x").exists()
