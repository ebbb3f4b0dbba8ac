"""Progress off a terminal: plain log lines every few seconds, no
control characters; nothing when quiet."""

import io
import math

from eantlang.evolution.engine import GenerationRecord
from eantlang.evolution.progress import progress_bar, progress_lines


def record(interactions, best=1.5, structures=3):
    return GenerationRecord(1, interactions, best, structures, 9.0, 9)


def test_plain_lines_at_most_every_interval():
    now = [0.0]
    out = io.StringIO()
    report = progress_lines(1000, label="crawler", stream=out, interval=5, clock=lambda: now[0])
    for t, n in [(1, 100), (4.9, 200), (5.0, 300), (7, 400), (10.5, 500)]:
        now[0] = t
        report(record(n))
    assert out.getvalue().splitlines() == [
        "crawler: 300/1,000 interactions (30%), best 1.5, 3 structures, 5 s",
        "crawler: 500/1,000 interactions (50%), best 1.5, 3 structures, 10 s",
    ]


def test_no_best_yet_and_overshoot():
    now = [10.0]
    out = io.StringIO()
    report = progress_lines(100, stream=out, interval=1, clock=lambda: now[0])
    now[0] = 12
    report(record(150, best=math.nan))
    assert out.getvalue() == "evolving: 100/100 interactions (100%), best -, 3 structures, 2 s\n"


def test_not_a_terminal_gives_lines_and_quiet_nothing():
    out = io.StringIO()  # isatty() is False
    with progress_bar(10, stream=out, quiet=True) as update:
        update(record(5))
    assert out.getvalue() == ""
    with progress_bar(10, stream=out) as update:
        assert update.__name__ == "report"
    assert "\x1b" not in out.getvalue()


def test_fitness_plot_has_target_line_units_and_interactions(tmp_path, monkeypatch):
    import matplotlib.figure

    from eantlang.evolution.results import fitness_unit, plot_fitness
    from eantlang.tasks.registry import make_task

    seen = {}

    def savefig(fig, path, **kw):
        (ax,) = fig.axes
        seen["x"], seen["y"] = ax.get_xlabel(), ax.get_ylabel()
        seen["lines"] = [line.get_label() for line in ax.get_lines()]
        open(path, "wb").close()

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)
    crawler = make_task("crawler")
    assert fitness_unit(crawler) == "average velocity, cm per step"
    assert fitness_unit(make_task("xor")) == "4 − sum of squared errors"
    history = [record(10, 0.5), record(20, 1.9)]
    plot_fitness(history, tmp_path / "f.png", target=crawler.target, unit=fitness_unit(crawler))
    assert seen["x"] == "interactions (trials)"
    assert seen["y"] == "best fitness (average velocity, cm per step)"
    assert seen["lines"] == ["best fitness", f"target {crawler.target:.4g}"]
    plot_fitness(history, tmp_path / "g.png")
    assert seen["lines"] == ["best fitness"] and seen["y"] == "best fitness"
