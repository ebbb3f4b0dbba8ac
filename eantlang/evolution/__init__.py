"""The EANT evolution engine (Kassahun's thesis §5.3.5–5.3.6, seed paper section 2).

- :mod:`~eantlang.evolution.config`: :class:`EvolutionConfig`, every parameter;
- :mod:`~eantlang.evolution.strategies`: the exploitation strategies behind one ask/tell
  interface, one module each (the self-adaptive ES, CMA-ES; random search for baselines);
- :mod:`~eantlang.evolution.trials`: the one trial counter;
- :mod:`~eantlang.evolution.exploitation`: the small time-scale — the free weights, the one
  evaluate-and-count loop (:func:`~eantlang.evolution.exploitation.drive`), one phase of one
  structure;
- :mod:`~eantlang.evolution.parallel`: a generation's phases as generation-wide batches of
  trials, evaluated in process or one chunk per worker; :mod:`~eantlang.evolution.seeding`
  (and, when numba is loaded, :mod:`~eantlang.evolution.compiled`): the jobs' random streams;
- :mod:`~eantlang.evolution.eant`: :class:`EANT`, the meta-level loop behind ask/tell;
- :mod:`~eantlang.evolution.engine`: :func:`evolve`, that loop with a run directory and
  observers (and :func:`resume`);
- :mod:`~eantlang.evolution.records`: :class:`Species`, :class:`GenerationRecord`,
  :class:`Result`;
- :mod:`~eantlang.evolution.observers`: what observes the loop — the checkpoint, history and
  results writers, a user's callback, the progress display;
  :mod:`~eantlang.evolution.monitoring`: the measurements (``timings.csv``,
  ``timings.json``) and TensorBoard's event files;
- :mod:`~eantlang.evolution.checkpoint`: the run's state and its versioned JSON format;
- :mod:`~eantlang.evolution.rundir`: the run directory (creating, refusing, replacing,
  reopening);
- :mod:`~eantlang.evolution.results`, :mod:`~eantlang.evolution.progress`: output files and
  the progress display.
"""

from __future__ import annotations

from .checkpoint import CheckpointError
from .config import STRATEGIES, ConfigError, EvolutionConfig
from .eant import EANT, STOP, Candidate
from .engine import evolve
from .observers import Observer
from .records import GenerationRecord, Result, Species
from .resuming import resume
from .rundir import RunError

__all__ = [
    "EANT",
    "STOP",
    "STRATEGIES",
    "Candidate",
    "CheckpointError",
    "ConfigError",
    "EvolutionConfig",
    "GenerationRecord",
    "Observer",
    "Result",
    "RunError",
    "Species",
    "evolve",
    "resume",
]
