"""The version of eantlang: ``pyproject.toml``'s, as installed (the one source of truth).

At the bottom of the layers, so that anything that records the version (the run
directory's ``settings.json``) takes it from here, never from the facade.
"""

from __future__ import annotations

__all__ = ["__version__"]


def _installed() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("eantlang")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "0+unknown"


__version__ = _installed()
