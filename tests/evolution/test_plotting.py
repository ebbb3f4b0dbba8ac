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


def test_the_y_label_beside_wide_tick_labels_is_not_cut(tmp_path):
    from eantlang.pictures.plotting import fit_left_margin

    fig, ax = figure()
    ax.plot([0, 1000], [0, 100_000])
    ax.set_ylabel("best fitness (actions balanced)")
    fit_left_margin(fig, ax)
    assert fig.subplotpars.left > MARGINS["left"]
    fig.canvas.draw()  # where the labels are: known after a drawing pass
    renderer = fig.canvas.get_renderer()
    label = ax.yaxis.label.get_window_extent(renderer)
    ticks = [t.get_window_extent(renderer) for t in ax.get_yticklabels() if t.get_text()]
    assert label.x0 >= 0 and label.x1 <= min(t.x0 for t in ticks)


def test_fitness_png_names_the_strategy_and_what_it_counts(tmp_path, monkeypatch):
    from eantlang.evolution import EvolutionConfig, evolve, results
    from eantlang.pictures import plotting
    from eantlang.tasks.gym import GymTask
    from eantlang.tasks.xor import XorTask

    drawn = []
    monkeypatch.setattr(plotting, "fitness_figure", lambda *a, **k: drawn.append(k))
    for task, strategy in ((XorTask(), "cmaes"), (GymTask("CartPole-v1", episodes=1), "es")):
        r = evolve(task, EvolutionConfig(budget=20, strategy=strategy), seed=0)
        (tmp_path / strategy).mkdir()
        results.write_results(tmp_path / strategy, r, task)
    assert drawn[0]["title"] == "EANT2 (CMA-ES) on xor"
    assert drawn[0]["xlabel"] == "interactions (trials)"
    assert drawn[1]["title"] == "EANT (self-adaptive ES) on gym:CartPole-v1"
    assert drawn[1]["xlabel"] == "interactions (episodes)"
