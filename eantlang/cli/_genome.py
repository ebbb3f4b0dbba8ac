"""The genome a run of ``eant evolve`` starts from: ``--from FILE [--genome NAME]`` or the
run file's ``initial``, its inputs matched to the task's by name."""

from __future__ import annotations

from ..errors import EantError
from ._common import USAGE, CliError, read_genome

__all__ = ["initial_genome"]


def initial_genome(spec, task):
    """The genome to start from (``--from FILE [--genome NAME]`` or the run file's
    ``initial``), its inputs put in the task's order by name; None when there is none."""
    from ..language.parser import loads, select

    if spec.from_file is not None:
        genome = read_genome(spec.from_file, spec.genome)
        where = spec.from_file
    elif spec.initial is not None:
        where = "the run file's initial genome"
        try:
            genome = select(loads(spec.initial, file="initial"), spec.genome)
        except EantError as exc:
            first = str(exc).split("\n")[0]
            raise CliError(f"eant evolve: error: {where}: {first}") from None
    else:
        if spec.genome is not None:
            raise CliError(
                "eant evolve: error: --genome picks a block of --from's file; give --from"
            )
        return None
    unknown = [n for n in genome.inputs if n not in task.inputs]
    missing = [n for n in task.inputs if n not in genome.inputs]
    if unknown or missing:
        parts = []
        if unknown:
            parts.append(f"unknown input(s) {' '.join(unknown)}")
        if missing:
            parts.append(f"missing input(s) {' '.join(missing)}")
        raise CliError(
            f"eant evolve: error: {where}: the genome's inputs do not match task {task.name}'s: "
            f"{' and '.join(parts)}; the task's inputs are {' '.join(task.inputs)} (declare "
            "them all in the `inputs` header, in any order: a genome need not read every one)",
            USAGE,
        )
    if len(genome.structure.outputs) != task.outputs:
        raise CliError(
            f"eant evolve: error: {where}: the genome has {len(genome.structure.outputs)} "
            f"output(s) but task {task.name} takes {task.outputs}",
            USAGE,
        )
    return genome.replace(inputs=tuple(task.inputs))
