"""The genome language in an editor: a Language Server Protocol server (``eant lsp``).

:mod:`eantlang.lsp.analysis` answers an editor's questions about a genome text (no LSP
machinery, no pygls); :mod:`eantlang.lsp.server` speaks them over LSP with pygls, the
optional extra ``eantlang[lsp]``.  Importing this package needs no pygls.
"""

from __future__ import annotations

__all__ = ["INSTALL_HINT", "available"]

#: How to get the server's dependency, for messages.
INSTALL_HINT = "pip install 'eantlang[lsp]'"


def available() -> bool:
    """Whether pygls (the server's optional dependency) can be imported."""
    import importlib.util

    return importlib.util.find_spec("pygls") is not None
