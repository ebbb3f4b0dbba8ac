"""Render the seed paper's figures 2(a), 2(b), 5 and 6 from the example genomes.

Kassahun & Sommer, section 2: figure 2 encodes one network three ways (the network, the
tree program, the linear genome), figure 5 gives the integer values and a shaded
sub-network of that genome, figure 6 shows a structural mutation (N1 loses its input y and
gains a self-recurrent connection).  This script draws them with :mod:`eantlang.pictures.draw`, the
same code as ``eant draw`` and ``Genome._repr_svg_``, into ``docs/figures/*.svg``::

    .venv/bin/python docs/figures/make.py             # the SVGs shown in docs/drawing.md
    .venv/bin/python docs/figures/make.py --png /tmp  # also PNGs there, to look at
"""

from __future__ import annotations

import argparse
from pathlib import Path

import eantlang
from eantlang.pictures import draw

HERE = Path(__file__).resolve().parent
EXAMPLES = HERE.parent.parent / "examples"

#: (file written, example genome, view, weights on the edges)
FIGURES: tuple[tuple[str, str, str, bool], ...] = (
    ("fig2a", "fig5", "topology", True),
    ("fig2b", "fig5", "tree", False),
    ("fig5", "fig5", "genome", True),
    ("fig6_before", "fig6_before", "topology", True),
    ("fig6_after", "fig6_after", "topology", True),
    ("fig6_before_genome", "fig6_before", "genome", True),
    ("fig6_after_genome", "fig6_after", "genome", True),
)


def main(argv: list[str] | None = None) -> None:
    """Write every figure as SVG into this directory (and as PNG into ``--png DIR``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--png", metavar="DIR", type=Path, help="also write PNGs into DIR")
    args = parser.parse_args(argv)
    for name, example, view, weights in FIGURES:
        genome = eantlang.validate(eantlang.load(EXAMPLES / f"{example}.eant")[0])
        dot = draw.drawing(genome, view, weights=weights)
        draw.save(dot, HERE / f"{name}.svg")
        print(f"{HERE / f'{name}.svg'}: {view} of {example}")
        if args.png is not None:
            args.png.mkdir(parents=True, exist_ok=True)
            draw.save(dot, args.png / f"{name}.png")


if __name__ == "__main__":
    main()
