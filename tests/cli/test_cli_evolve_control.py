"""``eant evolve --keep-going`` and ``--time-limit``: evolving past the target (recorded in
settings.json only when given) and a clean stop at a generation boundary, resumable to the
files of the uninterrupted run."""

from __future__ import annotations

import json
from pathlib import Path

from eantlang.cli import main

XOR = ["evolve", "xor", "--seed", "0", "--quiet"]


def _files(d: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(d.iterdir())}


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def test_keep_going_spends_the_budget_and_is_recorded(tmp_path, capsys):
    status, out, _ = run(capsys, *XOR, "--budget", "900", "--keep-going", "--out", tmp_path / "k")
    assert status == 0 and "solved after 900 interactions" in out
    assert json.loads((tmp_path / "k" / "settings.json").read_text())["config"]["keep_going"]
    status, out, _ = run(capsys, *XOR, "--budget", "900", "--out", tmp_path / "s")
    assert status == 0 and "solved after 771 interactions" in out
    assert "keep_going" not in (tmp_path / "s" / "settings.json").read_text()
    # The run file says it too, and beside --resume the flag must agree with the record.
    status, dumped, _ = run(capsys, "evolve", "--dump-config", "--resume", tmp_path / "k")
    assert status == 0 and "keep_going = true" in dumped.splitlines()
    status, _, err = run(capsys, "evolve", "--resume", tmp_path / "s", "--keep-going")
    assert status == 2 and len(err.splitlines()) == 1
    assert err.startswith("eant evolve: error: --keep-going contradicts the recorded run")


def test_a_time_limit_stops_at_a_generation_and_resumes_to_the_same_files(tmp_path, capsys):
    cut, whole = tmp_path / "cut", tmp_path / "whole"
    status, out, err = run(capsys, *XOR, "--budget", "500", "--time-limit", "1e-9", "--out", cut)
    assert status == 0 and out == ""
    assert err == (
        "eant evolve: time limit of 1e-09 s reached after generation 0; continue with: "
        f"eant evolve --resume {cut}\n"
    )
    data = json.loads((cut / "checkpoint.json").read_text())
    assert data["generation"] == 1 and not data["finished"]
    assert not (cut / "summary.json").exists()
    assert "time_limit" not in (cut / "settings.json").read_text()
    assert run(capsys, "evolve", "--resume", cut, "--quiet")[0] == 0
    assert run(capsys, *XOR, "--budget", "500", "--out", whole)[0] == 0
    assert _files(cut) == _files(whole)


def test_a_bad_time_limit_is_a_usage_error(tmp_path, capsys):
    for bad in ("0", "-1", "nan", "soon", "inf"):
        status, _, err = run(capsys, *XOR, "--time-limit", bad, "--out", tmp_path / "x")
        assert status == 2 and "--time-limit" in err and "seconds > 0" in err
        assert not (tmp_path / "x").exists()
