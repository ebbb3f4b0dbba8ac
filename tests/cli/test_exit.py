"""The ``eant`` console script's exit (:func:`eantlang.cli.leave`): the status, every byte of
output, atexit functions and running threads kept, without the interpreter's teardown."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from eantlang.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted(str(p) for p in (ROOT / "examples").glob("*.eant"))


def _eant(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "eantlang", *args], capture_output=True, text=True, **kw
    )


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)


def test_the_status_of_each_kind_of_ending(tmp_path):
    bad = tmp_path / "bad.eant"
    bad.write_text("genome g { inputs x\n outputs 1\n N0/2 Ix }\n")
    assert _eant("check", *EXAMPLES).returncode == 0
    assert _eant("check", str(bad)).returncode == 1
    assert _eant("check", str(tmp_path / "missing.eant")).returncode == 2
    assert _eant("--version").returncode == 0


def test_all_the_output_arrives(capsys):
    assert main(["fmt", *EXAMPLES]) == 0
    expected = capsys.readouterr().out
    proc = _eant("fmt", *EXAMPLES)
    assert proc.returncode == 0 and proc.stderr == ""
    assert proc.stdout == expected and len(expected) > 1000


def test_a_reader_that_goes_away_is_no_error():
    cmd = f"{sys.executable} -m eantlang fmt {' '.join(EXAMPLES * 20)} | head -c 10"
    proc = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == "" and len(proc.stdout) == 10


def test_atexit_functions_run_and_the_status_is_kept():
    proc = _python(
        "import atexit\n"
        "atexit.register(print, 'atexit ran')\n"
        "from eantlang.cli import leave\n"
        "print('before', end=' ')\n"
        "leave(3)\n"
    )
    assert proc.returncode == 3
    assert proc.stdout == "before atexit ran\n"


def test_a_running_thread_is_waited_for():
    proc = _python(
        "import threading, time\n"
        "t = threading.Thread(target=lambda: (time.sleep(0.3), print('thread done')))\n"
        "t.start()\n"
        "from eantlang.cli import leave\n"
        "leave(4)\n"
    )
    assert proc.returncode == 4
    assert proc.stdout == "thread done\n"
