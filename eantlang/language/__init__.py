"""The genome language (layer 2 of ``docs/architecture.md``): :mod:`.parser` (text to
genomes), :mod:`.printer` (genomes to canonical text), :mod:`.codes` (one record per
problem code) and :mod:`.validate` (every problem), :mod:`.fmt` (re-indenting a file),
:mod:`.diagnostics` and :mod:`.hints` (the problems as the command line and the language
server show them), :mod:`.highlight` (the Pygments lexer and the token scanner).
"""
