"""The run directory: where a run's files live, who owns it, and who may write there.

``evolve(..., out=DIR)`` writes ``settings.json`` first, then a line of ``history.csv``
and of ``timings.csv`` after every exploration generation, ``checkpoint.json`` every few
seconds and after the last generation (:class:`~.observers.CheckpointWriter`), and the
result files at the end (:data:`RUN_FILES`).  The rules (``docs/reliability.md``):

- **Ownership.** ``settings.json`` is the directory's marker (format name and version): it
  is created exclusively (a complete file hard-linked to its name — as exclusive as
  ``O_EXCL``), so two runs can never both believe they started one.  eantlang writes and
  deletes only its own run files (:data:`RUN_FILES`, its temporary files), and only in a
  directory that carries its marker.  A new run goes into a directory that does not exist
  or is empty; a non-empty directory without the marker is refused (:class:`RunError`,
  naming its files) — so is ``--out ''`` in a non-empty current directory.  A directory
  with a run is refused too; ``force`` replaces a *finished* run of eantlang's own and
  nothing else.
- **Lock.** An advisory lock (``flock`` on the directory itself, so no lock file is left
  behind) is held for the whole run or resume; a second run or resume of the same
  directory is refused, naming the holder's pid (read from ``/proc/locks`` where there is
  one).  The kernel drops the lock when its process dies: no stale locks.
- **Stray temporary files** of writes that a SIGKILL interrupted are deleted when the run is
  reopened (:func:`eantlang.fileio.remove_stray_temporaries`).
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
from typing import Any

from ..errors import EantError
from ..fileio import remove_stray_temporaries
from .checkpoint import CHECKPOINT, SETTINGS, digest, loads_json, read_json_text, write_settings

__all__ = [
    "RUN_FILES",
    "SUMMARY",
    "TASK_FILES",
    "RunDirectory",
    "RunError",
    "create",
    "remove_run_files",
    "reopen",
    "run_files",
]

SUMMARY = "summary.json"

#: The files of a run directory, as :func:`eantlang.evolution.evolve` and
#: :func:`eantlang.evolution.resume` write them, in the order they are deleted: the results
#: first, the checkpoint after them (until then a finished run is still a finished run),
#: ``settings.json`` — the marker — never deleted (a replacing run writes its own over it).
RUN_FILES = (
    SUMMARY,
    "history.csv",
    "best.eant",
    "fitness.png",
    "best.svg",
    "timings.json",
    "timings.csv",
    CHECKPOINT,
    SETTINGS,
)

#: The files a task writes beside them (:meth:`eantlang.tasks.base.Task.artifacts`): only
#: a run of that task deletes them (a user's ``waveforms.png`` beside an XOR run stays).
TASK_FILES: dict[str, tuple[str, ...]] = {
    "crawler": ("waveforms.png",),
    "dpole": ("dpole.png",),
    "dpole-nv": ("dpole.png",),
}


def run_files(task: str) -> tuple[str, ...]:
    """The files a run of ``task`` writes, in the order they are deleted (the task's own
    with the results, ``checkpoint.json`` and ``settings.json`` last)."""
    return (*RUN_FILES[:-2], *TASK_FILES.get(task, ()), CHECKPOINT, SETTINGS)


class RunError(EantError, ValueError):
    """A run cannot start: bad seed, a run directory that already holds a run, a foreign or
    busy directory, ..."""


class RunDirectory:
    """An open run directory: its ``path``, locked until :meth:`close`."""

    def __init__(self, path: Path, fd: int) -> None:
        self.path, self._fd = path, fd

    def close(self) -> None:
        """Release the lock (idempotent)."""
        if self._fd >= 0:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> RunDirectory:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def create(
    out: str | os.PathLike[str], settings: dict[str, Any], *, force: bool = False
) -> RunDirectory:
    """Make ``out`` the directory of a new run with ``settings`` (written to
    ``settings.json`` before any work is done), locked; see the module docstring for what
    is refused."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise RunError(f"{out}: not a directory; give a directory for the run")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunError(f"{out}: cannot create the run directory: {exc.strerror}") from None
    rd = RunDirectory(out, _lock(out))
    try:
        replacing = _is_run(out)
        if replacing:
            if not force:
                raise RunError(
                    f"{out}: already holds a run; resume it with --resume {out}, replace it "
                    "with --force if it is finished, or choose another output directory"
                )
            _replace_finished(out)
        else:
            names = sorted(os.listdir(out))
            if names:
                shown = ", ".join(names[:5]) + (
                    f" and {len(names) - 5} more" if len(names) > 5 else ""
                )
                raise RunError(
                    f"{out}: not empty and not an eantlang run directory (it holds {shown}); "
                    "eantlang writes a run only into a new or empty directory"
                )
        try:
            # Replacing: the old marker is written over, never deleted first, so that the
            # directory is a run's at every moment (an interrupted --force is taken up by
            # --force or --resume alike).
            write_settings(out, settings, exclusive=not replacing)
        except FileExistsError:
            raise RunError(f"{out}: another run started there at the same moment") from None
        except OSError as exc:
            raise RunError(f"{out}: cannot write {SETTINGS}: {exc.strerror}") from None
    except BaseException:
        rd.close()
        raise
    return rd


