"""The genome a run of ``eant evolve`` starts from: ``--from FILE [--genome NAME]`` or the
run file's ``initial``, its inputs matched to the task's by name."""

from __future__ import annotations

from ..errors import EantError
from ._common import PROBLEMS, CliError, read_genome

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
    # One rule with eant crawl and eant trial: the genome may declare any subset of the
    # task's inputs, in any order; an input the task does not have, or another number of
    # outputs, is a problem of the genome (exit 1).
    unknown = [n for n in genome.inputs if n not in task.inputs]
    if unknown:
        raise CliError(
            f"{where}: error: {task.name}: the genome reads input(s) {', '.join(unknown)}, but "
            f"the {task.name} task's inputs are {', '.join(task.inputs)}",
            PROBLEMS,
        )
    if len(genome.structure.outputs) != task.outputs:
        raise CliError(
            f"{where}: error: {task.name}: the genome has {len(genome.structure.outputs)} "
            f"output(s) but the {task.name} task takes {task.outputs}",
            PROBLEMS,
        )
    return genome.replace(inputs=tuple(task.inputs))
