"""``eant evolve --from FILE`` and run files (``--config``, ``--dump-config``)
items 2 and 3."""

import json
from pathlib import Path

import pytest

from eantlang.cli import main

ROOT = Path(__file__).resolve().parents[2]
HANDMADE = str(ROOT / "examples" / "crawler_handmade.eant")


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def files(d: Path) -> dict[str, bytes]:
    # Every file but the measurements (timings.*): the same bytes for one seed.
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.stem != "timings"}


# -- --from ------------------------------------------------------------------------------------


def test_from_a_hand_written_controller_starts_from_its_weights(tmp_path, capsys):
    status, out, _ = run(
        capsys, "evolve", "crawler", "--from", HANDMADE, "--out", tmp_path / "r", "--quiet"
    )
    assert status == 0 and "solved after" in out
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    # The controller is a gait already: solved in the first generations (68 interactions),
    # not after the hundreds a run from the minimal structure takes (273 for seed 0).
    assert summary["solved"] and summary["interactions"] <= 100
    settings = json.loads((tmp_path / "r" / "settings.json").read_text())
    assert settings["initial"].startswith("genome crawler_handmade {")


def test_from_matches_inputs_by_name(tmp_path, capsys, write_file):
    # Inputs in another order than the task's: put in the task's order, by name.
    path = write_file(
        "mine.eant",
        "genome m {\n  inputs touch theta2 theta1\n  outputs 2\n"
        "  N0/2 Itouch=-10 Itheta1=-3.9\n  N1/1 Itheta2=-16.9\n}\n",
    )
    status, _, err = run(
        capsys,
        "evolve",
        "crawler",
        "--from",
        path,
        "--budget",
        "100",
        "--out",
        tmp_path / "r",
        "--quiet",
    )
    assert status == 0, err
    settings = json.loads((tmp_path / "r" / "settings.json").read_text())
    assert "inputs theta1 theta2 touch" in settings["initial"]


def test_from_names_unknown_inputs_and_takes_a_subset(capsys, write_file):
    # One rule with eant crawl and eant trial: any subset of the task's inputs, in any
    # order; an input the task does not have is a problem of the genome (exit 1).
    body = "  outputs 2\n  N0/1 Itouch\n  N1/1 Itheta1\n}\n"
    path = write_file("bad.eant", "genome b {\n  inputs theta1 theta2 touch speed\n" + body)
    status, out, err = run(capsys, "evolve", "crawler", "--from", path, "--dump-config")
    assert status == 1 and out == ""
    assert err.startswith(f"{path}: error: crawler: ") and "input(s) speed" in err
    assert len(err.splitlines()) == 1
    path = write_file("sub.eant", "genome b {\n  inputs theta1 touch\n" + body)
    status, out, err = run(capsys, "evolve", "crawler", "--from", path, "--dump-config")
    assert status == 0, err
    assert "inputs theta1 theta2 touch" in out


def test_from_checks_outputs_and_genome_choice(capsys, write_file):
    path = write_file(
        "one.eant", "genome a {\n  inputs theta1 theta2 touch\n  outputs 1\n  N0/1 Itouch\n}\n"
    )
    status, _, err = run(capsys, "evolve", "crawler", "--from", path, "--dump-config")
    assert status == 1 and "1 output(s) but the crawler task takes 2" in err
    status, _, err = run(capsys, "evolve", "crawler", "--genome", "a", "--dump-config")
    assert status == 2 and "give --from" in err


# -- run files ---------------------------------------------------------------------------------