def reopen(out: str | os.PathLike[str]) -> RunDirectory:
    """The directory ``out`` of a run to resume, locked, its stray temporary files deleted
    (only in a directory that carries the marker)."""
    out = Path(out)
    if not out.is_dir():
        from .checkpoint import CheckpointError

        raise CheckpointError(f"{out}: no such run directory")
    rd = RunDirectory(out, _lock(out))
    try:
        if _is_run(out):
            _check_own_files(out)
            # Left by a write that SIGKILL interrupted: never part of the run's files.
            remove_stray_temporaries(out)
    except BaseException:
        rd.close()
        raise
    return rd


def _check_own_files(out: Path) -> None:
    """Every run file in ``out`` is a regular file of its own: a symbolic link (or a FIFO,
    a directory...) put in a run file's place is refused, since writing the run's file there
    would write somewhere else (``history.csv -> /elsewhere/victim``)."""
    from .checkpoint import CheckpointError

    for name in (*RUN_FILES, *sorted({n for names in TASK_FILES.values() for n in names})):
        path = out / name
        if path.is_symlink() or (os.path.lexists(path) and not path.is_file()):
            what = "a symbolic link" if path.is_symlink() else "not a regular file"
            raise CheckpointError(
                f"{path}: is {what}; a run directory holds its own files only, and the run "
                "would write there (remove it, or copy the file it points to in its place)"
            )


def _is_run(out: Path) -> bool:
    """True when ``out`` carries eantlang's marker: a ``settings.json`` of the run format
    whose digest matches (a foreign or hand-made file is no marker)."""
    try:
        data = loads_json(read_json_text(out / SETTINGS))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return False
    return (
        isinstance(data, dict)
        and data.get("format") == "eantlang-run"
        and data.get("digest") == digest(data)
    )


def _lock(out: Path) -> int:
    """An exclusive advisory lock on the directory ``out``, or RunError naming the holder."""
    try:
        fd = os.open(out, os.O_RDONLY | os.O_DIRECTORY)
    except OSError as exc:
        raise RunError(f"{out}: cannot open the run directory: {exc.strerror}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        raise RunError(
            f"{out}: in use by another eantlang run ({_holder(out)}); wait for it to end, "
            "or stop it and resume"
        ) from None
    return fd


def _holder(out: Path) -> str:
    """Who holds the lock on ``out``: ``process <pid>`` from ``/proc/locks`` (Linux)."""
    try:
        st = os.stat(out)
        want = f"{os.major(st.st_dev):02x}:{os.minor(st.st_dev):02x}:{st.st_ino}"
        with open("/proc/locks", encoding="ascii") as fh:
            for line in fh:
                fields = line.split()
                if "FLOCK" in fields and want in fields:
                    pid = fields[fields.index(want) - 1]
                    return f"process {pid}"
    except (OSError, ValueError):
        pass
    return "another process"


def _replace_finished(out: Path) -> None:
    """Delete the run files of the run in ``out`` but its marker (:func:`create` writes the
    new settings over it): a finished run, or one that holds nothing but its settings (it
    has done no work: a run killed before its first generation ended, or a --force
    interrupted after deleting the checkpoint); refuse an unfinished run."""
    from .checkpoint import CheckpointError, read_checkpoint, read_settings

    try:
        settings = read_settings(out)
        data = read_checkpoint(out, task=settings["task"], seed=settings["seed"], settings=settings)
    except CheckpointError as exc:
        raise RunError(
            f"{out}: --force replaces only a finished run, and this one cannot be read "
            f"({exc}); delete the directory yourself if the run is of no use"
        ) from None
    worked = data is not None or any(
        os.path.lexists(out / name) for name in run_files(settings["task"])[:-1]
    )
    if worked and (data is None or not data["finished"]):
        raise RunError(
            f"{out}: holds an unfinished run; continue it with --resume {out} (--force "
            "replaces only a finished run), or delete the directory yourself"
        )
    _check_own_files(out)
    _remove(out, settings["task"])


def _remove(out: Path, task: str) -> None:
    try:
        remove_stray_temporaries(out)
        for name in run_files(task)[:-1]:  # the results, then the checkpoint; the marker kept
            (out / name).unlink(missing_ok=True)
    except OSError as exc:
        raise RunError(f"{out}: cannot replace the run: {exc.strerror}") from None


def remove_run_files(out: Path, task: str) -> None:
    """Delete the run files of the run of ``task`` in ``out`` but its ``settings.json``
    (in :func:`run_files`' order: ``summary.json`` first, so that a run interrupted here has
    not written its results, ``checkpoint.json`` last): the run starts again from its
    settings."""
    _remove(out, task)
