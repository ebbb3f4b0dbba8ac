"""Evolved controllers leave eantlang: a genome's network as C99, Python or ONNX.

The exported code computes one time step of the network (seed paper, section 2) with its
recurrent state explicit, for a robot, a microcontroller or another runtime that knows
nothing of eantlang::

    from eantlang.export import export, to_c, to_python

    export(genome, "c", "out/")            # out/NAME.h and out/NAME.c
    export(genome, "python", "ctrl.py")    # one module, standard library only
    export(genome, "onnx", "ctrl.onnx")    # needs eantlang[onnx]
    header, source = to_c(genome)          # or the texts themselves

- :mod:`.common`: the errors, the controller's name, the :class:`~.common.Schedule` of a step;
- :mod:`.c`: C99, no heap, no globals, only ``<math.h>``; the interpreter's bits;
- :mod:`.python`: one module of the standard library; the interpreter's bits;
- :mod:`.onnx_model`: an ONNX graph of one step (``onnx.helper``), to a few ulps.

Every genome that validates exports, recurrent jumpers included; the inputs keep their
names and the order of the genome's ``inputs``, the outputs are numbered 0..m-1 as the
output neurons.  See ``docs/export.md``.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..fileio import atomic_write
from ..model import Genome
from .c import to_c
from .common import (
    TARGETS,
    ExportError,
    OnnxMissingError,
    c_identifier,
    check_genome,
    check_name,
    default_name,
)
from .python import to_python

__all__ = [
    "TARGETS",
    "ExportError",
    "OnnxMissingError",
    "c_identifier",
    "export",
    "export_genome",
    "to_c",
    "to_onnx",
    "to_python",
]


def to_onnx(genome: Genome, name: str | None = None):  # type: ignore[no-untyped-def]
    """The controller as an ``onnx.ModelProto`` (see :func:`.onnx_model.to_onnx`); needs
    ``onnx`` (:class:`OnnxMissingError` without it)."""
    from .onnx_model import to_onnx as build

    return build(genome, name)


def export(
    genome: Genome, to: str, path: str | os.PathLike[str], name: str | None = None
) -> tuple[Path, ...]:
    """Write the controller of ``genome`` (validated) for the target ``to`` and return the
    paths written.

    - ``"c"``: ``path`` is a directory (made if missing) that gets ``NAME.h`` and ``NAME.c``;
    - ``"python"``: ``path`` is the module's file (``ctrl.py``);
    - ``"onnx"``: ``path`` is the model's file (``ctrl.onnx``).

    ``name`` (a C identifier) defaults to the genome's name made a C identifier, ``genome``
    for an unnamed one.  Each file is written whole or not at all, an existing one replaced
    (:func:`eantlang.fileio.atomic_write`).  Raises :class:`ExportError` for an unknown
    target, a bad name or a path that cannot take the files,
    :class:`~eantlang.GenomeValidationError` for an invalid genome.
    """
    if to not in TARGETS:
        raise ExportError(f"export: expected to= one of {', '.join(TARGETS)} but got to={to!r}")
    genome = check_genome(genome, "export")
    ident = check_name(default_name(genome) if name is None else name, "export")
    target = Path(path)
    if to == "c":
        header, source = to_c(genome, ident)
        if target.exists() and not target.is_dir():
            raise ExportError(f"{target}: not a directory (the C export writes two files there)")
        try:
            target.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            why = exc.strerror or exc
            raise ExportError(f"{target}: cannot make the directory: {why}") from None
        files = ((target / f"{ident}.h", header), (target / f"{ident}.c", source))
    elif to == "python":
        files = ((target, to_python(genome, ident)),)
    else:
        files = ((target, to_onnx(genome, ident).SerializeToString()),)
    for file, data in files:
        if file.is_dir():
            raise ExportError(f"{file}: is a directory; give the path of the file to write")
        try:
            atomic_write(file, data)
        except OSError as exc:
            raise ExportError(f"{file}: cannot write: {exc.strerror or exc}") from None
    return tuple(file for file, _ in files)


#: :func:`export` under the name the facade gives it (``eantlang.export`` is this package).
export_genome = export
