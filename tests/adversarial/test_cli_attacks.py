"""On the command line: each attack of the hostile user's report, run
through the real ``eant`` (subprocess), ends in one clear line and exit 2 — never an
"internal error", a traceback, a file written where it must not be, or silence."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EANT = Path(sys.executable).with_name("eant")
FIG5 = str(ROOT / "examples" / "fig5.eant")
HANDMADE = str(ROOT / "examples" / "crawler_handmade.eant")


def eant(*argv, cwd, stdin=None, stdout=subprocess.PIPE):
    env = {k: v for k, v in os.environ.items() if k != "EANT_DEBUG"}
    return subprocess.run(
        [str(EANT), *map(str, argv)],
        cwd=cwd,
        input=stdin,
        stdout=stdout,
        stderr=subprocess.PIPE,
        env=env,
        timeout=300,
    )


def one_line(r, status=2):
    err = r.stderr.decode("utf-8", "replace")
    assert r.returncode == status, err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    return err


# -- 17.7: clear exit 2 instead of "internal error" --------------------------------------------


@pytest.mark.parametrize("target", ["afile", "/dev/null", "", "afile/sub"])
def test_out_that_is_no_directory(tmp_path, target):
    (tmp_path / "afile").write_text("mine\n")
    err = one_line(
        eant("evolve", "xor", "--budget", "20", "--quiet", "--out", target, cwd=tmp_path)
    )
    assert err.startswith("eant evolve: error: --out")
    assert (tmp_path / "afile").read_text() == "mine\n"


def test_out_that_cannot_be_created(tmp_path):
    # /proc refuses new entries even to root (a read-only place on any Linux).
    err = one_line(eant("evolve", "xor", "--budget", "20", "--out", "/proc/eant-run", cwd=tmp_path))
    assert err.startswith("eant evolve: error: /proc/eant-run")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_out_read_only(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        one_line(eant("evolve", "xor", "--budget", "20", "--out", ro / "run", cwd=tmp_path))
    finally:
        ro.chmod(0o755)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize(
    "argv",
    [
        ["fmt", FIG5],
        ["eval", FIG5, "--inputs", "[[1, 2]]"],
        ["draw", FIG5, "--dot"],
        ["crawl", "--optimum"],
        ["mutate", FIG5, "--seed", "1"],
    ],
)
def test_stdout_on_a_full_disk(tmp_path, argv):
    with open("/dev/full", "wb") as full:
        r = eant(*argv, cwd=tmp_path, stdout=full)
    err = one_line(r)
    assert err.startswith(f"eant {argv[0]}: error: standard output: cannot write: No space")


@pytest.mark.parametrize("budget", ['"abc"', "NaN", "1e400", "Infinity", "[1]"])
def test_resume_with_a_bad_budget_in_settings(tmp_path, budget):
    assert (
        eant("evolve", "xor", "--budget", "30", "--out", "r", "--quiet", cwd=tmp_path).returncode
        == 0
    )
    path = tmp_path / "r" / "settings.json"
    data = json.loads(path.read_text())
    text = json.dumps(data).replace(f'"budget": {data["config"]["budget"]}', f'"budget": {budget}')
    path.write_text(text)
    for name in ("checkpoint.json", "summary.json"):
        (tmp_path / "r" / name).unlink()
    err = one_line(eant("evolve", "--resume", "r", "--quiet", cwd=tmp_path))
    assert "settings.json" in err and "budget" in err


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["crawl", "--steps", "1000000000", HANDMADE], "1..1,000,000"),
        (["crawl", "--optimum", "--steps", "10000000"], "1..1,000,000"),
        (["crawl", "--optimum", "--steps", "1000000"], "needs about"),
        (["evolve", "crawler", "--steps", "1000000", "--dump-config"], "needs about"),
    ],
)
def test_resource_bounds_before_allocation(tmp_path, argv, words):
    assert words in one_line(eant(*argv, cwd=tmp_path))


# -- 17.8: stdin decoded strictly --------------------------------------------------------------

LATIN1 = b"genome a {\n  inputs x\n  N0/1 Ix  # caf\xe9\n}\n"


@pytest.mark.parametrize("command", ["check", "fmt"])
def test_stdin_is_strict_utf8_like_a_file(tmp_path, command):
    (tmp_path / "latin1.eant").write_bytes(LATIN1)
    from_file = one_line(eant(command, "latin1.eant", cwd=tmp_path))
    from_stdin = one_line(eant(command, "-", cwd=tmp_path, stdin=LATIN1))
    assert from_file == f"eant {command}: error: latin1.eant:3: not UTF-8 text (byte 38)\n"
    assert from_stdin == f"eant {command}: error: -:3: not UTF-8 text (byte 38)\n"


# -- 17.9 ----------------------------------------------------------------------------------------


def test_fmt_write_goes_through_a_symlink(tmp_path):
    (tmp_path / "real.eant").write_text("genome a {\ninputs x\n N0/1    Ix\n}\n")
    (tmp_path / "link.eant").symlink_to("real.eant")
    assert eant("fmt", "--write", "link.eant", cwd=tmp_path).returncode == 0
    assert (tmp_path / "link.eant").is_symlink()
    assert (tmp_path / "real.eant").read_text() == "genome a {\n  inputs x\n  N0/1 Ix\n}\n"


def test_written_files_honour_the_umask(tmp_path):
    (tmp_path / "a.eant").write_text("genome a {\ninputs x\n N0/1    Ix\n}\n")
    (tmp_path / "a.eant").chmod(0o644)
    assert eant("fmt", "--write", "a.eant", cwd=tmp_path).returncode == 0
    assert (tmp_path / "a.eant").stat().st_mode & 0o777 == 0o644
    assert eant("crawl", HANDMADE, "--plot", "w.png", cwd=tmp_path).returncode == 0
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "w.png").stat().st_mode & 0o777 == 0o666 & ~mask


@pytest.mark.parametrize(
    ("flag", "name"), [("--plot", "X"), ("--plot", "w.xyz"), ("--animate", "a.mp4")]
)
def test_crawl_outputs_need_a_known_extension(tmp_path, flag, name):
    err = one_line(eant("crawl", HANDMADE, flag, name, cwd=tmp_path))
    assert err.startswith(f"eant crawl: error: argument {flag}")
    assert list(tmp_path.iterdir()) == []


def test_mutate_count_is_bounded_and_quick(tmp_path):
    err = one_line(eant("mutate", FIG5, "--seed", "1", "--count", str(10**20), cwd=tmp_path))
    assert "0..1,000" in err
    r = eant("mutate", FIG5, "--seed", "1", "--count", "300", "--p-m", "0", cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.startswith(b"genome fig5 {")


def test_dot_comment_cannot_be_broken_out_of():
    from eantlang.language.parser import parse
    from eantlang.pictures.draw import drawing

    g = parse("genome a {\n  inputs x\n  N0/1 Ix\n}\n").replace(name="a\n}\ndigraph X {")
    for view in ("topology", "tree", "genome"):
        first, second = drawing(g, view).source.split("\n", 2)[:2]
        # The whole name stays in the comment line; the graph that follows is the only one
        # (its quoted name may hold line breaks: DOT strings can).
        assert first == f"// eantlang {view} view of a }} digraph X {{"
        assert second.startswith('digraph "a')


@pytest.mark.parametrize("text", [" 5 ", "1_000", "٥", "5.0", "+5"])
def test_seeds_are_parsed_strictly(tmp_path, text):
    err = one_line(eant("mutate", FIG5, "--seed", text, cwd=tmp_path))
    assert err.startswith("eant mutate: error: argument --seed: expected an integer >= 0")


def test_an_unlistable_directory_is_named(tmp_path, capsys, monkeypatch):
    # Root lists any directory: make the listing fail as it does for other users.
    from eantlang.cli import main

    (tmp_path / "d").mkdir()
    real = os.scandir

    def refuse(path="."):
        if os.fspath(path).endswith("d"):
            raise PermissionError(13, "Permission denied", os.fspath(path))
        return real(path)

    monkeypatch.setattr(os, "scandir", refuse)
    assert main(["check", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err
    assert "cannot list this directory: Permission denied" in err and "no .eant" not in err


def test_resume_with_a_deeply_nested_checkpoint(tmp_path):
    assert (
        eant("evolve", "xor", "--budget", "30", "--out", "n", "--quiet", cwd=tmp_path).returncode
        == 0
    )
    (tmp_path / "n" / "summary.json").unlink()
    (tmp_path / "n" / "checkpoint.json").write_text("[" * 100_000 + "]" * 100_000)
    err = one_line(eant("evolve", "--resume", "n", "--quiet", cwd=tmp_path))
    assert err == "eant evolve: error: n/checkpoint.json: corrupt (JSON nested too deeply)\n"
