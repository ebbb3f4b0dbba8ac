"""Writing files whole or not at all: the one atomic writer of eantlang.

Every file eantlang writes (run files, formatted genomes, drawings, plots) goes through
:func:`atomic_write` or :func:`atomic_path`: the content goes to a temporary file in the
target's directory, is flushed to disk, and replaces the target by one ``rename`` — a reader,
or a run resumed after SIGKILL, never sees half a file.

- Temporary names are unique per write (``tempfile.mkstemp``; prefix :data:`TEMP_PREFIX`),
  so that two writers never collide; :func:`stray_temporaries` finds those a killed process
  left behind, and :func:`remove_stray_temporaries` deletes them.
- The new file gets the permissions an ordinary ``open()`` would give it: ``0o666`` minus
  the umask for a new file, the old file's mode for a replaced one (``mkstemp`` alone would
  make every file private, 0600).
- A symbolic link is written *through* (its target is replaced, the link stays), as gofmt
  and clang-format do.

This module is the bottom layer: it imports nothing of eantlang.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

__all__ = [
    "TEMP_PREFIX",
    "atomic_path",
    "atomic_write",
    "remove_stray_temporaries",
    "stray_temporaries",
]

#: The prefix of every temporary file (``.eant-XXXXXXXX.tmp`` or ``... .png``).
TEMP_PREFIX = ".eant-"


def _umask() -> int:
    # os.umask can only be read by setting it; set it straight back.
    mask = os.umask(0o22)
    os.umask(mask)
    return mask


def _target(path: str | os.PathLike[str]) -> str:
    """The file to replace: ``path`` itself, or the file a symbolic link points to."""
    target = os.fspath(path)
    return os.path.realpath(target) if os.path.islink(target) else target


@contextlib.contextmanager
def atomic_path(
    path: str | os.PathLike[str], *, suffix: str | None = None, exclusive: bool = False
) -> Iterator[Path]:
    """A context giving a unique temporary path beside ``path`` for a writer that needs a
    file name (matplotlib's ``savefig``); on a clean exit the temporary file replaces
    ``path``, on an exception it is deleted.

    ``suffix`` (default: ``path``'s own, so that writers choosing a format by extension
    still do) ends the temporary name.  ``exclusive``: create ``path``, never replace it —
    the complete temporary file is hard-linked to the name, which fails with
    ``FileExistsError`` when the name exists (``link(2)`` is as exclusive as ``O_EXCL`` and
    the file appears whole).
    """
    target = _target(path)
    directory = os.path.dirname(os.path.abspath(target))
    end = Path(target).suffix if suffix is None else suffix
    fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=end or ".tmp", dir=directory)
    os.close(fd)
    try:
        yield Path(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        try:
            mode = os.stat(target).st_mode & 0o7777
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        os.chmod(tmp, mode)
        if exclusive:
            os.link(tmp, target)
            os.unlink(tmp)
        else:
            os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def atomic_write(
    path: str | os.PathLike[str], data: str | bytes, *, exclusive: bool = False
) -> None:
    """Write ``data`` (text as UTF-8 with the newlines given, or bytes) to ``path``
    atomically: a temporary file, fsync, rename (see the module docstring); ``exclusive``:
    only if ``path`` does not exist yet (else ``FileExistsError``)."""
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    with atomic_path(path, suffix=".tmp", exclusive=exclusive) as tmp, open(tmp, "wb") as fh:
        fh.write(raw)


def stray_temporaries(directory: str | os.PathLike[str]) -> list[Path]:
    """The temporary files of interrupted atomic writes in ``directory`` (sorted)."""
    try:
        names = os.listdir(directory)
    except FileNotFoundError:
        return []
    return sorted(
        Path(directory) / name
        for name in names
        if name.startswith(TEMP_PREFIX) and os.path.isfile(os.path.join(directory, name))
    )


def remove_stray_temporaries(directory: str | os.PathLike[str]) -> list[Path]:
    """Delete :func:`stray_temporaries` of ``directory``; returns what was deleted."""
    removed = []
    for path in stray_temporaries(directory):
        with contextlib.suppress(FileNotFoundError):
            path.unlink()
            removed.append(path)
    return removed
