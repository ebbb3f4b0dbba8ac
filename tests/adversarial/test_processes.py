"""Processes that outlive eant: a run with workers stopped by SIGTERM, SIGKILL or Ctrl-C
leaves no process behind and says in one line how to continue; ``eant draw`` killed
leaves no ``dot`` (``docs/reliability.md``, "Processes").

Every command runs in a session of its own; whatever happens, the test kills that
process group at the end, and every wait is bounded.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EANT = Path(sys.executable).with_name("eant")


def _group(pgid: int) -> list[int]:
    """The live processes of the process group ``pgid`` (zombies left out)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                stat = fh.read()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if fields[0] != "Z" and int(fields[2]) == pgid:
            out.append(int(entry))
    return out


def _wait_for(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


@pytest.fixture
def session(tmp_path):
    started: list[subprocess.Popen] = []

    def start(*argv):
        env = {k: v for k, v in os.environ.items() if k != "EANT_DEBUG"}
        p = subprocess.Popen(
            [str(EANT), *map(str, argv)],
            cwd=tmp_path,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=env,
            start_new_session=True,
        )
        started.append(p)
        return p

    yield start
    for p in started:
        for pid in _group(p.pid):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        try:
            p.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.communicate(timeout=10)


def _workers_running(p) -> None:
    # The parent, two workers (and the resource tracker): the pool is up.
    assert _wait_for(lambda: len(_group(p.pid)) >= 3 or p.poll() is not None, 60)
    assert p.poll() is None, p.stderr.read().decode()
    time.sleep(0.3)


RUN = ("evolve", "crawler", "--workers", "2", "--budget", "1000000", "--out", "r", "--quiet")


def test_sigkill_of_a_run_leaves_no_worker(session):
    p = session(*RUN)
    _workers_running(p)
    os.kill(p.pid, signal.SIGKILL)
    p.wait(timeout=10)
    assert _wait_for(lambda: not _group(p.pid), 10), _group(p.pid)


@pytest.mark.parametrize(
    ("signum", "status", "word"), [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "")]
)
def test_sigterm_or_ctrl_c_stops_the_workers_with_one_line(session, signum, status, word):
    p = session(*RUN)
    _workers_running(p)
    if signum == signal.SIGINT:
        os.killpg(p.pid, signum)  # Ctrl-C in a terminal signals the whole foreground group
    else:
        os.kill(p.pid, signum)
    _, err = p.communicate(timeout=30)
    text = err.decode()
    assert p.returncode == status, text
    assert "Traceback" not in text, text
    assert "continue with: eant evolve --resume r" in text
    assert word in text
    assert len(text.splitlines()) == 1, text
    assert _wait_for(lambda: not _group(p.pid), 10), _group(p.pid)


def test_a_killed_worker_is_one_line_with_a_resume_hint(session):
    p = session(*RUN)
    _workers_running(p)
    workers = [pid for pid in _group(p.pid) if pid != p.pid]
    for pid in workers:
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as fh:
                cmd = fh.read()
        except OSError:
            continue
        if b"resource_tracker" not in cmd:
            os.kill(pid, signal.SIGKILL)
            break
    _, err = p.communicate(timeout=60)
    text = err.decode()
    assert p.returncode == 2, text
    assert len(text.splitlines()) == 1, text
    assert "internal error" not in text
    assert "a worker process died" in text and "eant evolve --resume r" in text
    assert _wait_for(lambda: not _group(p.pid), 10), _group(p.pid)


@pytest.mark.skipif(shutil.which("dot") is None, reason="needs graphviz's dot")
def test_a_killed_draw_leaves_no_dot(session, tmp_path):
    # A genome whose layout keeps dot busy for a while.
    genes = " ".join(f"N{k}/2 Ix JR{(k * 7) % 400}" for k in range(400))
    (tmp_path / "big.eant").write_text(f"N9999/400 {genes}\n")
    p = session("draw", "big.eant", "-o", "big.svg")
    assert _wait_for(lambda: len(_group(p.pid)) >= 2 or p.poll() is not None, 30)
    if p.poll() is not None:
        pytest.skip("dot finished before it could be killed")
    os.kill(p.pid, signal.SIGKILL)
    p.wait(timeout=10)
    assert _wait_for(lambda: not _group(p.pid), 10), _group(p.pid)
