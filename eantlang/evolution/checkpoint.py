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

:class:`RunState` is what a run carries from one exploration generation to the next, and
its :meth:`RunState.to_json`/:meth:`RunState.from_json` are the checkpoint's content.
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

import numpy as np

from ..errors import ConfigurationError, EantError
from ..fileio import atomic_write
from ..model import Genome
from .records import HISTORY_FIELDS, GenerationRecord, Species, nan_to_none, none_to_nan

__all__ = [
    "CHECKPOINT",
    "FORMAT_VERSION",
    "SETTINGS",
    "CheckpointError",
    "RunState",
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


class RunState:
    """Everything a run carries from one exploration generation to the next."""

    def __init__(self, task: str, seed: int) -> None:
        self.task = task
        self.seed = seed
        self.generation = 0
        self.interactions = 0
        self.population: list[Species] = []
        self.rng: np.random.Generator = np.random.default_rng(0)
        self.next_id = 0
        self.next_species = 0
        self.history: list[GenerationRecord] = []
        self.best: Genome | None = None
        self.best_fitness = math.nan
        self.solved = False
        self.finished = False

    def to_json(self) -> dict[str, Any]:
        """The content of ``checkpoint.json`` (without format and version)."""
        from ..printer import dumps

        return {
            "task": self.task,
            "seed": self.seed,
            "generation": self.generation,
            "interactions": self.interactions,
            "finished": self.finished,
            "solved": self.solved,
            "next_id": self.next_id,
            "next_species": self.next_species,
            "rng": self.rng.bit_generator.state,
            "population": [
                {
                    "id": sp.id,
                    "born": sp.born,
                    "fitness": nan_to_none(sp.fitness),
                    "sigmas": [float(x) for x in sp.sigmas],
                    "genome": dumps([sp.genome]),
                }
                for sp in self.population
            ],
            "best": None
            if self.best is None
            else {"fitness": nan_to_none(self.best_fitness), "genome": dumps([self.best])},
            "history": [r.row() for r in self.history],
        }

    @classmethod
    def from_json(cls, data: dict[str, Any], where: str) -> RunState:
        """The state of a checkpoint document (as :func:`read_checkpoint` returns it);
        anything ill-formed raises :class:`CheckpointError` naming ``where``."""
        from ..parser import loads
        from ..validate import validate

        def genome(text: Any) -> Genome:
            if not isinstance(text, str):
                raise TypeError("a genome is not text")
            (g,) = loads(text)
            validate(g)
            return g

        st = cls(data["task"], data["seed"])
        try:
            st.generation = data["generation"]
            st.interactions = data["interactions"]
            st.finished = data["finished"]
            st.solved = data["solved"]
            st.next_id = data["next_id"]
            st.next_species = data["next_species"]
            bg = np.random.PCG64()
            bg.state = data["rng"]
            st.rng = np.random.Generator(bg)
            for item in data["population"]:
                g = genome(item["genome"])
                sigmas = np.array([none_to_nan(x) for x in item["sigmas"]], dtype=np.float64)
                if sigmas.shape != (len(g),) or not np.all(sigmas > 0):
                    raise ValueError("step sizes do not fit the genome")
                if type(item["id"]) is not int or type(item["born"]) is not int:
                    raise TypeError("id and born must be ints")
                st.population.append(
                    Species(item["id"], g, sigmas, none_to_nan(item["fitness"]), item["born"])
                )
            if data.get("best") is not None:
                st.best = genome(data["best"]["genome"])
                st.best_fitness = none_to_nan(data["best"]["fitness"])
            for row in data["history"]:
                if not isinstance(row, list) or len(row) != len(HISTORY_FIELDS):
                    raise ValueError("a history row has the wrong length")
                st.history.append(
                    GenerationRecord(
                        int(row[0]),
                        int(row[1]),
                        none_to_nan(row[2]),
                        int(row[3]),
                        float(row[4]),
                        int(row[5]),
                    )
                )
        except ConfigurationError:
            raise  # a broken installation, not a corrupt checkpoint
        except (KeyError, TypeError, ValueError, EantError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise CheckpointError(f"{where}: corrupt checkpoint ({first})") from None
        if not st.population and not st.finished:
            raise CheckpointError(f"{where}: corrupt checkpoint (empty population)")
        return st
