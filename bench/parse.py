"""Parse + validate throughput of the genome language, against Lark's bare lexer.

Run: ``.venv/bin/python bench/parse.py [--sizes 1000,10000,...] [--repeat N]``.

For genomes of 10^3 .. 10^6 genes this measures, in one run and on the same text:

- ``parse+validate``: :func:`eantlang.loads` then :func:`eantlang.language.validate` (a fresh genome
  each repetition, so the derived structure is computed every time);
- ``lex``: Lark's basic lexer alone over the same text with the same grammar — one token
  per gene, the floor under any Lark parser of this grammar.

It prints genes per second, the ratio parse+validate / lex, and the per-gene cost relative
to the 10^4 run (linear growth shows as a ratio near 1).  Times are the minimum of
``--repeat`` runs, because the machine is shared.  Targets: at 10^5 genes at
least 100,000 genes/s and within 3x of lexing; per-gene cost at 10^6 within 1.5x of 10^4.

The genomes are like evolved ones (seed paper, section 3): a random tree of neurons of
arity 1 to 4, inputs, bias genes, forward and recurrent jumpers, weights with up to 17
significant digits, ten genes to a line.
"""

from __future__ import annotations

import argparse
import gc
import random
import sys
import time
from collections.abc import Callable

from lark import Lark
from lark.lexer import LexerThread

import eantlang
from eantlang.language.parser import grammar_text


def make_text(n_genes: int, seed: int = 0) -> str:
    """A valid genome block of exactly ``n_genes`` genes (built without recursion)."""
    if n_genes < 2:
        raise ValueError(f"make_text: expected n_genes >= 2 but got n_genes={n_genes!r}")
    rng = random.Random(seed)
    genes: list[str] = []
    slots: list[int] = []  # inputs still to read of the open neurons, innermost last
    owed = 0  # sum(slots): genes that must still follow
    by_depth: list[list[int]] = []  # neuron ids by depth, for forward jumpers
    next_id = 0

    def weight() -> str:
        return f"={rng.uniform(-2, 2)!r}" if rng.random() < 0.8 else ""

    while len(genes) < n_genes:
        rest = n_genes - len(genes) - 1  # genes after this one
        # A neuron of arity a leaves owed - 1 + a genes owed (owed = 0: a new output); it
        # must fit in what is left, and must not leave a single gene behind at top level.
        max_arity = min(4, rest - max(owed - 1, 0))
        want_neuron = not slots or (len(slots) < 12 and rng.random() < 0.3)
        if slots and owed - 1 == 0 and rest == 1:
            want_neuron, max_arity = True, 1  # closing now would strand the last gene
        if want_neuron and max_arity >= 1:
            arity = rng.randint(1, max_arity)
            depth = len(slots)
            while len(by_depth) <= depth:
                by_depth.append([])
            by_depth[depth].append(next_id)
            genes.append(f"N{next_id}/{arity}{weight()}")
            next_id += 1
            if slots:
                slots[-1] -= 1
                owed -= 1
            slots.append(arity)
            owed += arity
            continue
        r = rng.random()
        deeper = by_depth[len(slots)] if len(slots) < len(by_depth) else []
        if r < 0.55:
            genes.append(f"I{rng.choice(('x', 'y', 'theta1', 'theta2', 'touch'))}{weight()}")
        elif r < 0.7:
            genes.append(f"B{weight()}")
        elif r < 0.85 and deeper:
            genes.append(f"JF{rng.choice(deeper)}{weight()}")
        else:
            genes.append(f"JR{rng.randrange(next_id)}{weight()}")
        slots[-1] -= 1
        owed -= 1
        while slots and slots[-1] == 0:
            slots.pop()
    body = "\n".join("  " + " ".join(genes[i : i + 10]) for i in range(0, len(genes), 10))
    return f"genome bench {{\n  inputs x y theta1 theta2 touch\n{body}\n}}\n"


def best_of(repeat: int, fn: Callable[[], object]) -> float:
    """The minimum wall time of ``repeat`` calls (garbage collection between, not during)."""
    times = []
    for _ in range(repeat):
        gc.collect()
        gc.disable()
        try:
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        finally:
            gc.enable()
    return min(times)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table; exit 1 when a target is missed."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1000,10000,100000,1000000")
    ap.add_argument("--repeat", type=int, default=5, help="runs per size (min is kept)")
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]

    # The grammar as shipped; non-strict, because the basic lexer's collision check rejects
    # NAME against GENE (the parser's contextual lexer keeps them in separate states).
    # Lark.lex() builds a new lexer (about 60 ms) on every call when a parser is configured;
    # build it once, so that only lexing is timed.
    lexer = Lark(grammar_text(), parser="lalr", lexer="basic")._build_lexer()

    def lex(text: str) -> int:
        return sum(1 for _ in LexerThread.from_text(lexer, text).lex(None))

    def parse_validate(text: str) -> int:
        (genome,) = eantlang.loads(text)
        eantlang.validate(genome)
        return len(genome)

    print(f"eantlang parse+validate vs Lark lexing (min of {args.repeat} runs)")
    print(
        f"{'genes':>9} {'parse+val s':>12} {'genes/s':>10} {'lex s':>8} {'ratio':>6} "
        f"{'per-gene vs 1e4':>16}"
    )
    results: dict[int, tuple[float, float]] = {}
    for n in sizes:
        text = make_text(n)
        assert parse_validate(text) == n  # also warms up the parser
        repeat = args.repeat if n < 1_000_000 else max(2, args.repeat // 2)
        t_parse = best_of(repeat, lambda text=text: parse_validate(text))
        t_lex = best_of(repeat, lambda text=text: lex(text))
        results[n] = (t_parse, t_lex)
        base = results.get(10_000)
        rel = f"{(t_parse / n) / (base[0] / 10_000):.2f}x" if base else "-"
        print(
            f"{n:>9} {t_parse:>12.4f} {n / t_parse:>10,.0f} {t_lex:>8.4f} "
            f"{t_parse / t_lex:>5.2f}x {rel:>16}"
        )

    ok = True
    if 100_000 in results:
        t_parse, t_lex = results[100_000]
        rate, ratio = 100_000 / t_parse, t_parse / t_lex
        good = rate >= 100_000 and ratio <= 3.0
        ok &= good
        print(
            f"target 10^5: {rate:,.0f} genes/s (>= 100,000) and {ratio:.2f}x lexing (<= 3): "
            + ("met" if good else "MISSED")
        )
    if 10_000 in results and 1_000_000 in results:
        growth = (results[1_000_000][0] / 1e6) / (results[10_000][0] / 1e4)
        good = growth <= 1.5
        ok &= good
        print(
            f"target linear: per-gene cost at 10^6 is {growth:.2f}x that at 10^4 (<= 1.5): "
            + ("met" if good else "MISSED")
        )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
