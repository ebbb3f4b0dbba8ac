"""``python -m eantlang``: the same as the ``eant`` command (:mod:`eantlang.cli`)."""

from .cli import run

run()
