"""SIGKILL at random points of a run, then ``--resume``: the files of the uninterrupted run.

A kill can land anywhere — between checkpoints, inside an atomic write, while the
results are written — and resuming must still give, byte for byte, what a run that was never
interrupted gives (docs/reliability.md, "Resume").  Each case draws its kill time from its
own seed, uniformly over the uninterrupted run's wall time, so the suite covers every phase
of a run over its cases.  Slow (a subprocess per case): ``pytest -m slow``.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ARGS = ["evolve", "crawler", "--seed", "5", "--budget", "3000", "--target", "1", "--quiet"]
ENV = dict(os.environ, PYTHONPATH=str(ROOT))


def _eant(*args: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "eantlang", *args]
    return subprocess.Popen(cmd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


@pytest.fixture(scope="module")
def whole(tmp_path_factory) -> tuple[Path, float]:
    out = tmp_path_factory.mktemp("whole") / "run"
    start = time.monotonic()
    proc = _eant(*ARGS, "--out", str(out))
    assert proc.wait(timeout=600) == 0, proc.stderr.read().decode()
    return out, time.monotonic() - start


@pytest.mark.slow
@pytest.mark.parametrize("case", range(24))
def test_killed_anywhere_resumes_to_the_uninterrupted_files(case, whole, tmp_path):
    reference, seconds = whole
    cut = tmp_path / "run"
    delay = random.Random(case).uniform(0.0, seconds)
    proc = _eant(*ARGS, "--out", str(cut))
    try:
        proc.wait(timeout=delay)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGKILL)
    proc.wait()
    if not (cut / "settings.json").exists():
        return  # killed before the run directory existed: nothing to resume, nothing lost
    again = _eant("evolve", "--resume", str(cut), "--quiet")
    assert again.wait(timeout=600) == 0, again.stderr.read().decode()
    assert sorted(p.name for p in cut.iterdir()) == sorted(p.name for p in reference.iterdir())
    for path in reference.iterdir():
        if path.name not in ("timings.csv", "timings.json"):  # measurements
            assert (cut / path.name).read_bytes() == path.read_bytes(), (path.name, delay)
