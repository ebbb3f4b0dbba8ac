"""Memory and time without bound, and files that are no files: each attack ends in one line
and exit 2 before anything large is allocated (``docs/reliability.md``, "Bounded work").

Every command that would allocate without its bound runs in a subprocess whose address
space is limited (RLIMIT_AS), so that a regression fails the test instead of the machine.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from eantlang.evolution import CheckpointError, EvolutionConfig, evolve, resume
from eantlang.evolution.checkpoint import digest
from eantlang.evolution.config import ConfigError
from eantlang.tasks.registry import make_task

ROOT = Path(__file__).resolve().parents[2]
EANT = Path(sys.executable).with_name("eant")
HANDMADE = str(ROOT / "examples" / "crawler_handmade.eant")
#: The address space of every command run here: numpy, numba and matplotlib fit in it, a
#: table of gigabytes does not.
LIMIT = 3 * 1024**3


def _limit() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT, LIMIT))


def eant(*argv, cwd, timeout=120):
    env = {k: v for k, v in os.environ.items() if k != "EANT_DEBUG"}
    return subprocess.run(
        [str(EANT), *map(str, argv)],
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        env=env,
        timeout=timeout,
        preexec_fn=_limit,
    )


def one_line(r, status=2):
    err = r.stderr.decode("utf-8", "replace")
    assert r.returncode == status, err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    return err


# -- the crawler's v* and its δmax ------------------------------------------------------------


@pytest.mark.parametrize("delta", ["1000000000", "1e308"])
def test_a_huge_delta_max_gives_the_same_optimum_in_small_memory(tmp_path, delta):
    # A change beyond a joint's range lands on its limit: the moves up to the range's width
    # reach every pose, so v* is that of --delta-max 169 (the wider range), computed small.
    ref = eant("crawl", "--optimum", "--delta-max", "169", cwd=tmp_path)
    r = eant("crawl", "--optimum", "--delta-max", delta, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout == ref.stdout and float(r.stdout) > 14


@pytest.mark.parametrize("command", ["crawl", "evolve"])
def test_the_help_states_what_a_huge_delta_max_costs(tmp_path, command):
    out = " ".join(eant(command, "--help", cwd=tmp_path).stdout.decode().split())
    assert "a change beyond 169 (the wider joint range) lands on the joint's limit" in out
    assert "v* takes the memory and gives the value of 169" in out


def test_evolve_crawler_with_a_huge_delta_max_runs(tmp_path):
    r = eant(
        "evolve",
        "crawler",
        "--delta-max",
        "100000",
        "--budget",
        "20",
        "--steps",
        "20",
        "--quiet",
        "--out",
        "r",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr


def test_a_trial_with_a_huge_delta_max_runs(tmp_path):
    r = eant("crawl", HANDMADE, "--delta-max", "1e308", cwd=tmp_path)
    assert r.returncode == 0, r.stderr


# -- a generation larger than the budget ------------------------------------------------------


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("initial_structures", 10**9),
        ("lam", 10**8),
        ("cmaes_popsize", 10**8),
        ("offspring", 10**9),
    ],
)
def test_a_run_file_generation_beyond_the_budget_is_refused(tmp_path, key, value):
    (tmp_path / "run.toml").write_text(
        f'task = "xor"\n\n[evolution]\nbudget = 50\n{key} = {value}\n'
    )
    err = one_line(eant("evolve", "--config", "run.toml", "--quiet", cwd=tmp_path))
    assert f"run.toml:5: evolution.{key}: expected {key} <= 100" in err
    assert "budget" in err
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("1" * 5000, "run.toml:5: an integer of 5,000 digits; a run file's numbers have at most"),
        ("9" * 31, "run.toml:5: evolution.budget: expected at most 30 digits but got 31"),
        ("1_" * 3000 + "1", "run.toml:5: evolution.budget: expected at most 30 digits but"),
    ],
    ids=["5000-digits", "31-digits", "underscores"],
)
def test_a_run_file_budget_that_no_run_could_resume_is_refused(tmp_path, value, words):
    # A budget of more digits than settings.json reads back would start a run that no
    # resume takes: refused before the run, as a number Python cannot convert is.
    (tmp_path / "run.toml").write_text(f'task = "xor"\n\n[evolution]\n\nbudget = {value}\n')
    err = one_line(eant("evolve", "--config", "run.toml", "--quiet", cwd=tmp_path))
    assert err.startswith(f"eant evolve: error: {words}"), err
    assert not (tmp_path / "runs").exists()


def test_the_generation_limit_follows_the_budget():
    assert EvolutionConfig(budget=5).lam == 6  # the defaults of a short run stay
    EvolutionConfig(budget=5000, lam=5000)
    with pytest.raises(ConfigError, match="lam <= 5,000"):
        EvolutionConfig(budget=5000, lam=5001)
    with pytest.raises(ConfigError, match="lam <= 100,000"):
        EvolutionConfig(budget=10**9, lam=10**6)


@pytest.mark.parametrize("key", ["sigma0", "cmaes_sigma0", "initial_weight_scale"])
def test_a_step_size_that_overflows_is_refused_before_the_run(tmp_path, key):
    (tmp_path / "run.toml").write_text(f'task = "xor"\n\n[evolution]\n{key} = 1e308\n')
    err = one_line(eant("evolve", "--config", "run.toml", "--quiet", cwd=tmp_path))
    assert f"evolution.{key}: expected {key} <= 1e+100" in err
    assert not (tmp_path / "runs").exists()


# -- animations -------------------------------------------------------------------------------


@pytest.mark.parametrize("command", [["crawl"], ["trial", "crawler"]])
def test_an_animation_of_too_many_frames_is_refused_before_the_trial(tmp_path, command):
    err = one_line(eant(*command, HANDMADE, "--steps", "20000", "--animate", "a.gif", cwd=tmp_path))
    assert err.startswith(f"eant {command[0]}: error: argument --animate:")
    assert "20,001 frames, at most 2,000" in err and "--steps 1999" in err
    assert not (tmp_path / "a.gif").exists()


# -- files that are no regular files ----------------------------------------------------------


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe.eant"
    os.mkfifo(path)
    return path


@pytest.mark.parametrize(
    "argv",
    [
        ["check", "{f}"],
        ["fmt", "{f}"],
        ["crawl", "{f}"],
        ["trial", "xor", "{f}"],
        ["eval", "{f}", "--inputs", "[[1, 1]]"],
        ["evolve", "xor", "--from", "{f}", "--quiet", "--out", "r"],
        ["evolve", "--config", "{f}", "--quiet"],
        ["eval", HANDMADE, "--inputs", "{f}"],
    ],
)
@pytest.mark.parametrize("kind", ["fifo", "/dev/zero"])
def test_a_fifo_or_a_device_is_refused_at_once(tmp_path, fifo, argv, kind):
    f = str(fifo) if kind == "fifo" else kind
    r = eant(*[a.replace("{f}", f) for a in argv], cwd=tmp_path, timeout=30)
    err = one_line(r)
    assert "not a regular file" in err or "neither a JSON list nor a readable file" in err


def test_standard_input_of_a_device_is_bounded(tmp_path):
    with open("/dev/zero", "rb") as zero:
        r = subprocess.run(
            [str(EANT), "check", "-"],
            stdin=zero,
            capture_output=True,
            timeout=60,
            preexec_fn=_limit,
            cwd=tmp_path,
        )
    err = one_line(r)
    assert "larger than 64 MiB" in err


def _finished_run(tmp_path: Path) -> Path:
    r = eant("evolve", "xor", "--budget", "30", "--quiet", "--out", "r", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    return tmp_path / "r"


@pytest.mark.parametrize("name", ["settings.json", "checkpoint.json"])
@pytest.mark.parametrize("kind", ["fifo", "/dev/zero"])
def test_a_run_file_that_is_no_regular_file_is_refused(tmp_path, name, kind):
    d = _finished_run(tmp_path)
    (d / name).unlink()
    if kind == "fifo":
        os.mkfifo(d / name)
    else:
        os.symlink(kind, d / name)
    err = one_line(eant("evolve", "--resume", "r", "--quiet", cwd=tmp_path, timeout=30))
    assert name in err


# -- forged run files, their digests recomputed -----------------------------------------------


class _Stop(Exception):
    pass


def _cut(tmp_path: Path) -> Path:
    d = tmp_path / "cut"

    def stop(record):
        raise _Stop

    with pytest.raises(_Stop):
        evolve(
            make_task("crawler", steps=20),
            EvolutionConfig(budget=400),
            seed=1,
            out=d,
            callback=stop,
        )
    return d


def _forge(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    data["digest"] = digest(data)
    path.write_text(json.dumps(data, indent=1) + "\n")


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda d: d["rng"]["state"].update(state=10**40), "corrupt checkpoint"),
        (
            lambda d: d["population"][0].update(sigmas=[1e308] * len(d["population"][0]["sigmas"])),
            "step sizes",
        ),
    ],
    ids=["rng-10^40", "sigmas-1e308"],
)
def test_a_forged_checkpoint_is_refused(tmp_path, change, words):
    d = _cut(tmp_path)
    _forge(d / "checkpoint.json", change)
    with pytest.raises(CheckpointError, match=words):
        resume(d)
    err = one_line(eant("evolve", "--resume", d, "--quiet", cwd=tmp_path))
    assert "checkpoint.json" in err


def test_forged_settings_of_too_many_steps_are_refused(tmp_path):
    d = _cut(tmp_path)
    (d / "checkpoint.json").unlink()
    _forge(d / "settings.json", lambda s: s["task_options"].update(steps=10**7))
    err = one_line(eant("evolve", "--resume", d, "--quiet", cwd=tmp_path))
    assert "1,000,000" in err


@pytest.mark.parametrize("key", ["sigma0", "cmaes_sigma0"])
def test_forged_settings_of_a_huge_step_size_are_refused_and_leave_the_run(tmp_path, key):
    # settings.json claiming sigma0 = 1e308, its digest recomputed: refused by resume and by
    # --force, naming the field, and nothing in the directory changes: with its settings
    # put back the run resumes to the uninterrupted files.
    d = _cut(tmp_path)
    honest = (d / "settings.json").read_bytes()
    _forge(d / "settings.json", lambda s: s["config"].update({key: 1e308}))
    before = {p.name: p.read_bytes() for p in d.iterdir()}
    err = one_line(eant("evolve", "--resume", d, "--quiet", cwd=tmp_path))
    assert "settings.json" in err and f"{key} <= 1e+100" in err
    err = one_line(eant("evolve", "crawler", "--out", d, "--force", "--quiet", cwd=tmp_path))
    assert "--force replaces only a finished run" in err and f"{key} <= 1e+100" in err
    assert {p.name: p.read_bytes() for p in d.iterdir()} == before
    (d / "settings.json").write_bytes(honest)
    assert eant("evolve", "--resume", d, "--quiet", cwd=tmp_path).returncode == 0


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("NaN", "not a finite number"),
        ("Infinity", "not a finite number"),
        ("-Infinity", "not a finite number"),
        ("1" * 5000, "5,000 digits"),
        ("1e400", "not a finite number"),
    ],
)
@pytest.mark.parametrize("field", ["seed", "delta_max"])
def test_hostile_numbers_in_settings_are_one_line(tmp_path, value, words, field):
    d = _cut(tmp_path)
    text = (d / "settings.json").read_text()
    data = json.loads(text)
    if field == "seed":
        old = f'"seed": {data["seed"]}'
        text = text.replace(old, f'"seed": {value}', 1)
    else:
        data["task_options"]["delta_max"] = 123.5
        text = json.dumps(data, indent=1).replace("123.5", value)
    (d / "settings.json").write_text(text)
    err = one_line(eant("evolve", "--resume", d, "--quiet", cwd=tmp_path))
    assert "settings.json" in err and words in err


# -- integers of more digits than Python converts ---------------------------------------------

BIG = "1" * 5000


@pytest.mark.parametrize(
    ("text", "where"),
    [
        (f"N{BIG}/1 Ix\n", "1:1"),
        (f"N0/{BIG} Ix\n", "1:1"),
        (f"N0/2 Ix JR{BIG}\n", "1:9"),
        (f"genome g {{\n  outputs {BIG}\n  N0/1 Ix\n}}\n", "2:11"),
    ],
    ids=["id", "arity", "jumper", "outputs"],
)
def test_a_number_of_5000_digits_is_a_genome_problem_at_its_position(tmp_path, text, where):
    from eantlang import loads
    from eantlang.errors import GenomeSyntaxError

    (tmp_path / "big.eant").write_text(text)
    for command in (["check"], ["fmt"], ["crawl"], ["eval", "--inputs", "[[1]]"]):
        argv = [command[0], "big.eant", *command[1:]]
        err = one_line(eant(*argv, cwd=tmp_path), status=1)
        assert err.startswith(f"big.eant:{where}: error[too-long]:") and "5,000 digits" in err
    r = eant("check", "--format", "json", "big.eant", cwd=tmp_path)
    (d,) = json.loads(r.stdout)
    assert r.returncode == 1 and d["code"] == "too-long"
    assert f"{d['line']}:{d['col']}" == where and d["help"]
    with pytest.raises(GenomeSyntaxError, match="5,000 digits") as info:
        loads(text)
    assert info.value.problem.code == "too-long"
    assert f"{info.value.line}:{info.value.column}" == where


def test_a_number_of_4300_digits_is_read(tmp_path):
    # Up to the limit an id is an id: the genome is valid, evaluates and prints back.
    ident = "7" * 4300
    (tmp_path / "ok.eant").write_text(f"N{ident}/2 Ix JR{ident}\n")
    assert eant("check", "ok.eant", cwd=tmp_path).returncode == 0
    r = eant("eval", "ok.eant", "--inputs", "[[1], [1]]", cwd=tmp_path)
    assert r.returncode == 0 and json.loads(r.stdout) == [[1.0], [2.0]]
    r = eant("fmt", "ok.eant", cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.decode().split() == [f"N{ident}/2", "Ix", f"JR{ident}"]
    # The largest id of 4,300 digits: a mutation that needs a new id has none to give.
    (tmp_path / "top.eant").write_text(f"N{'9' * 4300}/2 Ix Iy\n")
    r = eant("mutate", "top.eant", "--seed", "1", "--op", "add-subnetwork", cwd=tmp_path)
    err = one_line(r, status=1)
    assert err.startswith("top.eant: no new neuron id: every id of at most 4,300 digits")


@pytest.mark.parametrize(
    ("text", "status", "shown"),
    [
        (f"N0/1 Ix={BIG}\n", 1, "error[non-finite]"),  # 1e5000: infinite
        (f"N0/1 Ix=1e{BIG}\n", 1, "error[non-finite]"),
        (f"N0/1 Ix=1e-{BIG}\n", 0, "Ix=0"),  # rounds to 0
        (f"N0/1 Ix=0.{'0' * 5000}1\n", 0, "Ix=0"),
        (f"N0/1 Ix={BIG}.{BIG}e-{BIG}\n", 0, "Ix=0"),
        (f"N0/1 Ia{BIG}\n", 0, f"Ia{BIG}"),  # a name of any length, digits and all
        (f"N0/1:a{BIG} Ix\n", 0, f"N0/1:a{BIG}"),  # fmt keeps a name it does not know
    ],
    ids=["mantissa", "exponent", "tiny", "long-fraction", "all", "input-name", "activation"],
)
def test_long_weights_and_names_are_read_as_the_language_says(tmp_path, text, status, shown):
    (tmp_path / "w.eant").write_text(text)
    r = eant("fmt", "w.eant", cwd=tmp_path)
    out = (r.stdout + r.stderr).decode()
    assert r.returncode == status and shown in out and "Traceback" not in out, out[:300]


def test_a_failed_write_names_its_file(tmp_path, monkeypatch):
    # A full disk fails the write or the fsync with an OSError without a file name: the
    # atomic writer names the file it was writing, not "standard output".
    import errno

    from eantlang import fileio

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(fileio.os, "fsync", full)
    target = tmp_path / "history.csv"
    with pytest.raises(OSError) as caught:
        fileio.atomic_write(target, "x\n")
    assert caught.value.filename == str(target) and caught.value.errno == errno.ENOSPC
    assert not target.exists() and not fileio.stray_temporaries(tmp_path)


@pytest.fixture
def small_disk(tmp_path):
    """A file system of 64 KiB (a tmpfs; skipped where none can be mounted), grown by
    calling the fixture's value with a size."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mount = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(disk)], capture_output=True
    )
    if mount.returncode != 0:
        pytest.skip("cannot mount a tmpfs here")

    def grow(size: str) -> None:
        subprocess.run(["mount", "-o", f"remount,size={size}", str(disk)], check=True)

    grow.path = disk
    try:
        yield grow
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=False)


def test_a_full_disk_during_a_run_is_one_line_and_the_run_resumes(tmp_path, small_disk):
    from eantlang.fileio import stray_temporaries

    argv = ["evolve", "crawler", "--budget", "3000", "--steps", "50", "--quiet", "--seed", "3"]
    ref = eant(*argv, "--out", "ref", cwd=tmp_path)
    assert ref.returncode == 0, ref.stderr
    err = one_line(eant(*argv, "--out", "disk/run", cwd=tmp_path))
    assert err.startswith("eant evolve: error: disk/run/") and "No space left on device" in err
    assert err.rstrip().endswith("continue with: eant evolve --resume disk/run once there is space")
    run = small_disk.path / "run"
    assert ".eant-" not in err and not stray_temporaries(run)
    small_disk("8m")
    r = eant("evolve", "--resume", "disk/run", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in (tmp_path / "ref").iterdir())
    assert sorted(p.name for p in run.iterdir()) == names
    for name in names:
        if not name.startswith("timings."):  # measurements: the only bytes that differ
            assert (run / name).read_bytes() == (tmp_path / "ref" / name).read_bytes(), name
