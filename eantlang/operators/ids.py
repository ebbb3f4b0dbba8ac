"""Fresh neuron ids: the innovation counter of a run (thesis §5.3.4, seed paper section 2).

Every neuron of EANT carries a global identification number.  One :class:`IdSource` is
shared by a whole run, so that a neuron keeps its identity in every descendant and
crossover can align genomes of one lineage by id (thesis p. 88).  Ids handed out are never
handed out again; :attr:`IdSource.next_id` is the whole state and is saved with a run.
"""

from __future__ import annotations

from ..limits import MAX_INT_DIGITS
from ..model import Genome, Neuron
from .errors import OperatorError

__all__ = ["IdSource"]

#: The first id that a genome's text cannot hold (it has one digit too many).
_END = 10**MAX_INT_DIGITS


class IdSource:
    """A counter of neuron ids: :meth:`fresh` returns ``next_id`` and advances it.

    ``IdSource(next_id)`` restores a saved source.  :meth:`above` builds one that starts
    above every neuron id of some genomes (for example, those read from a file).
    """

    __slots__ = ("_next",)

    def __init__(self, next_id: int = 0) -> None:
        self._next = _check_next("IdSource", next_id)

    @classmethod
    def above(cls, *genomes: Genome) -> IdSource:
        """A source whose ids are greater than every neuron id of ``genomes``."""
        return cls().observe(*genomes)

    @property
    def next_id(self) -> int:
        """The id that :meth:`fresh` returns next (the saved state of the source)."""
        return self._next

    @next_id.setter
    def next_id(self, value: int) -> None:
        value = _check_next("IdSource.next_id", value)
        if value < self._next:
            # Going back would hand out ids that already name neurons of the run.
            raise OperatorError(
                f"IdSource.next_id: cannot go back from {self._next} to {value}; "
                "ids handed out are never reused"
            )
        self._next = value

    def fresh(self) -> int:
        """A new id, never returned before by this source; :class:`OperatorError` once the
        ids would have more digits than a genome's text may hold (4,300:
        :data:`~eantlang.limits.MAX_INT_DIGITS`)."""
        value = self._next
        if value >= _END:
            raise OperatorError(
                f"no new neuron id: every id of at most {MAX_INT_DIGITS:,} digits above the "
                "genome's is taken (a genome's text holds no longer id)"
            )
        self._next = value + 1
        return value

    def observe(self, *genomes: Genome) -> IdSource:
        """Move ``next_id`` above every neuron id of ``genomes`` (never down); return self."""
        top = self._next
        for genome in genomes:
            if not isinstance(genome, Genome):
                raise TypeError(f"IdSource: expected Genome objects but got {genome!r:.60}")
            for gene in genome.genes:
                if type(gene) is Neuron and gene.id >= top:
                    top = gene.id + 1
        self._next = top
        return self

    def __repr__(self) -> str:
        return f"IdSource(next_id={self._next})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, IdSource):
            return NotImplemented
        return self._next == other._next

    __hash__ = None  # type: ignore[assignment]  # mutable


def _check_next(where: str, value: object) -> int:
    # numpy integers (e.g. read back from a checkpoint array) are fine; bools and floats not.
    if isinstance(value, bool) or not hasattr(value, "__index__"):
        raise TypeError(f"{where}: expected int but got next_id={value!r}")
    value = value.__index__()
    if value < 0:
        raise OperatorError(f"{where}: next_id must be >= 0 but got next_id={value!r}")
    return value
