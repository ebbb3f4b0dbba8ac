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
- A read-only file, or one with several hard links, is not replaced (:class:`Unreplaceable`):
  renaming over it would ignore its mode, or leave its other names with the old content.

Reading goes through :func:`read_bytes`: regular files only (a FIFO would block, a device
like ``/dev/zero`` never end), and at most a given number of bytes.

This module is the bottom layer: it imports nothing of eantlang.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

__all__ = [
    "TEMP_PREFIX",
    "FileTooLarge",
    "NotRegularFile",
    "Unreplaceable",
    "atomic_path",
    "atomic_write",
    "read_bytes",
    "remove_stray_temporaries",
    "stray_temporaries",
]

#: The prefix of every temporary file (``.eant-XXXXXXXX.tmp`` or ``... .png``).
TEMP_PREFIX = ".eant-"
# The names mkstemp makes: the prefix, 8 characters of its alphabet, a suffix of ours.
_TEMP_NAME = re.compile(r"\.eant-[a-z0-9_]{8}\.[A-Za-z0-9]{1,5}", re.ASCII)


class NotRegularFile(OSError):
    """A path to read that is no regular file: a FIFO, a device, a socket."""


class FileTooLarge(OSError):
    """A file larger than its reader accepts."""


class Unreplaceable(OSError):
    """A file that an atomic write must not replace: read-only, or hard-linked."""


_KINDS = (
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def read_bytes(path: str | os.PathLike[str], *, limit: int) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    A FIFO, a device, a socket or a directory is refused at once (:class:`NotRegularFile`;
    it is opened without blocking, so a FIFO with no writer does not hang), a file larger
    than ``limit`` too (:class:`FileTooLarge`), before its content is read.  Other failures
    are the usual :class:`OSError` (``FileNotFoundError``...)."""
    name = os.fspath(path)
    fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    with os.fdopen(fd, "rb") as fh:
        mode = os.fstat(fd).st_mode
        if stat.S_ISDIR(mode):
            raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), name)
        if not stat.S_ISREG(mode):
            raise NotRegularFile(errno.EINVAL, f"{_kind(mode)}, not a regular file", name)
        data = fh.read(limit + 1)
    if len(data) > limit:
        raise FileTooLarge(errno.EFBIG, f"larger than {_size(limit)}", name)
    return data


def _size(n: int) -> str:
    return f"{n // 1024**2:,} MiB" if n >= 1024**2 else f"{n:,} bytes"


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
    _check_replaceable(target)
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
    except OSError as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if exc.filename is None or os.fspath(exc.filename) == tmp:
            # A write that failed (ENOSPC): name the file written, not its temporary name.
            raise OSError(exc.errno, exc.strerror or str(exc), target) from None
        raise
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _check_replaceable(target: str) -> None:
    """Refuse to replace a read-only file (renaming over it would ignore its mode) or one of
    several hard links (the other names would keep the old content)."""
    try:
        st = os.stat(target)
    except OSError:
        return
    if not stat.S_ISREG(st.st_mode):
        return
    if not st.st_mode & 0o222:
        raise Unreplaceable(errno.EACCES, "the file is read-only", target)
    if st.st_nlink > 1:
        raise Unreplaceable(
            errno.EMLINK,
            f"the file has {st.st_nlink} hard links, and replacing it would leave the "
            "others with the old content",
            target,
        )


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
    """The temporary files of interrupted atomic writes in ``directory`` (sorted): the
    names :func:`atomic_path` makes (``.eant-`` and 8 random characters and a suffix); a
    user's ``.eant-notes`` is none of them."""
    try:
        names = os.listdir(directory)
    except FileNotFoundError:
        return []
    return sorted(
        Path(directory) / name
        for name in names
        if _TEMP_NAME.fullmatch(name) and os.path.isfile(os.path.join(directory, name))
    )


def remove_stray_temporaries(directory: str | os.PathLike[str]) -> list[Path]:
    """Delete :func:`stray_temporaries` of ``directory``; returns what was deleted."""
    removed = []
    for path in stray_temporaries(directory):
        with contextlib.suppress(FileNotFoundError):
            path.unlink()
            removed.append(path)
    return removed
