"""The run directory: its settings and its checkpoint, in versioned text and JSON.

A run directory holds, first of all, ``settings.json`` (written before any work is done):

    {"format": "eantlang-run", "version": 1, "task": "crawler",
     "task_options": {...}, "seed": 3, "config": {... EvolutionConfig ...}}

and, after every exploration generation (thesis §5.3.6: the large time-scale),
``checkpoint.json``, replaced atomically (:mod:`eantlang.fileio`: temporary file, fsync,
rename):

    {"format": "eantlang-checkpoint", "version": 1, "task": ..., "seed": ...,
     "generation": next generation to run, "interactions": trials spent,
     "finished": bool, "solved": bool, "next_id": the IdSource's next id,
     "next_species": the next structure id, "rng": the exploration RNG's
     bit_generator.state, "population": [{"id", "born", "fitness", "sigmas",
     "genome": eantlang text}], "best": {"fitness", "genome"} or null,
     "history": [[generation, interactions, best_fitness, structures, mean_size,
     best_size], ...]}

Genomes are eantlang text (:func:`eantlang.dumps`), which reads back exactly; numbers are
JSON numbers (Python writes the shortest repr of a float, which also reads back exactly);
NaN fitness is ``null``.  No pickle: a checkpoint is a plain document, safe to read.
Anything else — a file that is not JSON, another format or version, missing or ill-typed
fields, a checkpoint of another task or seed — raises :class:`CheckpointError`.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from ..errors import EantError
from ..fileio import atomic_write

__all__ = [
    "CHECKPOINT",
    "FORMAT_VERSION",
    "SETTINGS",
    "CheckpointError",
    "read_checkpoint",
    "read_settings",
    "write_checkpoint",
    "write_settings",
]

SETTINGS = "settings.json"
CHECKPOINT = "checkpoint.json"
FORMAT_VERSION = 1
_RUN_FORMAT = "eantlang-run"
_CHECKPOINT_FORMAT = "eantlang-checkpoint"


class CheckpointError(EantError, ValueError):
    """A run directory's settings or checkpoint are missing, corrupt or foreign."""


def nan_to_none(x: float) -> float | None:
    """JSON has no NaN: NaN becomes null."""
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else float(x)


def none_to_nan(x: Any) -> float:
    """The inverse of :func:`nan_to_none` (checks the type)."""
    if x is None:
        return math.nan
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise TypeError(f"expected a number or null but got {x!r}")
    return float(x)


def _dump(data: dict[str, Any]) -> str:
    return json.dumps(data, indent=1, allow_nan=False) + "\n"


def write_settings(directory: str | os.PathLike[str], settings: dict[str, Any]) -> None:
    """Write ``settings.json`` (format and version added) into ``directory``."""
    data = {"format": _RUN_FORMAT, "version": FORMAT_VERSION, **settings}
    atomic_write(Path(directory) / SETTINGS, _dump(data))


def _read_json(path: Path, fmt: str) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CheckpointError(f"{path}: missing; is this an eantlang run directory?") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CheckpointError(f"{path}: cannot read: {exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CheckpointError(f"{path}: corrupt (not JSON: {exc})") from None
    except RecursionError:  # 10^5 nested brackets: no file eantlang writes nests that deep
        raise CheckpointError(f"{path}: corrupt (JSON nested too deeply)") from None
    if not isinstance(data, dict) or data.get("format") != fmt:
        raise CheckpointError(f"{path}: not an eantlang {fmt[9:]} file (format is not {fmt!r})")
    if data.get("version") != FORMAT_VERSION:
        raise CheckpointError(
            f"{path}: format version {data.get('version')!r} is not supported "
            f"(this eantlang reads version {FORMAT_VERSION})"
        )
    return data


def read_settings(directory: str | os.PathLike[str]) -> dict[str, Any]:
    """The settings of a run directory, checked for the fields a run needs."""
    path = Path(directory) / SETTINGS
    if not Path(directory).is_dir():
        raise CheckpointError(f"{directory}: no such run directory")
    data = _read_json(path, _RUN_FORMAT)
    checks = {
        "task": str,
        "task_options": dict,
        "seed": int,
        "config": dict,
    }
    for key, kind in checks.items():
        if not isinstance(data.get(key), kind) or isinstance(data.get(key), bool):
            raise CheckpointError(f"{path}: corrupt (field {key!r} missing or not {kind.__name__})")
    return data


def write_checkpoint(directory: str | os.PathLike[str], state: dict[str, Any]) -> None:
    """Write ``checkpoint.json`` atomically (format and version added)."""
    data = {"format": _CHECKPOINT_FORMAT, "version": FORMAT_VERSION, **state}
    atomic_write(Path(directory) / CHECKPOINT, _dump(data))


def read_checkpoint(
    directory: str | os.PathLike[str], *, task: str, seed: int
) -> dict[str, Any] | None:
    """The checkpoint of a run directory (None when the run has none yet).

    The document's shape is checked here; decoding genomes is the engine's (it wraps its
    failures in :class:`CheckpointError` too).  ``task`` and ``seed`` must match.
    """
    path = Path(directory) / CHECKPOINT
    if not path.exists():
        return None
    data = _read_json(path, _CHECKPOINT_FORMAT)
    ints = ("generation", "interactions", "next_id", "next_species")
    for key in ints:
        if type(data.get(key)) is not int or data[key] < 0:
            raise CheckpointError(f"{path}: corrupt (field {key!r} missing or not an int >= 0)")
    for key in ("finished", "solved"):
        if type(data.get(key)) is not bool:
            raise CheckpointError(f"{path}: corrupt (field {key!r} missing or not true/false)")
    for key in ("population", "history"):
        if not isinstance(data.get(key), list):
            raise CheckpointError(f"{path}: corrupt (field {key!r} missing or not a list)")
    if not isinstance(data.get("rng"), dict):
        raise CheckpointError(f"{path}: corrupt (field 'rng' missing or not an object)")
    if data.get("task") != task or data.get("seed") != seed:
        raise CheckpointError(
            f"{path}: belongs to another run (task {data.get('task')!r}, seed "
            f"{data.get('seed')!r}; the settings say task {task!r}, seed {seed!r})"
        )
    return data