def test_dump_config_reproduces_the_run_bit_for_bit(tmp_path, capsys):
    flags = [
        "evolve",
        "crawler",
        "--seed",
        "4",
        "--budget",
        "300",
        "--steps",
        "30",
        "--theta0",
        "70,40",
        "--strategy",
        "cmaes",
        "--from",
        HANDMADE,
    ]
    status, toml, _ = run(capsys, *flags, "--dump-config")
    assert status == 0 and toml.startswith("# eantlang run file")
    (tmp_path / "run.toml").write_text(toml)
    assert run(capsys, *flags, "--out", tmp_path / "a", "--quiet")[0] == 0
    assert (
        run(
            capsys, "evolve", "--config", tmp_path / "run.toml", "--out", tmp_path / "b", "--quiet"
        )[0]
        == 0
    )
    assert files(tmp_path / "a") == files(tmp_path / "b")
    # And a finished run's settings.json converts to the same file.
    status, again, _ = run(capsys, "evolve", "--dump-config", "--resume", tmp_path / "a")
    assert status == 0
    strip = lambda t: [ln for ln in t.splitlines() if not ln.startswith("#")]  # noqa: E731
    assert strip(again) == strip(toml)


def test_config_sets_every_field_and_flags_override(tmp_path, capsys):
    (tmp_path / "run.toml").write_text(
        'task = "xor"\nseed = 7\nworkers = 1\n'
        f'out = "{tmp_path / "from-file"}"\n\n'
        '[evolution]\nbudget = 200\nmu = 3\nlam = 9\nrecombination = "discrete"\n'
        "initial_bias = false\noptimise_outputs = true\nsigma0 = 0.25\n"
    )
    status, toml, err = run(
        capsys,
        "evolve",
        "--config",
        tmp_path / "run.toml",
        "--seed",
        "8",
        "--budget",
        "150",
        "--dump-config",
    )
    assert status == 0, err
    for line in (
        'task = "xor"',
        "seed = 8",
        "budget = 150",
        "mu = 3",
        "lam = 9",
        'recombination = "discrete"',
        "initial_bias = false",
        "optimise_outputs = true",
        "sigma0 = 0.25",
        f'out = "{tmp_path / "from-file"}"',
    ):
        assert line in toml.splitlines(), line
    status, out, _ = run(capsys, "evolve", "--config", tmp_path / "run.toml", "--quiet")
    assert status == 0 and str(tmp_path / "from-file") in out
    settings = json.loads((tmp_path / "from-file" / "settings.json").read_text())
    assert settings["seed"] == 7 and settings["config"]["mu"] == 3


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('task = "crawler"\nsed = 3\n', "run.toml:2: sed: unknown key"),
        ('task = "crawler"\nseed = -3\n', "run.toml:2: seed: expected a seed"),
        ('task = "crawler"\nseed = "3"\n', "run.toml:2: seed: expected a seed"),
        ('task = "chess"\n', "run.toml:1: task: expected crawler, xor, dpole, dpole-nv or gym"),
        ('task = "crawler"\n\n[evolution]\nbudget = 0\n', "run.toml:4: evolution.budget: expected"),
        ('task = "crawler"\n[evolution]\nmu = 9\nlam = 3\n', "run.toml:2: [evolution]: a (µ,λ)"),
        ('task = "crawler"\n[evolution]\nbudgte = 5\n', "run.toml:3: evolution.budgte: unknown"),
        ('task = "crawler"\n[evolution]\np_m = 1.5\n', "run.toml:3: evolution.p_m: expected"),
        ('task = "crawler"\n[evolution]\nstrategy = "ga"\n', "run.toml:3: evolution.strategy"),
        ('task = "crawler"\n[task_options]\nsteps = 2000000\n', "run.toml:3: task_options.steps"),
        ('task = "crawler"\n[task_options]\ntarget = 1.5\n', "run.toml:3: task_options.target"),
        ('task = "xor"\n[task_options]\nsteps = 20\n', "run.toml:3: task_options.steps: unknown"),
        ('task = "crawler"\nseed = \n', "run.toml:2:"),
        ('task = "crawler"\n[task_options]\ntheta0 = [1, 2, 3]\n', "task_options.theta0"),
    ],
)
def test_bad_run_files_name_the_line(tmp_path, capsys, monkeypatch, text, message):
    monkeypatch.chdir(tmp_path)
    Path("run.toml").write_text(text)
    status, out, err = run(capsys, "evolve", "--config", "run.toml", "--dump-config")
    assert status == 2 and out == ""
    assert message in err and err.startswith("eant evolve: error: run.toml:"), err
    assert len(err.splitlines()) == 1


