"""The EANT meta-level loop: exploration of structures, exploitation of their weights.

Kassahun's thesis §5.3.5–5.3.6 and the seed paper, section 2 (figure 7).  A population of
structures (species) evolves on two time-scales:

1. *Exploitation* (small time-scale): the weights of every structure are optimised by an
   evolution strategy for ``exploitation_generations`` generations
   (:mod:`eantlang.evolution.exploitation`).  The structures' phases are independent jobs,
   run through any ``concurrent.futures.Executor``.
2. *Structural selection*: the structures are ranked by fitness; the better half survives,
   and so does every structure younger than ``protection_age`` exploration generations.
3. *Exploration* (large time-scale): each survivor (best first, while the population is
   below ``max_structures``) yields a structurally mutated offspring; with probability
   ``p_crossover`` the offspring is first the crossover child of its parent and another
   survivor.  Offspring start with their parent's weights (new genes have weight 0).

The run stops when a trial reaches the task's target (its ``solved`` flag) or when the
budget of interactions is spent.

Counting (seed paper section 3: interactions with the environment).  Every trial is one
interaction.  Within one exploration generation the trials are ordered generation by
generation of the ES, and within one ES generation structure by structure, row by row: the
order in which structures exploited side by side would meet the environment.  When a trial
solves the task, ``interactions`` is its position in that order plus every trial of earlier
generations — exact and reproducible, whatever the order in which jobs complete.

Determinism: every job's random numbers derive from ``SeedSequence([seed, 1, generation,
structure id])``; exploration draws from one generator whose state is checkpointed.  The
same seed gives the same run bit for bit, in process, in a process pool or on Dask.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigurationError, EantError
from ..fileio import remove_stray_temporaries
from ..model import Bias, Genome, Neuron
from ..tasks.base import Task, as_task
from .checkpoint import (
    CHECKPOINT,
    SETTINGS,
    CheckpointError,
    nan_to_none,
    none_to_nan,
    read_checkpoint,
    read_settings,
    write_checkpoint,
    write_settings,
)
from .config import ConfigError, EvolutionConfig
from .exploitation import Phase, exploit

__all__ = [
    "GenerationRecord",
    "Result",
    "RunError",
    "Species",
    "evolve",
    "resume",
]

HISTORY_FIELDS = (
    "generation",
    "interactions",
    "best_fitness",
    "structures",
    "mean_size",
    "best_size",
)


class RunError(EantError, ValueError):
    """A run cannot start: bad seed, a run directory that already holds a run, ..."""


@dataclass(frozen=True, slots=True)
class Species:
    """One structure of the population: ``genome`` (with its best weights), the ES step
    sizes ``sigmas`` (one per gene), ``fitness`` of those weights (NaN before its first
    exploitation), ``born`` (the exploration generation of its first exploitation) and a
    run-wide ``id`` from which its jobs' seeds derive.  Treated as immutable."""

    id: int
    genome: Genome
    sigmas: np.ndarray
    fitness: float
    born: int


@dataclass(frozen=True, slots=True)
class GenerationRecord:
    """One row of the history: after exploration generation ``generation``."""

    generation: int
    interactions: int
    best_fitness: float
    structures: int
    mean_size: float
    best_size: int

    def row(self) -> list[Any]:
        """The record as a list in :data:`HISTORY_FIELDS` order (NaN as None)."""
        return [
            self.generation,
            self.interactions,
            nan_to_none(self.best_fitness),
            self.structures,
            self.mean_size,
            self.best_size,
        ]


