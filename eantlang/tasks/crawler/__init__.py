"""The crawling robot of the seed paper (section 3, figures 8 and 9; equations 1 to 3).

A rectangular body with a two-link arm at its upper right corner and a touch sensor at the
arm's tip (after Kimura & Kobayashi).  The controller sees the two joint angles and the
touch sensor and changes the angles; when the tip rests on the ground, moving the arm drags
the body along.  The fitness of a trial is the body's average velocity (equation 3).

The task is specified in ``docs/crawler.md``; this package implements it in six modules:

- :mod:`~eantlang.tasks.crawler.physics`: :class:`CrawlerParams` (frozen, hashable,
  validated) and the pure, vectorised step over a batch of robots (:func:`arm_vector`,
  :func:`touching`, :func:`observe`, :func:`joint_changes`, :func:`step_deltas`,
  :func:`step`), and :func:`robot_points`, the one geometry the drawings and the Gymnasium
  renderer of :mod:`eantlang.envs` use;
- :mod:`~eantlang.tasks.crawler.trial`: the trial runners :func:`run_policy` (any batched
  policy function), :func:`run_trial` (one genome), :func:`run_population` (one topology
  with P weight vectors) and :func:`run_batch` (many topologies with their weight vectors
  in one compiled call);
- :mod:`~eantlang.tasks.crawler.compiled`: the physics and the trial loop compiled with
  numba over the kernel of :mod:`eantlang.evaluation.kernel` (the default backend; the
  numpy step of :mod:`~eantlang.tasks.crawler.physics` is the fallback and oracle);
- :mod:`~eantlang.tasks.crawler.task`: :class:`CrawlerTask`, the task of
  :mod:`eantlang.tasks.base`;
- :mod:`~eantlang.tasks.crawler.optimum`: :func:`optimal_velocity`, the optimum v* over the
  1° grid by dynamic programming, which defines when the task counts as learned;
- :mod:`~eantlang.tasks.crawler.plots`: figure 9(c) (:func:`plot_waveforms`) and an
  animation (:func:`animate`), importing matplotlib only when called.

Angles are in degrees everywhere in the API.
"""

from __future__ import annotations

from .optimum import optimal_actions, optimal_velocity
from .physics import (
    DEFAULT_PARAMS,
    INPUTS,
    TOUCH_TOLERANCE,
    CrawlerError,
    CrawlerParams,
    CrawlerState,
    arm_vector,
    initial_state,
    joint_changes,
    observe,
    robot_points,
    step,
    step_deltas,
    touching,
)
from .plots import animate, plot_waveforms
from .task import CrawlerTask
from .trial import Trial, run_batch, run_policy, run_population, run_trial

__all__ = [
    "DEFAULT_PARAMS",
    "INPUTS",
    "TOUCH_TOLERANCE",
    "CrawlerError",
    "CrawlerParams",
    "CrawlerState",
    "CrawlerTask",
    "Trial",
    "animate",
    "arm_vector",
    "initial_state",
    "joint_changes",
    "observe",
    "optimal_actions",
    "optimal_velocity",
    "plot_waveforms",
    "robot_points",
    "run_batch",
    "run_policy",
    "run_population",
    "run_trial",
    "step",
    "step_deltas",
    "touching",
]
