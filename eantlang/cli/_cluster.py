"""``eant evolve --scheduler ADDRESS``: a run's evaluations on a Dask cluster.

The engine takes any :class:`concurrent.futures.Executor`; this module gives it one over a
``distributed.Client`` connected to a running scheduler (``dask scheduler``, or any of
Dask's deployments).  Connecting is checked before the run starts, each failure one line
naming the address (exit 2):

- ``distributed`` missing: which extra to install (``pip install 'eantlang[dask]'``);
- an address that is none, a scheduler that does not answer within Dask's connect timeout
  (``distributed.comm.timeouts.connect``, 30 s by default), a scheduler without workers
  within the same time;
- a worker whose eantlang is not the client's version (or has none): the jobs are eantlang's
  functions, pickled by reference, and a result is only the client's result bit for bit when
  the same code computes it.

Only pure work goes to the cluster (one chunk of exploitation phases per worker and
generation); the run directory, its checkpoints and its lock stay on the client.  A worker
lost in the middle of a run costs nothing: the scheduler gives its work to another worker
and the result is the same.  When the cluster cannot finish the work (the scheduler lost, a
job that killed workers again and again), :func:`lost_errors` names what the command stops
on with a resume hint, the run's last checkpoint kept.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import logging
from concurrent.futures import Executor

from .._version import __version__
from ._common import USAGE, CliError, shown

__all__ = [
    "INSTALL_HINT",
    "ClusterExecutor",
    "ClusterLost",
    "add_scheduler_option",
    "connect",
    "lost_errors",
]

INSTALL_HINT = "pip install 'eantlang[dask]'"


class ClusterLost(ConnectionError):
    """The scheduler no longer answers in the middle of a run."""


def add_scheduler_option(parser: argparse.ArgumentParser) -> None:
    """``--scheduler ADDRESS`` of ``eant evolve``."""
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="evaluate on the Dask cluster of the scheduler at ADDRESS (tcp://HOST:PORT; "
        f"needs {INSTALL_HINT} here and the same eantlang on every worker); the same "
        "result as in this process",
    )


class ClusterExecutor(Executor):
    """A :class:`~concurrent.futures.Executor` over a ``distributed.Client``: every job
    submitted as impure (a key of its own, never deduplicated by hashing its arguments), its
    number of workers the cluster's threads at the time it is asked (the engine splits a
    generation into that many chunks)."""

    def __init__(self, client, log_level: int = logging.NOTSET) -> None:
        self.client = client
        self._log_level = log_level  # logging.disable's level before connecting
        self.address = client.scheduler.address
        self._inner = client.get_executor(pure=False)

    @property
    def _max_workers(self) -> int:  # read by evolution.parallel.workers
        try:
            return max(1, sum(self.client.nthreads().values()))
        except OSError as exc:  # the scheduler went away
            raise ClusterLost(str(exc)) from None

    def submit(self, fn, /, *args, **kwargs) -> concurrent.futures.Future:
        return self._inner.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Cancel what is still queued (``cancel_futures``, or always when not waiting)
        and close the client; the cluster itself keeps running."""
        try:
            self._inner.shutdown(wait=wait and not cancel_futures)
        finally:
            self.client.close()
            logging.disable(self._log_level)


def _distributed():
    try:
        import distributed
    except ImportError:
        raise CliError(
            "eant evolve: error: --scheduler needs distributed, which is not installed; "
            f"install it with: {INSTALL_HINT}",
            USAGE,
        ) from None
    return distributed


def _check_address(address: str) -> None:
    """A Dask address (``tcp://HOST:PORT``, ``tls://``, ...) with a port in range."""
    from distributed.comm.addressing import parse_address, parse_host_port
    from distributed.comm.registry import get_backend

    try:
        scheme, location = parse_address(address, strict=True)
        get_backend(scheme)  # a known protocol
        if scheme == "inproc":
            raise ValueError("an inproc address is of the process that made it")
        if scheme in ("tcp", "tls"):
            _, port = parse_host_port(location)
            if not 0 < int(port) < 65536:
                raise ValueError(f"port {port} is out of 1..65535")
    except (ValueError, TypeError) as exc:
        raise CliError(
            f"eant evolve: error: --scheduler {shown(address) or repr(address)}: not a scheduler "
            f"address ({shown(exc)}); give tcp://HOST:PORT",
            USAGE,
        ) from None


def check_versions(versions: dict, address: str) -> None:
    """Refuse a cluster whose workers' eantlang is not this one (``versions`` as
    ``Client.get_versions(packages=["eantlang"])`` gives them)."""
    for worker, info in sorted(versions.get("workers", {}).items()):
        theirs = (info or {}).get("packages", {}).get("eantlang")
        if theirs != __version__:
            has = "has no eantlang" if theirs is None else f"has eantlang {theirs}"
            raise CliError(
                f"eant evolve: error: --scheduler {shown(address)}: the worker {worker} {has}; "
                f"install eantlang {__version__} (this one) on every worker",
                USAGE,
            )


def connect(address: str) -> ClusterExecutor:
    """An executor on the cluster of the scheduler at ``address``, checked: reachable within
    Dask's connect timeout, at least one worker, every worker's eantlang this version."""
    distributed = _distributed()
    import dask.config
    from dask.utils import parse_timedelta

    _check_address(address)
    timeout = parse_timedelta(dask.config.get("distributed.comm.timeouts.connect"), "s")
    # distributed logs every failed attempt and a lost scheduler with tracebacks (its
    # loggers each with a level of their own); the command says each in one line instead:
    # no logging in this process until the executor is shut down.
    level = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    client = None
    try:
        try:
            client = distributed.Client(address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise CliError(
                f"eant evolve: error: --scheduler {shown(address)}: no Dask scheduler answered "
                f"within {timeout:g} s ({type(exc).__name__})",
                USAGE,
            ) from None
        except (ValueError, TypeError, ImportError) as exc:  # a protocol that cannot serve
            raise CliError(
                f"eant evolve: error: --scheduler {shown(address)}: cannot connect "
                f"({type(exc).__name__}: {shown(exc)})",
                USAGE,
            ) from None
        try:
            client.wait_for_workers(1, timeout=timeout)
        except (OSError, TimeoutError):
            raise CliError(
                f"eant evolve: error: --scheduler {shown(address)}: the scheduler has no "
                f"workers (waited {timeout:g} s); start some with: dask worker {address}",
                USAGE,
            ) from None
        check_versions(client.get_versions(packages=["eantlang"]), address)
    except BaseException:
        if client is not None:
            client.close()
        logging.disable(level)
        raise
    return ClusterExecutor(client, level)


def lost_errors(executor: Executor | None) -> tuple[type[BaseException], ...]:
    """What a run on ``executor`` stops on when its cluster cannot finish the work: a job
    that killed workers again and again, futures cancelled because the scheduler went away,
    a closed connection, a scheduler that no longer answers.  None for another executor."""
    if not isinstance(executor, ClusterExecutor):
        return ()
    from distributed import KilledWorker
    from distributed.client import FutureCancelledError
    from distributed.comm import CommClosedError

    return (
        KilledWorker,
        FutureCancelledError,
        concurrent.futures.CancelledError,
        CommClosedError,
        ClusterLost,
    )