@dataclass(frozen=True, slots=True)
class Result:
    """The outcome of a run.  ``interactions`` counts trials until the target was first
    reached, or all trials used when it was not; ``best`` is the first controller that
    reached the target, else the best one found; ``history`` has one record per
    exploration generation.  ``wall_time`` (seconds spent by this call, so about 0 for a
    run that had finished before :func:`resume`) is the one measurement: it is written
    into no file, so that a seed always gives the same files."""

    task: str
    seed: int
    solved: bool
    interactions: int
    best: Genome
    best_fitness: float
    generations: int
    history: tuple[GenerationRecord, ...]
    config: EvolutionConfig
    wall_time: float
    #: The task's held-out test of ``best`` (:meth:`GymTask.test`: ``test_mean``,
    #: ``test_episodes``...), None for tasks without one; ``solved`` then requires it.
    test: dict[str, Any] | None = None

    def summary(self) -> dict[str, Any]:
        """The content of ``summary.json`` (results only: no wall time)."""
        return {
            "task": self.task,
            "seed": self.seed,
            "solved": self.solved,
            "interactions": self.interactions,
            "best_fitness": nan_to_none(self.best_fitness),
            "strategy": self.config.strategy,
            "budget": self.config.budget,
            "generations": self.generations,
            "best_size": len(self.best),
            "best_neurons": sum(1 for g in self.best.genes if type(g) is Neuron),
            **(self.test or {}),
        }


Callback = Callable[[GenerationRecord], Any]


