"""The run directory: where a run's files live, and who may write there.

``evolve(..., out=DIR)`` creates the directory (or takes an empty one), writes
``settings.json`` first, then ``checkpoint.json`` and ``history.csv`` after every exploration
generation and the result files at the end (:data:`RUN_FILES`).  A directory that already
holds a run is refused (:class:`RunError`) — work is never lost — unless ``force`` asks to
replace a *finished* run; ``resume`` reopens a directory, first deleting the temporary files
of writes that a SIGKILL interrupted (:func:`eantlang.fileio.remove_stray_temporaries`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from ..errors import EantError
from ..fileio import remove_stray_temporaries
from .checkpoint import CHECKPOINT, SETTINGS, write_settings

__all__ = ["RUN_FILES", "SUMMARY", "RunError", "create", "reopen"]

SUMMARY = "summary.json"

#: The files of a run directory, as :func:`eantlang.evolution.evolve` and
#: :func:`eantlang.evolution.resume` write them (the task's own files come on top:
#: :meth:`eantlang.tasks.base.Task.artifacts`).
RUN_FILES = (
    SETTINGS,
    CHECKPOINT,
    "history.csv",
    "best.eant",
    "fitness.png",
    "best.svg",
    "waveforms.png",
    SUMMARY,
)


class RunError(EantError, ValueError):
    """A run cannot start: bad seed, a run directory that already holds a run, ..."""


def create(out: str | os.PathLike[str], settings: dict[str, Any], *, force: bool = False) -> Path:
    """Make ``out`` the directory of a new run with ``settings`` (written to
    ``settings.json`` before any work is done); returns its path.

    A directory that already holds a run is refused; with ``force``, a *finished* run there
    is replaced (its run files are deleted first; other files stay); an unfinished one is
    still refused — resume it, or delete it.
    """
    out = Path(out)
    if (out / SETTINGS).exists():
        if not force:
            raise RunError(
                f"{out}: already holds a run; resume it with --resume {out}, replace it "
                "with --force if it is finished, or choose another output directory"
            )
        _replace_finished(out)
    else:
        # Left by a replaced run (settings.json is always written first, deleted first):
        # a stale checkpoint would mislead resume, a stale summary a reader.
        for name in (CHECKPOINT, SUMMARY):
            (out / name).unlink(missing_ok=True)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunError(f"{out}: cannot create the run directory: {exc.strerror}") from None
    write_settings(out, settings)
    return out


def reopen(out: str | os.PathLike[str]) -> Path:
    """The directory ``out`` of a run to resume, its stray temporary files deleted."""
    out = Path(out)
    # Left by a write that SIGKILL interrupted: never part of the run's files.
    remove_stray_temporaries(out)
    return out


def _replace_finished(out: Path) -> None:
    """Delete the run files of the finished run in ``out``; refuse an unfinished run."""
    path = out / CHECKPOINT
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        finished = isinstance(data, dict) and data.get("finished") is True
    except FileNotFoundError:
        finished = False
    except (OSError, UnicodeDecodeError, ValueError):
        raise RunError(
            f"{out}: --force replaces only a finished run, and {CHECKPOINT} cannot be read; "
            "delete the directory yourself if the run is of no use"
        ) from None
    if not finished:
        raise RunError(
            f"{out}: holds an unfinished run; continue it with --resume {out} (--force "
            "replaces only a finished run), or delete the directory yourself"
        )
    try:
        # settings.json first: from then on the directory holds no run.
        for name in RUN_FILES:
            (out / name).unlink(missing_ok=True)
    except OSError as exc:
        raise RunError(f"{out}: cannot replace the finished run: {exc.strerror}") from None
