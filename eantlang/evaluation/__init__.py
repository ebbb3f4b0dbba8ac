"""Evaluation of linear genomes (the package grows out of :mod:`eantlang.interpreter`).

:mod:`eantlang.evaluation.kernel` is the compiled kernel (numba); it is imported only when
the compiled backend is used.
"""
