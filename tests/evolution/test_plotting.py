"""eantlang.pictures.plotting: figures without pyplot, written atomically, the format by
extension."""

from __future__ import annotations

import subprocess
import sys

import pytest

from eantlang.fileio import stray_temporaries
from eantlang.pictures.plotting import MARGINS, figure, save


def test_format_follows_the_extension(tmp_path):
    fig, ax = figure()
    ax.plot([0, 1, 2], [1, 0, 1])
    save(fig, tmp_path / "a.png")
    save(fig, tmp_path / "a.svg")
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / "a.svg").read_bytes()[:2000]
    assert stray_temporaries(tmp_path) == []


def test_rows_share_x_and_margins_apply():
    fig, axes = figure(3, sharex=True, top=0.8)
    assert len(axes) == 3
    assert axes[0].get_shared_x_axes().joined(axes[0], axes[2])
    assert fig.subplotpars.top == pytest.approx(0.8)
    assert fig.subplotpars.left == pytest.approx(MARGINS["left"])


def test_a_failed_save_leaves_the_old_file(tmp_path):
    target = tmp_path / "plot.png"
    target.write_bytes(b"old")
    fig, ax = figure()
    ax.plot([0, 1], [0, 1])
    with pytest.raises(ValueError):
        save(fig, tmp_path / "plot.notaformat")
    save(fig, target)
    assert target.read_bytes()[:4] == b"\x89PNG"
    (tmp_path / "other.png").write_bytes(b"old")
    fig.savefig = _raise  # a drawing error after the file was opened
    with pytest.raises(RuntimeError):
        save(fig, tmp_path / "other.png")
    assert (tmp_path / "other.png").read_bytes() == b"old"
    assert stray_temporaries(tmp_path) == []


def _raise(*args, **kwargs):
    raise RuntimeError("drawing failed")


def test_a_run_writes_its_plots_without_pyplot(tmp_path):
    """The run's plots go through :func:`figure`: pyplot (its global figure manager and
    backend selection) is never imported."""
    code = (
        "import sys\n"
        "from eantlang.cli import main\n"
        f"assert main(['evolve', 'crawler', '--seed', '0', '--budget', '60', '--quiet',"
        f" '--out', {str(tmp_path / 'run')!r}]) == 0\n"
        "assert 'matplotlib.figure' in sys.modules\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    for name in ("fitness.png", "waveforms.png"):
        assert (tmp_path / "run" / name).read_bytes()[:4] == b"\x89PNG"
