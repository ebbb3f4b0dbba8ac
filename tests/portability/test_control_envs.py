"""What of the byte promise holds for MuJoCo and Box2D environments (docs/reliability.md).

- On one machine a seed gives the same files for any number of workers, MuJoCo and Box2D
  alike: the episodes of a trial are seeded by their row, and every environment is reset
  with its seed.
- Across CPUs MuJoCo's results are not promised: its physics calls the C library's
  ``sin``, ``cos`` and ``exp``, whose variant glibc picks by CPU feature, and a Swimmer-v5
  run with those variants narrowed differs in its last bits.  The test says so, so that the
  page is corrected if a MuJoCo release stops depending on them.
- The Box2D runs here give the same files narrowed; docs/reliability.md says what that
  does and does not promise.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from .narrow import narrowed_env

ROOT = Path(__file__).resolve().parents[2]
MEASURED = {"timings.csv", "timings.json"}

MUJOCO = {
    "swimmer": [
        *("gym:Swimmer-v5", "--seed", "2", "--budget", "24", "--episodes", "1"),
        *("--steps", "200"),
    ],
    "pendulum": ["gym:InvertedDoublePendulum-v5", "--seed", "2", "--budget", "300"],
}
BOX2D = {
    "lander": [
        *("gym:LunarLander-v3", "--env-kwargs", json.dumps({"continuous": True})),
        *("--seed", "2", "--budget", "60", "--episodes", "2", "--steps", "300"),
    ],
    "walker": [
        *("gym:BipedalWalker-v3", "--seed", "2", "--budget", "24", "--episodes", "1"),
        *("--steps", "300"),
    ],
}


def _needs(module: str, extra: str) -> None:
    pytest.importorskip(module, reason=f"needs the {extra} extra: pip install 'eantlang[{extra}]'")


def _run(out: Path, args: list[str], env: dict[str, str] | None = None) -> dict[str, str]:
    env = dict(os.environ if env is None else env, MUJOCO_GL="egl")
    done = subprocess.run(
        [sys.executable, "-m", "eantlang", "evolve", *args, "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(out.iterdir())
        if p.is_file() and p.name not in MEASURED
    }


@pytest.mark.parametrize("name", [*MUJOCO, *BOX2D])
def test_the_same_seed_gives_the_same_files_for_any_workers(tmp_path, name):
    if name in MUJOCO:
        _needs("mujoco", "mujoco")
    else:
        _needs("Box2D", "box2d")
    args = {**MUJOCO, **BOX2D}[name]
    one = _run(tmp_path / "one", args)
    two = _run(tmp_path / "two", [*args, "--workers", "2"])
    assert one and one == two


def test_a_mujoco_run_depends_on_the_c_librarys_variants(tmp_path):
    _needs("mujoco", "mujoco")
    here = _run(tmp_path / "here", MUJOCO["swimmer"])
    narrowed = _run(tmp_path / "narrowed", MUJOCO["swimmer"], narrowed_env())
    if here == narrowed:
        pytest.fail(
            "a narrowed Swimmer-v5 run now gives the same files: docs/reliability.md says "
            "MuJoCo's results depend on the C library's CPU variants; correct it"
        )
    # Only the last bits differ: the same generations, the same sizes.
    a = (tmp_path / "here" / "history.csv").read_text().splitlines()
    b = (tmp_path / "narrowed" / "history.csv").read_text().splitlines()
    assert len(a) == len(b) and a[0] == b[0]
    for x, y in zip(a[1:], b[1:], strict=True):
        for u, v in zip(x.split(","), y.split(","), strict=True):
            assert float(u) == pytest.approx(float(v), rel=1e-9)


@pytest.mark.parametrize("name", list(BOX2D))
def test_the_box2d_runs_give_the_same_files_narrowed(tmp_path, name):
    _needs("Box2D", "box2d")
    here = _run(tmp_path / "here", BOX2D[name])
    assert here == _run(tmp_path / "narrowed", BOX2D[name], narrowed_env())
