"""Child processes that end with eantlang: worker processes and the ``dot`` program.

A process eantlang starts must not outlive it, however it ends — SIGTERM, SIGKILL or
Ctrl-C (``docs/reliability.md``, "Processes"):

- :func:`die_with_parent` (Linux ``prctl(PR_SET_PDEATHSIG)``, through :mod:`ctypes`) makes
  the kernel send SIGKILL to the calling process when its parent dies; a child calls it
  first thing (``preexec_fn`` of ``dot``, the initializer of every worker), and exits at
  once if its parent is already gone.
- :func:`worker_init` is the initializer of eantlang's worker processes: it also ignores
  SIGINT, so that Ctrl-C in a terminal (which signals the whole process group) reaches the
  parent alone, which shuts the pool down and prints one line, never a worker's traceback.

This module is the bottom layer: it imports nothing of eantlang.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import signal
import sys

__all__ = ["die_with_parent", "worker_init"]

_PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int | None = None) -> None:
    """Have the kernel kill this process (SIGKILL) when its parent dies (Linux; elsewhere
    nothing).  ``parent``: the pid the parent had; if this process was already handed to
    another parent, it exits now."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError, TypeError):
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if parent is not None and os.getppid() != parent:
        os._exit(1)


def worker_init(parent: int) -> None:
    """The initializer of a worker process of ``parent``: dies with it, ignores SIGINT."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent)
