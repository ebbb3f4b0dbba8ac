"""The ``eant`` command line (reference: ``docs/cli.md``).

Each subcommand lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a function taking the
parsed arguments and returning the exit status.  Exit status: 0 success, 1 the input has
problems, 2 usage errors and unreadable files.  Errors go to stderr, one line each, never
a traceback.  Nothing else in eantlang imports this package.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import importlib
import os
import pkgutil
import sys
from collections.abc import Sequence
from typing import NoReturn

from .. import __version__
from ..errors import ConfigurationError, EantError, GenomeSyntaxError, GenomeValidationError
from ._common import OK, PROBLEMS, USAGE, CliError, OneLineParser, ProblemsFound, fail, shown

__all__ = ["main"]

#: The subcommands in ``eant --help`` order, with their one-line help.  A command's module
#: is imported only when that command runs (or shows its own help): ``eant --help`` and
#: ``eant check`` do not pay for numpy, networkx or numba.  Modules not named here are
#: found on disk, imported for their help, and listed after.
COMMANDS: dict[str, str] = {
    "check": "parse and validate genome files",
    "fmt": "print genome files in canonical form",
    "eval": "evaluate a genome over a sequence of inputs",
    "draw": "draw a genome with graphviz (network, tree or linear genome)",
    "mutate": "print a genome after structural mutations",
    "cross": "print the crossover child of two genomes of one lineage",
    "crawl": "run one trial of the crawling robot, or print its optimum v*",
    "evolve": "evolve a controller by EANT",
    "export": "write a genome's controller as C, Python or ONNX",
    "lsp": "run the language server (LSP over stdio) for editors",
    "trial": "run one trial of a genome on a task and print its fitness",
}
ORDER = tuple(COMMANDS)


def _commands() -> list[str]:
    found = [m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_")]
    return sorted(found, key=lambda n: (ORDER.index(n) if n in ORDER else len(ORDER), n))


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``eant``.  Without ``argv``, every subcommand is registered;
    with it, only the command that ``argv`` names (the others take no arguments, enough
    for ``eant --help`` and for argparse's choice of command)."""
    parser = OneLineParser(
        prog="eant",
        description="EANT neuroevolution: check, format, evaluate, draw and evolve linear genomes.",
    )
    parser.add_argument("--version", action="version", version=f"eant {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    wanted = None if argv is None else next((a for a in argv if not a.startswith("-")), "")
    for name in _commands():
        if wanted is None or name == wanted or name not in COMMANDS:
            importlib.import_module(f"{__name__}.{name}").register(sub)
        else:
            sub.add_parser(name, help=COMMANDS[name])
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``eant`` with ``argv`` (default: ``sys.argv[1:]``) and return the exit status.

    Never raises (``--help`` and ``--version`` return 0 instead of exiting) and never prints
    a traceback: every error is one line on stderr per problem.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    try:
        args, extra = parser.parse_known_args(argv)
    except CliError as exc:
        return fail(exc)
    except SystemExit as exc:  # --help, --version
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else USAGE)
    if getattr(args, "func", None) is None:
        # One line, as every error: the usage, not the whole help.
        usage = " ".join(parser.format_usage().split())
        return fail(CliError(f"eant: error: a command is required; {usage} (see 'eant --help')"))
    prefix = f"eant {args.command}"
    if extra:  # reported by the subcommand's parser, with its prefix and its --help
        return fail(
            CliError(
                f"{prefix}: error: unrecognized arguments: {' '.join(extra)} "
                f"(see '{prefix} --help')"
            )
        )
    from ._report import ProblemsShown, print_diagnostics, print_error, resolve

    try:
        status = int(args.func(args))
        sys.stdout.flush()  # here, not at exit: a failed write is reported as one line
        return status
    except ProblemsShown:
        return PROBLEMS
    except ProblemsFound as exc:
        print_diagnostics(exc.diagnostics, exc.text, resolve(None))
        return PROBLEMS
    except CliError as exc:
        return fail(exc, prefix)
    except ConfigurationError as exc:
        # eantlang's installation, not the user's input: never reported at a file's 1:1.
        return fail(CliError(f"{prefix}: configuration error: {exc}", USAGE))
    except (GenomeSyntaxError, GenomeValidationError) as exc:
        print_error(exc)
        return PROBLEMS
    except EantError as exc:
        # Unreadable files, genomes not found, values that do not fit: the user's arguments.
        return fail(CliError(str(exc).splitlines()[0], USAGE), prefix)
    except KeyboardInterrupt:
        print(f"{prefix}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (``eant fmt big.eant | head``): not an error of eant's.
        # Point stdout at /dev/null so that flushing it at exit does not fail again.
        _silence_stdout()
        return OK
    except OSError as exc:
        # Writing failed where no command expected it: standard output on a full disk
        # (``> /dev/full``), a vanished directory. The user's environment: exit 2.
        _silence_stdout()
        # Without a file name the write was to an open stream: in practice standard output.
        where = f"{exc.filename}: " if exc.filename else "standard output: "
        return fail(CliError(f"{prefix}: error: {where}cannot write: {exc.strerror or exc}"))
    except Exception as exc:  # the contract: one line, never a traceback
        if os.environ.get("EANT_DEBUG"):
            raise
        name = getattr(args, "command", None) or "eant"
        print(
            shown(
                f"eant {name}: internal error: {type(exc).__name__}: {exc} "
                "(set EANT_DEBUG=1 for the traceback)"
            ),
            file=sys.stderr,
        )
        # eantlang's own failure, never a problem of the user's input (exit 1).
        return USAGE


def _silence_stdout() -> None:
    with contextlib.suppress(OSError, ValueError, AttributeError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def run() -> NoReturn:  # pragma: no cover - the console script (tests/cli/test_exit.py)
    """Entry point of the ``eant`` console script (and ``python -m eantlang``): :func:`main`,
    then :func:`leave`."""
    leave(main())


def leave(status: int) -> NoReturn:
    """End the process with ``status`` once its output is flushed and its ``atexit``
    functions have run, without the interpreter's finalisation.

    Finalisation frees every object of every module one by one: after ``eant evolve`` has
    written its results that cost 0.25–0.4 s of CPU (numpy, numba's compiled code,
    matplotlib, networkx), a fifth of the README's main command, for memory the operating
    system takes back at once.  Nothing is lost by skipping it: every file eant writes is
    closed before the command returns (run files are fsynced and renamed into place,
    :mod:`eantlang.fileio`), a process pool is shut down by the command that made it, and
    what libraries register with :mod:`atexit` (logging's flush, multiprocessing's and
    concurrent.futures' joins) still runs.  Where :mod:`atexit` cannot run its functions
    on request (not CPython), or while a thread other than the main one still runs (the
    interpreter would wait for it), the interpreter exits as usual."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BrokenPipeError:
            if stream is sys.stdout:
                _silence_stdout()
        except (OSError, ValueError):  # a closed or failing stream: nothing more to say
            pass
    run_exit_functions = getattr(atexit, "_run_exitfuncs", None)
    threading = sys.modules.get("threading")
    others = threading is not None and any(
        t is not threading.main_thread() and not t.daemon and t.is_alive()
        for t in threading.enumerate()
    )
    if run_exit_functions is None or others:
        sys.exit(status)
    run_exit_functions()
    os._exit(status)