def test_config_and_resume_do_not_mix(tmp_path, capsys):
    status, _, err = run(capsys, "evolve", "--resume", tmp_path, "--config", "x.toml")
    assert status == 2 and "do not give --config" in err


# -- --dump-config writes every field ------------------------------------------------------------

ROUND_TRIPS = {
    "crawler": ["crawler", "--seed", "2", "--budget", "120", "--backend", "numpy"],
    "xor": ["xor", "--seed", "2", "--budget", "60"],
    "dpole": ["dpole", "--seed", "2", "--budget", "60", "--backend", "numpy"],
    "dpole-nv": ["dpole-nv", "--seed", "2", "--budget", "60"],
}


@pytest.mark.parametrize("task", list(ROUND_TRIPS))
def test_dump_config_round_trips_and_repeats_the_run(tmp_path, capsys, task):
    flags = ["evolve", *ROUND_TRIPS[task]]
    status, toml, err = run(capsys, *flags, "--dump-config")
    assert status == 0, err
    (tmp_path / "run.toml").write_text(toml)
    # dump -> config -> dump: the same text.
    status, again, err = run(capsys, "evolve", "--config", tmp_path / "run.toml", "--dump-config")
    assert status == 0, err
    assert again == toml
    # A run from the dumped file is the run from the flags, file for file.
    assert run(capsys, *flags, "--out", tmp_path / "flags", "--quiet")[0] == 0
    status, _, err = run(
        capsys, "evolve", "--config", tmp_path / "run.toml", "--out", tmp_path / "file", "--quiet"
    )
    assert status == 0, err
    assert files(tmp_path / "flags") == files(tmp_path / "file")


def test_dump_config_writes_every_task_option_and_the_backend(capsys):
    status, toml, _ = run(capsys, "evolve", "crawler", "--dump-config")
    assert status == 0
    options = toml.split("[task_options]\n")[1].split("\n\n")[0].splitlines()
    assert options == [
        "delta_max = 10.0",
        "steps = 50",
        "theta0 = [75.0, 50.0]",
        "target = 0.8",
        'backend = "compiled"',
    ]
    for task, backend in (("dpole", "numpy"), ("dpole-nv", "compiled")):
        status, toml, _ = run(capsys, "evolve", task, "--backend", backend, "--dump-config")
        assert status == 0
        assert toml.split("[task_options]\n")[1].split("\n\n")[0] == f'backend = "{backend}"'


def test_a_run_file_backend_is_overridden_by_the_flag(tmp_path, capsys):
    (tmp_path / "run.toml").write_text('task = "dpole"\n[task_options]\nbackend = "numpy"\n')
    flags = ["--config", tmp_path / "run.toml", "--backend", "compiled", "--dump-config"]
    status, toml, _ = run(capsys, "evolve", *flags)
    assert status == 0 and 'backend = "compiled"' in toml.splitlines()
    (tmp_path / "bad.toml").write_text('task = "dpole"\n[task_options]\nbackend = "gpu"\n')
    status, _, err = run(capsys, "evolve", "--config", tmp_path / "bad.toml", "--dump-config")
    assert status == 2 and len(err.splitlines()) == 1
    assert "bad.toml:3: task_options.backend: expected compiled or numpy but got 'gpu'" in err


# -- every task's schema round-trips ------------------------------------------------------------

#: One command line per registered task, every option of its schema given a value that is
#: not its default: --dump-config, then --config on the dump, write the same file.
EVERY_OPTION = {
    "crawler": [
        "crawler", "--delta-max", "7", "--steps", "20", "--theta0", "70,40", "--target", "0.5",
        "--backend", "numpy",
    ],
    "xor": ["xor"],
    "dpole": ["dpole", "--backend", "numpy"],
    "dpole-nv": ["dpole-nv", "--backend", "numpy"],
    "gym": [
        "gym:CartPole-v1", "--steps", "50", "--target", "100", "--episodes", "2",
        "--vector", "none", "--env-kwargs", '{"sutton_barto_reward": true}',
    ],
}


