"""The comparison of ``bench/compare.py``: the methods, the task variants and where the
results go (seed paper section 3; thesis §5.4.1 for XOR).

- :mod:`bench.comparison.run`: one seeded run of a method (:func:`run_job`), the jobs the
  options ask for and running them in a process pool, the machine's description;
- :mod:`bench.comparison.statistics`: trials to learn (mean, median, p90, runs solved;
  an unsolved run counts its whole budget) and best-so-far curves;
- :mod:`bench.comparison.report`: the generated page ``docs/results.md``, its plots and
  figure 9, and the raw measurements as JSON.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent.parent

#: The paper's figures (seed paper section 3; thesis §5.4.1 for XOR).
PUBLISHED = {
    "crawler": (("EANT (paper, 50 runs)", 3520), ("GA-IS (Tsuchiya et al., as cited)", 10000)),
    "xor": (("EANT (thesis, 100 runs)", 1234), ("NEAT (as cited in the thesis)", 4755)),
}

#: Crawler methods, in table order: key -> label.
METHODS = {
    "eant": "EANT (ES)",
    "eant2": "EANT2 (CMA-ES)",
    "cmaes": "CMA-ES, fixed net 9(a)",
    "neat": "neat-python",
    "ga-is": "GA-IS policy + plain GA",
    "random": "random search, net 9(a)",
}
XOR_METHODS = {"eant": "EANT (ES)", "eant2": "EANT2 (CMA-ES)", "neat": "neat-python"}

#: Task variants of the generalisation check (make_task options of the crawler).
VARIANTS: dict[str, dict[str, Any]] = {
    "default": {},
    "delta_max=5": {"delta_max": 5.0},
    "delta_max=15": {"delta_max": 15.0},
    "theta0=(60,100)": {"theta0": (60.0, 100.0)},
}

DOCS = ROOT / "docs"
FIGURES = DOCS / "results"
RAW = ROOT / "bench" / "results" / "compare.json"
