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
     "genome": eantlang text[, "carried": a carried CMA-ES' start and log]}],
     "best": {"fitness", "genome"} or null,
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

import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigurationError, EantError
from ..fileio import atomic_write, read_bytes
from ..limits import MAX_JSON_BYTES, MAX_STEP_SIZE
from ..model import Genome
from .records import (
    HISTORY_FIELDS,
    GenerationRecord,
    ProgressScan,
    Species,
    nan_to_none,
    none_to_nan,
)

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


def digest(data: dict[str, Any]) -> str:
    """The SHA-256 of a document's canonical JSON (sorted keys, no spaces), its own
    ``digest`` field left out: what ``settings.json`` and ``checkpoint.json`` carry."""
    body = {k: v for k, v in data.items() if k != "digest"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def settings_fields(settings: dict[str, Any]) -> dict[str, str]:
    """A digest per field of the settings (``config.<name>`` per configuration field), so
    that a checkpoint can name the field of ``settings.json`` changed since it was written."""
    out: dict[str, str] = {}
    for key, value in settings.items():
        if key in ("format", "version", "digest"):
            continue
        if key == "config" and isinstance(value, dict):
            for name, v in value.items():
                out[f"config.{name}"] = digest({"v": v})
        else:
            out[key] = digest({"v": value})
    return out


def write_settings(
    directory: str | os.PathLike[str], settings: dict[str, Any], *, exclusive: bool = False
) -> None:
    """Write ``settings.json`` (format, version and digest added) into ``directory``;
    ``exclusive``: only if there is none yet (``FileExistsError`` otherwise)."""
    data = {"format": _RUN_FORMAT, "version": FORMAT_VERSION, **settings}
    data["digest"] = digest(data)
    atomic_write(Path(directory) / SETTINGS, _dump(data), exclusive=exclusive)


def _bounded_int(text: str) -> int:
    # More digits than int() converts (4,300) would raise a bare ValueError; no file
    # eantlang writes has an integer of more than 40 digits (an RNG state's 128 bits).
    if len(text.lstrip("-")) > 100:
        raise ValueError(f"an integer of {len(text.lstrip('-')):,} digits")
    return int(text)


def loads_json(text: str) -> Any:
    """JSON as eantlang writes it, with no integer of more than 100 digits (ValueError;
    RecursionError for nesting too deep).  NaN and infinities are read (and refused by
    :func:`non_finite`, naming the field)."""
    return json.loads(text, parse_int=_bounded_int)


def non_finite(data: Any, where: str = "") -> str | None:
    """The dotted name of the first number in ``data`` that is NaN or infinite (``NaN``,
    ``Infinity``, ``1e400`` in a file), or None."""
    if isinstance(data, float) and not math.isfinite(data):
        return where or "(the document)"
    if isinstance(data, dict):
        items = data.items()
    elif isinstance(data, list):
        items = enumerate(data)
    else:
        return None
    for key, value in items:
        found = non_finite(value, f"{where}.{key}" if where else str(key))
        if found:
            return found
    return None


def read_json_text(path: Path) -> str:
    """The text of a run directory's JSON file: a regular file of at most
    :data:`~eantlang.limits.MAX_JSON_BYTES` (OSError, UnicodeDecodeError)."""
    return read_bytes(path, limit=MAX_JSON_BYTES).decode("utf-8")


def _read_json(path: Path, fmt: str) -> dict[str, Any]:
    try:
        text = read_json_text(path)
    except FileNotFoundError:
        raise CheckpointError(f"{path}: missing; is this an eantlang run directory?") from None
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise CheckpointError(f"{path}: cannot read: {exc}") from None
    try:
        data = loads_json(text)
    except json.JSONDecodeError as exc:
        raise CheckpointError(f"{path}: corrupt (not JSON: {exc})") from None
    except RecursionError:  # 10^5 nested brackets: no file eantlang writes nests that deep
        raise CheckpointError(f"{path}: corrupt (JSON nested too deeply)") from None
    except ValueError as exc:
        raise CheckpointError(f"{path}: corrupt ({exc})") from None
    bad = non_finite(data)
    if bad is not None:
        raise CheckpointError(f"{path}: corrupt (field {bad!r} is not a finite number)")
    if not isinstance(data, dict) or data.get("format") != fmt:
        raise CheckpointError(f"{path}: not an eantlang {fmt[9:]} file (format is not {fmt!r})")
    if type(data.get("version")) is not int or data.get("version") != FORMAT_VERSION:
        raise CheckpointError(
            f"{path}: format version {data.get('version')!r} is not supported "
            f"(this eantlang reads version {FORMAT_VERSION})"
        )
    return data


def read_settings(directory: str | os.PathLike[str]) -> dict[str, Any]:
    """The settings of a run directory, checked for the fields a run needs and against
    their digest (an edited ``settings.json`` is refused, naming the field when the
    checkpoint can tell)."""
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
    from .config import ConfigError, EvolutionConfig

    try:  # the schema's checks first, naming the field (budget "abc", NaN, 1e400)
        EvolutionConfig.from_dict(data["config"])
    except ConfigError as exc:
        raise CheckpointError(f"{path}: corrupt settings: {exc}") from None
    if data.get("digest") != digest(data):
        changed = _changed_field(Path(directory), data)
        what = f"field {changed!r} was changed" if changed else "its content was changed"
        raise CheckpointError(
            f"{path}: edited or corrupt ({what}: it does not match the digest it was written "
            "with); a run resumes only under the settings it started with"
        )
    return data


def _changed_field(directory: Path, settings: dict[str, Any]) -> str | None:
    """The first settings field whose digest differs from the checkpoint's record of it."""
    try:
        recorded = loads_json(read_json_text(directory / CHECKPOINT))["settings"]
        now = settings_fields(settings)
        keys = list(dict.fromkeys([*recorded, *now]))
        return next((k for k in keys if recorded.get(k) != now.get(k)), None)
    except (OSError, ValueError, KeyError, TypeError, RecursionError, AttributeError):
        return None


def write_checkpoint(
    directory: str | os.PathLike[str], state: dict[str, Any], settings: dict[str, Any]
) -> None:
    """Write ``checkpoint.json`` atomically (format and version added, the digests of the
    ``settings`` it was written under, and its own digest last)."""
    data = {"format": _CHECKPOINT_FORMAT, "version": FORMAT_VERSION, **state}
    data["settings"] = settings_fields(settings)
    data["digest"] = digest(data)
    atomic_write(Path(directory) / CHECKPOINT, _dump(data))


def read_checkpoint(
    directory: str | os.PathLike[str],
    *,
    task: str,
    seed: int,
    settings: dict[str, Any] | None = None,
) -> dict[str, Any] | None:
    """The checkpoint of a run directory (None when the run has none yet).

    The document's shape is checked here, then its digest, then (with ``settings``) that it
    was written under these settings; decoding genomes and checking every value is
    :meth:`RunState.from_json`'s.  ``task`` and ``seed`` must match.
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
    if data.get("digest") != digest(data):
        raise CheckpointError(
            f"{path}: corrupt checkpoint (edited: its content does not match its digest)"
        )
    if settings is not None:
        recorded = data.get("settings")
        now = settings_fields(settings)
        if not isinstance(recorded, dict):
            raise CheckpointError(f"{path}: corrupt (field 'settings' missing or not an object)")
        for key in dict.fromkeys([*recorded, *now]):
            if recorded.get(key) != now.get(key):
                raise CheckpointError(
                    f"{path}: written under other settings ({key!r} differs from "
                    f"{SETTINGS}'s); resume only under the settings the run started with"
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
        # restart_due's reading of the history (not checkpointed: rebuilt from it).
        self.progress = ProgressScan()
        #: A finished run's state that a run with a larger budget also passes through (the
        #: start of the generation the budget cut short, or where a stop was asked), from
        #: which ``resume(budget=...)`` continues it; None: none (a solved run).
        self.before: dict[str, Any] | None = None

    def to_json(self) -> dict[str, Any]:
        """The content of ``checkpoint.json`` (without format and version)."""
        from ..language.printer import dumps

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
                | ({} if sp.carried is None else {"carried": sp.carried.to_json()})
                for sp in self.population
            ],
            "best": None
            if self.best is None
            else {"fitness": nan_to_none(self.best_fitness), "genome": dumps([self.best])},
            "history": [r.row() for r in self.history],
        } | ({} if self.before is None else {"before": self.before})

    @classmethod
    def from_json(
        cls, data: dict[str, Any], where: str, *, fitness_bound: float = math.inf,
        keep_going: bool = False,
    ) -> RunState:
        """The state of a checkpoint document (as :func:`read_checkpoint` returns it);
        anything ill-formed raises :class:`CheckpointError` naming ``where``, a fitness
        above ``fitness_bound`` (the task's :attr:`~eantlang.tasks.base.Task.fitness_bound`:
        no trial of the task gives it) among them, naming its field."""
        from ..language.parser import loads
        from ..language.validate import validate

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
                carried = None
                if "carried" in item:  # a carried CMA-ES (cmaes_carry)
                    from .strategies.carried import CarriedCMAES

                    carried = CarriedCMAES.from_json(item["carried"])
                fitness = none_to_nan(item["fitness"])
                st.population.append(Species(item["id"], g, sigmas, fitness, item["born"], carried))
            if "before" in data:
                if not isinstance(data["before"], dict):
                    raise TypeError("before is not an object")
                st.before = data["before"]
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
            st._check(keep_going)
            st._check_fitness(fitness_bound)
        except ConfigurationError:
            raise  # a broken installation, not a corrupt checkpoint
        except (KeyError, TypeError, ValueError, OverflowError, EantError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise CheckpointError(f"{where}: corrupt checkpoint ({first})") from None
        if not st.population and not st.finished:
            raise CheckpointError(f"{where}: corrupt checkpoint (empty population)")
        return st

    def _check_fitness(self, bound: float) -> None:
        """No recorded fitness above ``bound`` (ValueError naming the field)."""
        fields = [(f"population[{k}].fitness", sp.fitness) for k, sp in enumerate(self.population)]
        fields.append(("best.fitness", self.best_fitness))
        fields += [(f"history[{k}][2]", r.best_fitness) for k, r in enumerate(self.history)]
        for field, value in fields:
            if value > bound:  # NaN compares False: the worst fitness, always possible
                raise ValueError(
                    f"field {field!r} is {value!r}, above {bound!r}, the largest fitness a "
                    f"trial of task {self.task!r} gives"
                )

    def _check(self, keep_going: bool = False) -> None:
        """Every value in its range and consistent with the others (ValueError naming the
        field): what an uninterrupted run can have written."""

        def finite_or_nan(x: float, field: str) -> None:
            if math.isinf(x):
                raise ValueError(f"{field} is infinite")

        if self.generation != len(self.history):
            raise ValueError("generation does not match the history's length")
        last = 0
        for k, rec in enumerate(self.history):
            if rec.generation != k or rec.interactions < last or rec.structures < 1:
                raise ValueError(f"history row {k} is out of order or out of range")
            if not math.isfinite(rec.mean_size) or rec.mean_size <= 0 or rec.best_size < 1:
                raise ValueError(f"history row {k} has a bad size")
            finite_or_nan(rec.best_fitness, f"history row {k}'s best_fitness")
            last = rec.interactions
        if self.history and self.interactions != last:
            raise ValueError("interactions do not match the history")
        ids = [sp.id for sp in self.population]
        if len(set(ids)) != len(ids):
            raise ValueError("a species id repeats")
        for sp in self.population:
            if not 0 <= sp.id < self.next_species or not 0 <= sp.born <= self.generation:
                raise ValueError(f"species {sp.id} has an id or birth out of range")
            if not np.all(np.isfinite(sp.sigmas)) or np.any(sp.sigmas > MAX_STEP_SIZE):
                raise ValueError(
                    f"species {sp.id} has step sizes that are not finite or above "
                    f"{MAX_STEP_SIZE:g}"
                )
            finite_or_nan(sp.fitness, f"species {sp.id}'s fitness")
        finite_or_nan(self.best_fitness, "best fitness")
        if self.solved and not self.finished and not keep_going:  # keep_going: it goes on
            raise ValueError("solved but not finished")
        if self.generation and self.best is None:
            raise ValueError("no best controller after a generation")