def test_every_task_is_in_the_round_trip():
    from eantlang.tasks.registry import KINDS

    assert sorted(k.name for k in KINDS) == sorted(EVERY_OPTION)


@pytest.mark.parametrize("kind", list(EVERY_OPTION))
def test_every_option_of_every_task_round_trips(tmp_path, capsys, kind):
    from eantlang.tasks.registry import kind_of

    argv = EVERY_OPTION[kind]
    status, toml, err = run(capsys, "evolve", *argv, "--seed", "3", "--dump-config")
    assert status == 0, err
    options = toml.split("[task_options]\n")[1].split("[evolution]")[0].strip()
    assert [line.split(" = ")[0] for line in options.splitlines()] == [
        o.name for o in kind_of(argv[0]).options
    ]
    (tmp_path / "run.toml").write_text(toml)
    status, again, err = run(capsys, "evolve", "--config", tmp_path / "run.toml", "--dump-config")
    assert status == 0, err
    assert again == toml
    # The flags beside the run file say what it says: the same file again.
    flags = argv[1:]
    status, same, err = run(
        capsys, "evolve", "--config", tmp_path / "run.toml", *flags, "--dump-config"
    )
    assert status == 0, err
    assert same == toml


#: A controller that fits each task, for ``eant trial``.
TRIAL_GENOMES = {
    "crawler": "crawler_handmade.eant",
    "xor": "xor.eant",
    "dpole": "dpole_linear.eant",
    "dpole-nv": "dpole_nv_champion.eant",
    "gym": "genome g {\n  inputs o0 o1 o2 o3\n  outputs 2\n  N0/2 Io2=1 Io3=1\n"
    "  N1/2 Io2=-1 Io3=-1\n}\n",
}


@pytest.mark.parametrize("kind", list(EVERY_OPTION))
def test_trial_takes_every_option_of_every_task(tmp_path, capsys, kind):
    # eant trial's flags are the same schema's: with every option of EVERY_OPTION, its trial
    # is one evaluation of the task that the dumped run file's [task_options] make.
    import tomllib

    from eantlang.language.parser import load
    from eantlang.tasks.registry import make_task

    argv = EVERY_OPTION[kind]
    if kind == "crawler":  # a trial reports no solving: the crawler's target is refused
        at = argv.index("--target")
        status, _, err = run(capsys, "trial", argv[0], HANDMADE, *argv[at : at + 2])
        assert status == 2
        assert err.strip() == "eant trial: error: task crawler does not take --target"
        argv = argv[:at] + argv[at + 2 :]
    status, toml, err = run(capsys, "evolve", *argv, "--dump-config")
    assert status == 0, err
    task = make_task(argv[0], **tomllib.loads(toml)["task_options"])
    source = TRIAL_GENOMES[kind]
    if source.endswith(".eant"):
        path = ROOT / "examples" / source
    else:
        path = tmp_path / "g.eant"
        path.write_text(source)
    genome = load(path)[0]
    w = genome.weights[None, :]
    if kind.startswith("dpole"):  # --steps, the trial's own: 300 actions of the task's run
        status, out, err = run(capsys, "trial", argv[0], path, *argv[1:], "--steps", "300")
        balanced, damping = task.run([genome], [w], steps=300)
        want = balanced[0] if kind == "dpole" else damping[0]
    else:
        status, out, err = run(capsys, "trial", argv[0], path, *argv[1:], "--seed", "3")
        if kind != "gym":  # deterministic: no --seed
            assert status == 2 and "--seed" in err
            status, out, err = run(capsys, "trial", argv[0], path, *argv[1:])
        want = task.evaluate(genome, w, 3).fitness[0]
    assert status == 0, err
    assert float(out) == float(want)
