"""The random streams of the exploitation jobs, made without most of ``SeedSequence``'s cost.

Every exploitation job draws from ``default_rng(SeedSequence(words, spawn_key=(0,)))`` and
takes its task seeds from ``SeedSequence(words, spawn_key=(1,)).generate_state(n)``
(:func:`eantlang.evolution.exploitation._start`), ``words`` being the run's seed, 1, the
generation and the structure's id.  Making the generator costs numpy about 20 µs, most of
it Python-level work around a few hundred 32-bit integer operations, and the engine makes
one per structure and generation: about 8% of a compiled crawler run.

:func:`state` computes what ``SeedSequence(words, spawn_key=(spawn,)).generate_state(n)``
gives — numpy's algorithm, which NEP 19 freezes (a ``SeedSequence`` always gives the same
state) — written out for four words below 2**32: the mixing of the first three words is
shared by every structure of a generation (it is kept for the last prefix seen), so each
structure costs the steps that involve its id and the spawn key only.  :func:`generator`
seeds ``PCG64`` with that state through a :class:`~numpy.random.bit_generator.
ISeedSequence`: the same stream as ``default_rng(SeedSequence(...))``, bit for bit.  Any
other entropy goes to numpy's ``SeedSequence``.  The tests hold both to numpy's own.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import numpy as np
from numpy.random.bit_generator import ISeedSequence

__all__ = ["generator", "generators", "state"]

_M = 0xFFFFFFFF
_U64 = np.dtype(np.uint64)
_INIT_A, _MULT_A = 0x43B0D7E5, 0x931E8875
_INIT_B, _MULT_B = 0x8B51F9DD, 0x58F38DED
_MIX_L, _MIX_R = 0xCA01F9DD, 0x4973F715


def _constants(init: int, mult: int, count: int) -> list[tuple[int, int]]:
    """The (xor, multiplier) pair of each of ``count`` successive hash steps: the hash
    constants depend only on the number of steps before, never on the data."""
    out = []
    h = init
    for _ in range(count):
        after = (h * mult) & _M
        out.append((h, after))
        h = after
    return out


_A = _constants(_INIT_A, _MULT_A, 20)  # 4 to fill the pool, 12 to mix it, 4 for the spawn key
_B = _constants(_INIT_B, _MULT_B, 64)


def _hash(value: int, k: int) -> int:
    x, m = _A[k]
    v = ((value ^ x) * m) & _M
    return v ^ (v >> 16)


def _mix(x: int, y: int) -> int:
    r = (_MIX_L * x - _MIX_R * y) & _M
    return r ^ (r >> 16)


def _prefix(w0: int, w1: int, w2: int) -> tuple[int, ...]:
    """The pool words 0-2 after the mixing of the four words, which the fourth word never
    reaches, and the three hashed values that the mixing adds into word 3."""
    p0, p1, p2 = _hash(w0, 0), _hash(w1, 1), _hash(w2, 2)
    h0 = _hash(p0, 4)  # source 0 into 1, 2, 3 (hash steps 4, 5, 6)
    p1 = _mix(p1, h0)
    p2 = _mix(p2, _hash(p0, 5))
    h0 = _hash(p0, 6)
    p0 = _mix(p0, _hash(p1, 7))  # source 1 into 0, 2, 3 (7, 8, 9)
    p2 = _mix(p2, _hash(p1, 8))
    h1 = _hash(p1, 9)
    p0 = _mix(p0, _hash(p2, 10))  # source 2 into 0, 1, 3 (10, 11, 12)
    p1 = _mix(p1, _hash(p2, 11))
    h2 = _hash(p2, 12)
    return p0, p1, p2, h0, h1, h2


_last: tuple[tuple[int, int, int], tuple[int, ...]] | None = None
_spawned: dict[int, tuple[int, int, int, int]] = {}
_A3, _A13, _A14, _A15 = _A[3], _A[13], _A[14], _A[15]


def _shared(words: Sequence[int]) -> tuple[int, ...]:
    """:func:`_prefix` of the first three words (kept for the last prefix seen)."""
    global _last
    key = (words[0], words[1], words[2])
    last = _last
    if last is None or last[0] != key:
        last = _last = (key, _prefix(*key))
    return last[1]


def _spawn_hashes(spawn: int) -> tuple[int, ...]:
    s = _spawned.get(spawn)
    if s is None:
        if len(_spawned) > 16:
            _spawned.clear()
        s = _spawned[spawn] = tuple(_hash(spawn, 16 + i) for i in range(4))  # type: ignore[assignment]
    return s


def _pool(words: Sequence[int], spawn: int) -> tuple[int, int, int, int]:
    """The pool of ``SeedSequence(words, spawn_key=(spawn,))`` (the mixing written out:
    this runs once per structure and generation)."""
    p0, p1, p2, h0, h1, h2 = _shared(words)
    m, ml, mr = _M, _MIX_L, _MIX_R
    x, k = _A3
    v = ((words[3] ^ x) * k) & m
    p3 = v ^ (v >> 16)
    for h in (h0, h1, h2):  # sources 0, 1 and 2 into word 3
        r = (ml * p3 - mr * h) & m
        p3 = r ^ (r >> 16)
    x, k = _A13  # source 3 into 0, 1, 2
    v = ((p3 ^ x) * k) & m
    r = (ml * p0 - mr * (v ^ (v >> 16))) & m
    p0 = r ^ (r >> 16)
    x, k = _A14
    v = ((p3 ^ x) * k) & m
    r = (ml * p1 - mr * (v ^ (v >> 16))) & m
    p1 = r ^ (r >> 16)
    x, k = _A15
    v = ((p3 ^ x) * k) & m
    r = (ml * p2 - mr * (v ^ (v >> 16))) & m
    p2 = r ^ (r >> 16)
    s = _spawn_hashes(spawn)
    r = (ml * p0 - mr * s[0]) & m
    p0 = r ^ (r >> 16)
    r = (ml * p1 - mr * s[1]) & m
    p1 = r ^ (r >> 16)
    r = (ml * p2 - mr * s[2]) & m
    p2 = r ^ (r >> 16)
    r = (ml * p3 - mr * s[3]) & m
    p3 = r ^ (r >> 16)
    return p0, p1, p2, p3


def _fast(words: Sequence[int], spawn: int) -> bool:
    if len(words) != 4 or type(spawn) is not int or not 0 <= spawn <= _M:
        return False
    a, b, c, d = words
    return (
        type(a) is int and type(b) is int and type(c) is int and type(d) is int
        and min(a, b, c, d) >= 0 and max(a, b, c, d) <= _M
    )  # fmt: skip


def state(words: Sequence[int], spawn: int, n: int) -> np.ndarray:
    """``SeedSequence(words, spawn_key=(spawn,)).generate_state(n)`` (uint32 words)."""
    if not _fast(words, spawn):
        return np.random.SeedSequence(list(words), spawn_key=(spawn,)).generate_state(n)
    return np.array(_state(_pool(words, spawn), n), dtype=np.uint32)


def _state(pool: tuple[int, ...], n: int) -> list[int]:
    b = _B if n <= len(_B) else _constants(_INIT_B, _MULT_B, n)
    out = []
    m = _M
    for i in range(n):
        x, k = b[i]
        v = ((pool[i & 3] ^ x) * k) & m
        out.append(v ^ (v >> 16))
    return out


class _State(ISeedSequence):
    """A seed sequence that gives ``PCG64`` the four 64-bit words it was made with."""

    __slots__ = ("words",)

    def __init__(self, words: np.ndarray) -> None:
        self.words = words

    def generate_state(self, n_words: int, dtype: type = np.uint32) -> np.ndarray:
        if n_words != 4 or np.dtype(dtype) != np.uint64:
            raise ValueError("this seed sequence seeds PCG64 only")
        return self.words


def generator(words: Sequence[int], spawn: int) -> np.random.Generator:
    """``np.random.default_rng(np.random.SeedSequence(words, spawn_key=(spawn,)))``: the
    same stream, for non-negative int ``words``."""
    if not _fast(words, spawn):
        return np.random.default_rng(np.random.SeedSequence(list(words), spawn_key=(spawn,)))
    w = _state(_pool(words, spawn), 8)
    seed = np.array(
        [w[0] | w[1] << 32, w[2] | w[3] << 32, w[4] | w[5] << 32, w[6] | w[7] << 32], _U64
    )
    return np.random.Generator(np.random.PCG64(_State(seed)))


_A_STEPS = np.array([_A[3], _A[13], _A[14], _A[15]], _U64)
_B_PCG = np.array(_B[:8], _U64)


def generators(seeds: Sequence[Sequence[int]], spawn: int) -> list[np.random.Generator]:
    """``[generator(words, spawn) for words in seeds]``.  When numba is loaded already and
    the seeds share their first three words (the structures of one generation), the
    per-structure mixing runs as one compiled call (:func:`eantlang.evolution.compiled.
    states`): the same states."""
    lasts = _lasts(seeds, spawn)
    if lasts is None:
        return [generator(w, spawn) for w in seeds]
    from .compiled import states

    prefix = np.array(_shared(seeds[0]), _U64)
    hashes = np.array(_spawn_hashes(spawn), _U64)
    words = states(prefix, hashes, lasts, _A_STEPS, _B_PCG)
    # Pairs of 32-bit words as numpy's generate_state(4, uint64) joins them (little-endian).
    return [np.random.Generator(np.random.PCG64(_State(row))) for row in words.view(_U64)]


def _lasts(seeds: Sequence[Sequence[int]], spawn: int) -> list[int] | None:
    """The fourth words of ``seeds`` when :func:`generators` may take its compiled path:
    numba loaded, several seeds of four 32-bit ints that share their first three; else
    None."""
    if len(seeds) < 2 or "numba" not in sys.modules or sys.byteorder != "little":
        return None
    first = seeds[0]
    if not _fast(first, spawn):
        return None
    a, b, c = first[0], first[1], first[2]
    lasts = []
    for w in seeds:
        if len(w) != 4 or w[0] != a or w[1] != b or w[2] != c or type(w[3]) is not int:
            return None
        lasts.append(w[3])
    return lasts if min(lasts) >= 0 and max(lasts) <= _M else None
