"""The tests of a double pole champion: the 100,000-action test, its perturbed repeats and
the 625-start generalisation grid (``docs/dpole.md``), with what they cost kept low (the
known results, the cheaper test first).  :class:`ChampionTests` is a part of
:class:`eantlang.tasks.dpole.task.DoublePoleTask`: it reads the task's ``run``,
``backend``, ``velocities``, ``steps`` and the kept results that the task's constructor
makes."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...model import Genome
from ..base import network_key
from . import physics
from .spec import (
    GENERALIZATION_STEPS,
    GENERALIZATION_TARGET,
    PERTURBED_SCALES,
    TEST_STEPS,
    generalization_starts,
)
from .trial import run_population

__all__ = ["ChampionTests"]

#: Solving Markov trials a task keeps for their champion tests (the oldest dropped).
_KNOWN = 4096
#: While the batch champions are tested on the grid first, every this many is tested on
#: the long test first (to notice when the long test fails sooner again).
_PROBE = 16
#: ... and the others run this many actions of the long test before the grid.
_CAP = 5_000



class ChampionTests:
    """The champion tests of :class:`~eantlang.tasks.dpole.task.DoublePoleTask`."""

    def generalization(self, genome: Genome, *, early: bool = False) -> tuple[int, np.ndarray]:
        """The generalisation test of ``genome`` (its own weights): 625 trials of 1,000
        actions from the grid, observed as the task observes.  Returns the score (trials
        balanced for all 1,000 actions) and each start's T (625,).  With ``early``, stops
        as soon as the outcome against the target of 200 is decided (the remaining T are
        -1 and the score is a bound that decides it)."""
        starts = generalization_starts()
        target = GENERALIZATION_TARGET if early else -1
        if self.backend == "compiled":
            from .compiled import grid

            return grid(
                genome,
                starts,
                velocities=self.velocities,
                steps=GENERALIZATION_STEPS,
                target=target,
            )
        balanced = np.full(len(starts), -1, dtype=np.int64)
        chunk = 125 if early else len(starts)
        score = 0
        for k in range(0, len(starts), chunk):
            part = starts[k : k + chunk]
            b, _ = self.run(
                [genome],
                [np.repeat(genome.weights[None, :], len(part), axis=0)],
                starts=part,
                steps=GENERALIZATION_STEPS,
            )
            balanced[k : k + chunk] = b
            score += int(np.sum(b == GENERALIZATION_STEPS))
            left = len(starts) - (k + chunk)
            if early and (score >= target or score + left < target):
                break
        return score, balanced

    def perturbed(self, genome: Genome) -> list[int]:
        """T of the 100,000-action test from s0 with every force scaled by each of
        :data:`PERTURBED_SCALES` (its own weights, observed as the task observes)."""
        key = network_key(genome)
        known = self._perturbed.get(key)
        if known is None:
            known = tuple(self._run_perturbed(genome))
            self._perturbed[key] = known
            if len(self._perturbed) > _KNOWN:
                self._perturbed.popitem(last=False)
        return list(known)

    def _run_perturbed(self, genome: Genome) -> list[int]:
        if self.backend != "compiled":  # the numpy network, action by action: the same bits
            w = genome.weights[None, :]
            return [
                int(
                    run_population(
                        genome, w, velocities=self.velocities, steps=TEST_STEPS, scale=f
                    )[0][0]
                )
                for f in PERTURBED_SCALES
            ]
        from .compiled import resume

        start = np.array(physics.START)
        return [
            resume(
                genome, start, np.zeros(1), velocities=self.velocities, steps=TEST_STEPS, scale=f
            )[0]
            for f in PERTURBED_SCALES
        ]

    def robust(self, genome: Genome) -> bool:
        """Whether ``genome`` balances the 100,000 actions of both perturbed tests."""
        return all(t == TEST_STEPS for t in self.perturbed(genome))

    def champion_test(self, genome: Genome, *, early: bool = True) -> dict[str, Any]:
        """The tests of a champion (its own weights): ``test_balanced``, T of one trial of
        100,000 actions from s0 observed as the task observes; ``perturbed``, T of the same
        test with the forces scaled by 1 ± 2^-40 (None when the first test failed and
        ``early``); ``generalization``, the score of 625 (None when the first tests failed
        and ``early``); ``solved``: every test the task asks for passed (with velocities
        the long and the perturbed tests; without, the generalisation too)."""
        t = self._known.get(network_key(genome))
        if t is None:
            (t,), _ = self.run([genome], [genome.weights[None, :]], steps=TEST_STEPS)
        passed = int(t) == TEST_STEPS
        score: int | None = None
        perturbed: list[int] | None = None
        if passed or not early:
            perturbed = self.perturbed(genome)
            passed = passed and all(p == TEST_STEPS for p in perturbed)
        if passed or not early:
            score, _ = self.generalization(genome, early=early)
        return {
            "test_balanced": int(t),
            "perturbed": perturbed,
            "generalization": score,
            "solved": bool(
                passed
                and (self.velocities or (score is not None and score >= GENERALIZATION_TARGET))
            ),
        }

    def _solves(self, genome: Genome, balanced: int, state: np.ndarray, net: np.ndarray) -> bool:
        """``champion_test(genome)["solved"]`` of a batch's best without velocities, whose
        evaluation (1,000 actions from s0, the test's first 1,000) balanced ``balanced``
        actions and ended in ``state`` and the recurrent state ``net``: a trial that failed
        is not run again, and one that did not continues from there instead of starting
        again.  The same outcome as ``champion_test``, at less cost."""
        if balanced < self.steps:
            return False  # it fails the 100,000-action test where it failed its trial
        if self.backend != "compiled":
            return self.champion_test(genome)["solved"]
        from .compiled import resume

        # The outcome is the conjunction of two tests; the cheaper one to fail goes first.
        # After a best that balanced the 100,000 actions but failed the generalisation
        # (a search converged near such a controller) the next bests run _CAP actions of
        # the long test, then the grid, then the rest of the long test (every _PROBE-th
        # the whole long test first), until one fails the long test.
        c = self._grid_first
        grid_first = c > 0 and c % _PROBE != 0
        left = TEST_STEPS - self.steps
        if grid_first:
            more, there = resume(genome, state, net, velocities=False, steps=_CAP)
            if more != _CAP:
                self._grid_first = 0
                return False
            if not self._generalizes(genome):
                self._grid_first = c + 1
                return False
            state, net, left = there.states[0], there.nets[0], left - _CAP
        more, _ = resume(genome, state, net, velocities=False, steps=left)
        if more != left:
            self._grid_first = 0
            return False
        if grid_first:
            return self.robust(genome)  # the grid passed before
        ok = self._generalizes(genome)
        if not ok:
            self._grid_first = c + 1
        return ok and self.robust(genome)

    def _generalizes(self, genome: Genome) -> bool:
        """Whether ``genome`` scores at least 200 of the 625 starts, decided early, the starts
        that failed soonest in the earlier tests run first (the order changes only where an
        early decision comes, not the decision)."""
        from .compiled import grid

        order = np.argsort(self._grid_key, kind="stable")
        score, balanced = grid(
            genome,
            generalization_starts(),
            velocities=False,
            steps=GENERALIZATION_STEPS,
            target=GENERALIZATION_TARGET,
            order=order,
        )
        ran = balanced >= 0
        self._grid_key[ran] = balanced[ran]
        return score >= GENERALIZATION_TARGET
