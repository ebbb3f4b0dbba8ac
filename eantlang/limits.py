"""The limits of eantlang's inputs, in one place: how much one value may make eantlang
allocate or compute.

A value beyond its limit is refused before anything is allocated, with one line naming the
value, its limit and why (``docs/reliability.md``, "Bounded work"); nothing is clamped.
Each limit is either a property of the machine that no useful input comes near (the size of
a text file, the steps of one trial) or derived from the other arguments (a generation
never needs more offspring than the run's budget can evaluate).

This module is the bottom layer: it imports nothing of eantlang.
"""

from __future__ import annotations

__all__ = [
    "MAX_COUNT",
    "MAX_FRAMES",
    "MAX_INT_DIGITS",
    "MAX_JSON_BYTES",
    "MAX_POPULATION",
    "MAX_STEPS",
    "MAX_STEP_SIZE",
    "MAX_TEXT_BYTES",
    "SMALL_POPULATION",
    "population_limit",
]

#: Bytes of a genome file, a run file or a JSON file of inputs that eantlang reads at most
#: (the largest genome eant mutate may grow is about 1 MB of text).
MAX_TEXT_BYTES = 64 * 1024**2
#: Bytes of ``settings.json`` or ``checkpoint.json`` read at most (a checkpoint holds the
#: population's genomes and the history: a few MB for the longest runs).
MAX_JSON_BYTES = 256 * 1024**2
#: Digits of a genome's integer (an id, an arity, a jumper target, ``outputs``) at most:
#: Python's default limit of integer conversion (:func:`sys.get_int_max_str_digits`), which
#: keeps a conversion, quadratic in the digits, short; a longer one is a ``too-long``
#: problem of the genome.
MAX_INT_DIGITS = 4_300
#: An integer of a run file (a budget, a population size, a number of generations) is
#: below 10^30: the most digits (30) an integer option takes on the command line, and far
#: fewer than ``settings.json`` reads back (100).
MAX_COUNT = 10**30
#: Steps of one trial or episode, at most (a trial's arrays grow linearly with it).
MAX_STEPS = 10**6
#: Frames of one animation (``--animate``): matplotlib keeps every frame in memory until the
#: GIF is written (about 0.2 MB each); longer trials are refused, not cut.
MAX_FRAMES = 2_000
#: Offspring, structures or a CMA-ES population of one generation never exceed the budget
#: (no generation can evaluate more) — or this many when the budget is smaller, so that a
#: short run keeps its defaults.
SMALL_POPULATION = 100
#: ... and never this many, whatever the budget: each holds a weight vector of every
#: structure in memory.
MAX_POPULATION = 100_000
#: Step sizes (``sigma0``, ``cmaes_sigma0``, the step sizes of a checkpoint) at most: a
#: mutation multiplies a step size by a log-normal factor and adds its product with a
#: normal number to a weight, which must stay finite.
MAX_STEP_SIZE = 1e100


def population_limit(budget: int) -> int:
    """The most offspring (or structures, or CMA-ES population) one generation may have
    under ``budget`` interactions: the budget, at least :data:`SMALL_POPULATION`, at most
    :data:`MAX_POPULATION`."""
    return min(MAX_POPULATION, max(budget, SMALL_POPULATION))
