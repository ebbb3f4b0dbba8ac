"""The EANT meta-level loop: exploration of structures, exploitation of their weights.

Kassahun's thesis §5.3.5–5.3.6 and the seed paper, section 2 (figure 7).  A population of
structures (species) evolves on two time-scales:

1. *Exploitation* (small time-scale): the weights of every structure are optimised by an
   evolution strategy for ``exploitation_generations`` generations
   (:mod:`eantlang.evolution.exploitation`).  The structures' phases are independent and
   stepped together: each ES generation of all the structures is one batch of trials
   (:meth:`.eant.EANT.ask`), one ``Task.evaluate_all`` call in this process (one compiled
   call for the crawler), or split into one chunk per worker of any
   ``concurrent.futures.Executor`` (:mod:`.parallel`), with the same result.
2. *Structural selection*: the structures are ranked by fitness; the better half survives,
   and so does every structure younger than ``protection_age`` exploration generations —
   always: the worst non-protected survivors make room (:mod:`.exploration`).
3. *Exploration* (large time-scale, :func:`.exploration.explore`): each survivor (best
   first, while the population is below ``max_structures``) yields a structurally mutated
   offspring; with probability ``p_crossover`` the offspring is first the crossover child
   of its parent and another survivor.  Offspring start with their parent's weights (new
   genes have weight 0), or, with probability ``restart_fraction``, fresh ones.

The run stops when a trial reaches the task's target (its ``solved`` flag; with
``keep_going`` it goes on), when the budget of interactions is spent, or when a callback or
an observer returns :data:`~.eant.STOP`.  The loop itself is :class:`~.eant.EANT`'s
ask/tell: :func:`evolve` is that class with the batches evaluated by the task and the
observers told after every generation.

Counting (seed paper section 3: interactions with the environment).  Every trial is one
interaction.  Within one exploration generation the trials are ordered generation by
generation of the ES, and within one ES generation structure by structure, row by row: the
order in which structures exploited in lockstep would meet the environment.  When a trial
solves the task, ``interactions`` is its position in that order plus every trial of earlier
generations — exact and reproducible, whatever the order in which jobs complete.

Determinism: every job's random numbers derive from ``SeedSequence([seed, 1, generation,
structure id])``; exploration draws from one generator whose state is checkpointed.  The
same seed gives the same run bit for bit, in process, in a process pool or on Dask.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

from .._version import __version__
from ..model import Genome
from ..tasks.base import Task
from . import rundir
from .checkpoint import RunState
from .config import EvolutionConfig
from .eant import EANT, STOP, prepare
from .monitoring import TimingsWriter
from .observers import Callback, CheckpointWriter, HistoryWriter, Observer, ResultsWriter
from .parallel import evaluate
from .population import initial_state
from .records import GenerationRecord, Result

__all__ = ["evolve", "run_loop"]

CallbackFunction = Callable[[GenerationRecord], Any]


# -- the public API --------------------------------------------------------------------------


def evolve(
    task: Task,
    config: EvolutionConfig | None = None,
    *,
    seed: int = 0,
    executor: Executor | None = None,
    out: str | Path | None = None,
    callback: CallbackFunction | None = None,
    force: bool = False,
    observers: Sequence[Observer] = (),
    version: str = __version__,
    initial: Genome | None = None,
) -> Result:
    """Evolve a controller for ``task`` by EANT and return the :class:`Result`.

    ``config`` defaults to :class:`EvolutionConfig()`; ``seed`` (an int >= 0) fixes the
    run.  ``executor`` (any ``concurrent.futures.Executor``, e.g. a process pool or a Dask
    ``Client.get_executor()``) runs the exploitation jobs; None runs them in this process.
    With ``out``, the run directory gets ``settings.json`` first, ``checkpoint.json``
    after every exploration generation, and the results at the end (see
    :func:`resume`).  ``callback(record)`` is called after every generation (after the
    checkpoint), and so are the ``observers`` (:class:`~.observers.Observer`); an
    exception they raise stops the run, which can then be resumed.  ``version`` is the
    eantlang version recorded in ``settings.json``.

    A directory that already holds a run is refused (:class:`RunError`): work is never
    lost.  With ``force``, a *finished* run there is replaced (its run files are deleted
    first; other files stay); an unfinished one is still refused — resume it, or delete it.

    ``initial``: a genome to start from instead of the task's initial structure (the
    population is it and structural mutations of it, its weights the starting point); its
    inputs must be the task's (in the task's order) and its outputs as many.  Recorded in
    ``settings.json`` (as text, key ``initial``) so that :func:`resume` starts from it too.
    """
    task, config = prepare(task, config, seed, initial)
    rd = None
    settings: dict[str, Any] = {}
    if out is not None:
        settings = {
            "task": task.name,
            "task_options": task.options,
            "seed": seed,
            "config": config.to_dict(),
            "eantlang": version,
        }
        if initial is not None:  # only then: the settings of other runs stay as they were
            from ..language.printer import dumps

            settings["initial"] = dumps(initial)
        rd = rundir.create(out, settings, force=force)
    try:
        state = initial_state(task, config, seed, initial)
        files = None if rd is None else (rd.path, settings)
        obs = _observers(task, files, callback, observers)
        return run_loop(task, config, state, executor, obs, initial=initial)
    finally:
        if rd is not None:
            rd.close()


def _observers(
    task: Task,
    files: tuple[Path, dict[str, Any]] | None,
    callback: CallbackFunction | None,
    extra: Sequence[Observer],
) -> list[Observer]:
    """The run's observers, in calling order: its files first (the directory and the
    settings the checkpoints are written under), then the caller's."""
    writers: list[Observer] = []
    if files is not None:
        out, settings = files
        writers = [
            CheckpointWriter(out, settings),
            HistoryWriter(out),
            TimingsWriter(out),
            ResultsWriter(out, task),
        ]
    return writers + list(extra) + ([] if callback is None else [Callback(callback)])


# -- the loop ----------------------------------------------------------------------------------


def run_loop(
    task: Task,
    config: EvolutionConfig,
    state: RunState,
    executor: Executor | None,
    observers: Sequence[Observer],
    *,
    initial: Genome | None = None,
) -> Result:
    """Run exploration generations from ``state`` until the run is finished, telling every
    observer; the :class:`Result`.  ``initial``: the genome the run started from, if not
    the task's initial structure (a restart, ``stagnation_trials``, starts from it again).
    The loop is :class:`~.eant.EANT`'s ask/tell, each batch evaluated by
    :func:`.parallel.evaluate` (in this process, or one chunk per worker of ``executor``)."""
    for ob in observers:
        ob.started(state)
    eant = EANT.from_state(task, config, state, initial)
    try:
        while not eant.done:
            batch = eant.ask_batch()
            for record in eant.tell(*evaluate(task, batch, executor)):
                answers = [ob.generation(eant.state, record) for ob in observers]
                if any(a is STOP for a in answers) and not eant.done:
                    eant.request_stop()
                    for ob in observers:
                        ob.stopped(eant.state)
    except BaseException:  # Ctrl-C, SIGTERM, an observer's: the checkpoint is written
        for ob in observers:
            ob.interrupted()
        raise
    result = eant.result
    for ob in observers:
        ob.finished(result)
    return result
