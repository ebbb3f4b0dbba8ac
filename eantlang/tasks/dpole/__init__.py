"""Double pole balancing (Wieland 1991), the benchmark of the neuroevolution literature.

The specification, summarised in ``docs/dpole.md``, is Gomez's simulator as shipped in
NEAT; the thesis compares EANT with CE, ESP, NEAT and CMA-ES on it (Table 5.1).  Layers:

- :mod:`.physics`: constants, equations of motion, RK4 steps, failure, observation and
  force, compiled by numba; :mod:`.reference` the same in plain Python (the tests' oracle);
- :mod:`.spec`: the contract's shared definitions: inputs, trial lengths, Gruau's damping
  fitness, the generalisation grid; :mod:`.trial`: the numpy-network runners and the
  recorded :class:`Trial`; :mod:`.compiled`: whole trials in one compiled call over the
  kernel's networks;
- :mod:`.task`: the tasks ``dpole`` and ``dpole-nv`` (:class:`DoublePoleTask`);
- :mod:`.plots`: the champion's cart position and pole angles, and an animation.
"""

from .spec import INPUTS, INPUTS_NV, DoublePoleError, damping_fitness, generalization_starts
from .task import BACKENDS, DoublePoleTask
from .trial import Trial, run_population, run_trial

__all__ = [
    "BACKENDS",
    "INPUTS",
    "INPUTS_NV",
    "DoublePoleError",
    "DoublePoleTask",
    "Trial",
    "damping_fitness",
    "generalization_starts",
    "run_population",
    "run_trial",
]