class _State:
    """Everything a run carries from one exploration generation to the next."""

    def __init__(self) -> None:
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

    # -- checkpoint ------------------------------------------------------------------------

    def to_json(self, task: str, seed: int) -> dict[str, Any]:
        from ..printer import dumps

        return {
            "task": task,
            "seed": seed,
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
    def from_json(cls, data: dict[str, Any], where: str) -> _State:
        from ..parser import loads
        from ..validate import validate

        def genome(text: Any) -> Genome:
            if not isinstance(text, str):
                raise TypeError("a genome is not text")
            (g,) = loads(text)
            validate(g)
            return g

        st = cls()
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


# -- the public API --------------------------------------------------------------------------


def evolve(
    task: Task,
    config: EvolutionConfig | None = None,
    *,
    seed: int = 0,
    executor: Executor | None = None,
    out: str | Path | None = None,
    callback: Callback | None = None,
    force: bool = False,
    initial: Genome | None = None,
) -> Result:
    """Evolve a controller for ``task`` by EANT and return the :class:`Result`.

    ``config`` defaults to :class:`EvolutionConfig()`; ``seed`` (an int >= 0) fixes the
    run.  ``executor`` (any ``concurrent.futures.Executor``, e.g. a process pool or a Dask
    ``Client.get_executor()``) runs the exploitation jobs; None runs them in this process.
    With ``out``, the run directory gets ``settings.json`` first, ``checkpoint.json``
    after every exploration generation, and the results at the end (see
    :func:`resume`).  ``callback(record)`` is called after every generation (after the
    checkpoint); an exception it raises stops the run, which can then be resumed.

    A directory that already holds a run is refused (:class:`RunError`): work is never
    lost.  With ``force``, a *finished* run there is replaced (its run files are deleted
    first; other files stay); an unfinished one is still refused — resume it, or delete it.

    ``initial``: a genome to start from instead of the task's initial structure (the
    population is it and structural mutations of it, its weights the starting point); its
    inputs must be the task's (in the task's order) and its outputs as many.  Recorded in
    ``settings.json`` (as text, key ``initial``) so that :func:`resume` starts from it too.
    """
    config = EvolutionConfig() if config is None else config
    if not isinstance(config, EvolutionConfig):
        raise TypeError(f"evolve: expected an EvolutionConfig but got config={config!r:.60}")
    _check_seed(seed)
    task = as_task(task)
    if initial is not None:
        _check_initial(initial, task)
    # The task's step sizes and initial weight scale, recorded in settings.json as used.
    config = config.for_task(task)
    if out is not None:
        out = Path(out)
        if (out / SETTINGS).exists():
            if not force:
                raise RunError(
                    f"{out}: already holds a run; resume it with --resume {out}, replace it "
                    "with --force if it is finished, or choose another output directory"
                )
            _replace_finished(out)
        else:
            # Left by a replaced run (settings.json is always written first, deleted first):
            # a stale checkpoint would mislead resume, a stale summary a reader.
            for name in (CHECKPOINT, "summary.json"):
                (out / name).unlink(missing_ok=True)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RunError(f"{out}: cannot create the run directory: {exc.strerror}") from None
        from .. import __version__

        settings = {
            "task": task.name,
            "task_options": task.options,
            "seed": seed,
            "config": config.to_dict(),
            "eantlang": __version__,
        }
        if initial is not None:  # only then: the settings of other runs stay as they were
            from ..printer import dumps

            settings["initial"] = dumps(initial)
        write_settings(out, settings)
    state = _initial(task, config, seed, initial)
    return _run(task, config, seed, state, executor, out, callback)


def resume(
    out: str | Path,
    *,
    task: Task | None = None,
    executor: Executor | None = None,
    callback: Callback | None = None,
) -> Result:
    """Continue the run recorded in the directory ``out`` to the result the uninterrupted
    run gives (from its last checkpoint, or from the start if it has none yet).

    The task is rebuilt from ``settings.json`` by :func:`eantlang.tasks.make_task`; pass
    ``task`` for a task of your own.  A corrupt or foreign directory raises
    :class:`CheckpointError`.
    """
    out = Path(out)
    settings = read_settings(out)
    where = out / SETTINGS
    # Left by a write that SIGKILL interrupted: never part of the run's files.
    remove_stray_temporaries(out)
    if task is None:
        from ..tasks.registry import make_task

        try:
            task = make_task(settings["task"], **settings["task_options"])
        except ConfigurationError:
            raise
        except EantError as exc:
            raise CheckpointError(f"{where}: cannot rebuild the task: {exc}") from None
    else:
        task = as_task(task, where="resume")
    if task.name != settings["task"]:
        raise CheckpointError(
            f"{where}: the run is of task {settings['task']!r}, not {task.name!r}"
        )
    try:
        config = EvolutionConfig.from_dict(settings["config"]).for_task(task)
    except ConfigError as exc:
        raise CheckpointError(f"{where}: corrupt settings: {exc}") from None
    seed = settings["seed"]
    _check_seed(seed)
    initial = None
    if "initial" in settings:
        from ..parser import loads

        try:
            (initial,) = loads(settings["initial"], file=str(where))
            _check_initial(initial, task)
        except ConfigurationError:
            raise
        except (TypeError, ValueError, EantError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise CheckpointError(f"{where}: corrupt settings (initial: {first})") from None
    data = read_checkpoint(out, task=task.name, seed=seed)
    if data is None:
        state = _initial(task, config, seed, initial)
    else:
        state = _State.from_json(data, str(out / "checkpoint.json"))
    return _run(task, config, seed, state, executor, out, callback)


#: The files of a run directory, as :func:`evolve` and :func:`resume` write them.
RUN_FILES = (
    SETTINGS,
    CHECKPOINT,
    "history.csv",
    "best.eant",
    "fitness.png",
    "best.svg",
    "waveforms.png",
    "summary.json",
)


def _replace_finished(out: Path) -> None:
    """Delete the run files of the finished run in ``out``; refuse an unfinished run."""
    import json

    path = out / CHECKPOINT
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        finished = isinstance(data, dict) and data.get("finished") is True
    except FileNotFoundError:
        finished = False
    except (OSError, UnicodeDecodeError, ValueError):
        raise RunError(
            f"{out}: --force replaces only a finished run, and {CHECKPOINT} cannot be read; "
            "delete the directory yourself if the run is of no use"
        ) from None
    if not finished:
        raise RunError(
            f"{out}: holds an unfinished run; continue it with --resume {out} (--force "
            "replaces only a finished run), or delete the directory yourself"
        )
    try:
        # settings.json first: from then on the directory holds no run.
        for name in RUN_FILES:
            (out / name).unlink(missing_ok=True)
    except OSError as exc:
        raise RunError(f"{out}: cannot replace the finished run: {exc.strerror}") from None


def _check_seed(seed: object) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise RunError(f"evolve: expected an int >= 0 but got seed={seed!r}")


def _check_initial(genome: object, task: Task) -> None:
    from ..validate import validate

    if not isinstance(genome, Genome):
        raise TypeError(f"evolve: expected a Genome but got initial={genome!r:.60}")
    validate(genome)
    if tuple(genome.inputs) != tuple(task.inputs) or len(genome.structure.outputs) != task.outputs:
        raise RunError(
            f"evolve: the initial genome has inputs {' '.join(genome.inputs)} and "
            f"{len(genome.structure.outputs)} output(s); the task {task.name} needs inputs "
            f"{' '.join(task.inputs)} (in this order) and {task.outputs}"
        )


# -- the loop ----------------------------------------------------------------------------------


def _initial(
    task: Task, config: EvolutionConfig, seed: int, initial: Genome | None = None
) -> _State:
    """The state before generation 0: copies of the initial structure, random weights (or
    ``initial`` and structural mutations of it, its weights kept)."""
    from ..operators import IdSource, minimal

    st = _State()
    st.rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
    ids = IdSource()
    scale = config.initial_weight_scale
    if initial is not None:
        return _from_genome(st, ids, config, initial)
    g0 = task.initial(ids=ids, rng=st.rng)
    if g0 is not None:
        ids.observe(g0)
    else:
        g0 = minimal(
            task.inputs,
            task.outputs,
            ids=ids,
            activation=task.activation,
            rng=st.rng,
            weight_scale=scale,
        )
        bias = config.initial_bias
        if bias is None:
            bias = bool(task.initial_bias)
        if bias:
            g0 = _with_bias(g0, st.rng, scale)
    outputs = set(g0.structure.outputs)
    for k in range(config.initial_structures):
        if k == 0:
            g = g0
        else:
            w = st.rng.normal(0.0, scale, len(g0))
            w[list(outputs)] = [g0.genes[i].weight for i in sorted(outputs)]
            g = g0.with_weights(w)
        st.population.append(
            Species(k, g.replace(name=f"s{k}"), np.full(len(g), config.sigma0), math.nan, 0)
        )
    st.next_species = config.initial_structures
    st.next_id = ids.next_id
    return st


def _from_genome(st: _State, ids: Any, config: EvolutionConfig, g0: Genome) -> _State:
    """The population of a run started from ``g0``: ``g0`` itself, then structural mutations
    of it (new genes' weights as exploration gives them, the others ``g0``'s)."""
    from ..operators import StructureError, mutate_structure

    ids.observe(g0)
    for k in range(config.initial_structures):
        g = g0
        if k > 0:
            try:
                g = mutate_structure(
                    g0, st.rng, ids, p_m=config.p_m, init_scale=config.subnetwork_weight_scale
                )
            except StructureError:
                g = g0
        st.population.append(
            Species(k, g.replace(name=f"s{k}"), np.full(len(g), config.sigma0), math.nan, 0)
        )
    st.next_species = config.initial_structures
    st.next_id = ids.next_id
    return st


def _with_bias(genome: Genome, rng: np.random.Generator, scale: float) -> Genome:
    """``genome`` with one more input per output neuron: a bias gene (EANT2's bias)."""
    s = genome.structure
    ends = {s.end[i]: i for i in s.outputs}
    genes = []
    for i, gene in enumerate(genome.genes):
        if i in ends:
            genes.append(Bias(float(rng.normal(0.0, scale))))
        if i in s.outputs:
            gene = Neuron(gene.id, gene.arity + 1, gene.weight, gene.activation)
        genes.append(gene)
    if len(genome) in ends:
        genes.append(Bias(float(rng.normal(0.0, scale))))
    return genome.replace(genes=tuple(genes))


def _run(
    task: Task,
    config: EvolutionConfig,
    seed: int,
    state: _State,
    executor: Executor | None,
    out: Path | None,
    callback: Callback | None,
) -> Result:
    start = time.perf_counter()
    # A run finished before this call whose results are all written (summary.json comes
    # last) is only read back: nothing is recomputed or rewritten.
    done = state.finished and out is not None and (out / "summary.json").exists()
    while not state.finished:
        record = _generation(task, config, seed, state, executor)
        if out is not None:
            write_checkpoint(out, state.to_json(task.name, seed))
            from .results import write_history

            write_history(out / "history.csv", state.history)
        if callback is not None:
            callback(record)
    best = state.best
    if best is None:  # a budget too small for a single trial cannot happen (budget >= 1)
        raise RunError("evolve: the run ended without evaluating any controller")
    result = Result(
        task=task.name,
        seed=seed,
        solved=state.solved,
        interactions=state.interactions,
        best=best.replace(name="best"),
        best_fitness=state.best_fitness,
        generations=state.generation,
        history=tuple(state.history),
        config=config,
        wall_time=time.perf_counter() - start,
    )
    held_out = getattr(task, "test", None)
    if callable(held_out):
        # "Solved" by a task with a held-out test (gym: the mean return over fresh episodes,
        # seeds disjoint from training) only when the champion also passes it.
        test = dict(held_out(result.best, seed))
        passed = bool(test.pop("passed"))
        result = dataclasses.replace(
            result, solved=result.solved and passed, test=test, wall_time=result.wall_time
        )
    if out is not None and not done:
        from .results import write_results

        write_results(out, result, task)
    return result


def _schedule(sizes: list[int], generations: int, budget_left: int) -> list[tuple[int, ...]]:
    """Trials per ES generation of each structure, in the counting order, within budget."""
    rows = [[0] * generations for _ in sizes]
    left = budget_left
    for g in range(generations):
        for s, lam in enumerate(sizes):
            r = min(lam, left)
            rows[s][g] = r
            left -= r
    return [tuple(r for r in rs if r > 0) for rs in rows]


def _key(sp: Species) -> tuple[float, int]:
    return (-sp.fitness if not math.isnan(sp.fitness) else math.inf, sp.id)


def _generation(
    task: Task, config: EvolutionConfig, seed: int, st: _State, executor: Executor | None
) -> GenerationRecord:
    gen = st.generation
    pop = st.population
    sizes = [config.batch_size(len(sp.genome)) for sp in pop]
    # A trial of several episodes (gym: --episodes) counts one interaction per episode.
    per_trial = int(getattr(task, "episodes", 1))
    left = (config.budget - st.interactions) // per_trial
    rows = _schedule(sizes, config.exploitation_generations, left)
    jobs = [
        (task, sp.genome, sp.sigmas, config, (seed, 1, gen, sp.id), r)
        for sp, r in zip(pop, rows, strict=True)
    ]
    phases: list[Phase | None]
    if executor is None:
        phases = [exploit(*job) if job[-1] else None for job in jobs]
    else:
        futures = [executor.submit(exploit, *job) if job[-1] else None for job in jobs]
        # Results are taken in submission order: completion order never matters.
        phases = [f.result() if f is not None else None for f in futures]

    # The first solving trial in the counting order (ES generation, structure, row).
    first: tuple[int, int, int] | None = None
    for s, ph in enumerate(phases):
        if ph is None:
            continue
        hits = np.flatnonzero(ph.trial_solved)
        if hits.size:
            t = int(hits[0])
            cum = np.cumsum(ph.sizes)
            g = int(np.searchsorted(cum, t, side="right"))
            r = t - (int(cum[g - 1]) if g else 0)
            if first is None or (g, s, r) < first:
                first = (g, s, r)
    if first is None:
        st.interactions += per_trial * sum(
            int(ph.trial_fitness.size) for ph in phases if ph is not None
        )
    else:
        g1, s1, r1 = first
        counted_best = -math.inf
        for s, ph in enumerate(phases):
            if ph is None:
                continue
            n = sum(rows[s][:g1])
            if g1 < len(rows[s]):
                n += rows[s][g1] if s < s1 else (r1 + 1 if s == s1 else 0)
            st.interactions += per_trial * n
            f = ph.trial_fitness[:n]
            if n and np.any(~np.isnan(f)):
                counted_best = max(counted_best, float(np.nanmax(f)))
        ph = phases[s1]
        t1 = sum(rows[s1][:g1]) + r1
        st.solved = True
        st.best = pop[s1].genome.with_weights(ph.solved_weights)  # type: ignore[union-attr,arg-type]
        solver_fitness = float(ph.trial_fitness[t1])  # type: ignore[union-attr]
        prev = st.best_fitness
        st.best_fitness = solver_fitness

    # Each structure keeps the best weights it has ever had (elitism across phases).
    new_pop = []
    for sp, ph in zip(pop, phases, strict=True):
        if (
            ph is not None
            and not math.isnan(ph.fitness)
            and (math.isnan(sp.fitness) or ph.fitness > sp.fitness)
        ):
            sp = Species(sp.id, sp.genome.with_weights(ph.weights), ph.sigmas, ph.fitness, sp.born)
        new_pop.append(sp)
    pop = new_pop
    ranked = sorted(pop, key=_key)
    if first is None:
        top = ranked[0]
        if not math.isnan(top.fitness) and (
            st.best is None or math.isnan(st.best_fitness) or top.fitness > st.best_fitness
        ):
            st.best, st.best_fitness = top.genome, top.fitness
        elif st.best is None:
            st.best = top.genome
        history_best = st.best_fitness
    else:
        history_best = max(x for x in (counted_best, prev, solver_fitness) if not math.isnan(x))

    record = GenerationRecord(
        generation=gen,
        interactions=st.interactions,
        best_fitness=history_best,
        structures=len(pop),
        mean_size=round(float(np.mean([len(sp.genome) for sp in pop])), 6),
        best_size=len(st.best),
    )
    st.history.append(record)
    st.generation = gen + 1
    if st.solved or config.budget - st.interactions < per_trial:
        st.population = pop
        st.finished = True
        return record
    st.population = _explore(ranked, config, st, gen)
    return record


def _explore(ranked: list[Species], config: EvolutionConfig, st: _State, gen: int) -> list[Species]:
    """Structural selection and exploration: the population of generation ``gen + 1``."""
    from ..operators import IdSource, LineageError, StructureError, crossover, mutate_structure

    half = math.ceil(len(ranked) / 2)
    survivors = ranked[:half] + [
        sp for sp in ranked[half:] if gen - sp.born < config.protection_age
    ]
    cap = config.max_structures
    # Room for at least one offspring, so that exploration never stalls at the cap.
    survivors = survivors[: max(cap - 1, 1)]
    room = cap - len(survivors)
    ids = IdSource(st.next_id)
    rng = st.rng
    children: list[Species] = []
    for k in range(min(room, len(survivors) * config.offspring)):
        parent = survivors[k % len(survivors)]
        genome = parent.genome
        if len(survivors) > 1 and rng.random() < config.p_crossover:
            others = [sp for sp in survivors if sp is not parent]
            other = others[int(rng.integers(len(others)))]
            try:
                genome = crossover(genome, other.genome, rng)
            except LineageError:
                genome = parent.genome
        try:
            child = mutate_structure(
                genome, rng, ids, p_m=config.p_m, init_scale=config.subnetwork_weight_scale
            )
        except StructureError:
            continue
        sid = st.next_species
        st.next_species += 1
        children.append(
            Species(
                sid,
                child.replace(name=f"s{sid}"),
                np.full(len(child), config.sigma0),
                math.nan,
                gen + 1,
            )
        )
    st.next_id = ids.next_id
    return survivors + children
