"""Structural selection (thesis §5.3.5–5.3.6): which structures survive an exploration step.

The structures ranked best first, the better half survives, and so does every structure
younger than ``protection_age`` exploration generations (M) "regardless of its fitness".
Survivors leave room for at least one offspring, so that exploration never stalls: they are
at most ``max_structures - 1`` — cut from the worst *non-protected* survivors up, never a
protected one and never the best structure.  When protected structures alone (with the best)
fill the cap, they all survive and one offspring is still made: the population then exceeds
``max_structures`` for one generation (until those structures come of age).

(Before this rule the survivors were cut to ``max_structures - 1`` after the protected ones
were added, which could drop a protected structure: 2 of 227 over seeds 600–609, issue 15.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol, TypeVar

__all__ = ["offspring_room", "survivors"]


class _Ranked(Protocol):
    born: int


S = TypeVar("S", bound=_Ranked)


def survivors(
    ranked: Sequence[S], generation: int, *, cap: int, protection_age: int
) -> list[S]:
    """The survivors of ``ranked`` (the population best first) after exploration
    generation ``generation``, best first: the better half and every protected structure
    (``generation - born < protection_age``), the worst non-protected ones (never the best)
    cut while there are more than ``max(cap - 1, 1)``."""
    half = math.ceil(len(ranked) / 2)
    protected = [generation - sp.born < protection_age for sp in ranked]
    keep = [k for k in range(len(ranked)) if k < half or protected[k]]
    excess = len(keep) - max(cap - 1, 1)
    if excess > 0:
        dropped = set()
        for k in reversed(keep[1:]):
            if excess == 0:
                break
            if not protected[k]:
                dropped.add(k)
                excess -= 1
        keep = [k for k in keep if k not in dropped]
    return [ranked[k] for k in keep]


def offspring_room(survivors: int, cap: int) -> int:
    """Offspring places beside ``survivors`` structures under the cap: at least one."""
    return max(cap - survivors, 1)
