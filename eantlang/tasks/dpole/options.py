"""The double pole's tasks in the registry (:mod:`eantlang.tasks.registry`): ``dpole``
(with velocities) and ``dpole-nv`` (without), their one option the evaluation backend.

A module of its own, light, so that reading the schema compiles no physics: the task
(:mod:`.task`) is imported when one is made."""

from __future__ import annotations

from typing import Any

from ..options import BACKEND, Option, TaskKind

__all__ = ["KIND", "KIND_NV", "SCHEMA"]

#: The schema of the double pole's options.
SCHEMA: tuple[Option, ...] = (
    BACKEND,
)


def _make(name: str, options: dict[str, Any], allow_imports: bool):
    from .task import DoublePoleTask

    return DoublePoleTask(velocities=name == "dpole", **options)


KIND = TaskKind("dpole", SCHEMA, _make)
KIND_NV = TaskKind("dpole-nv", SCHEMA, _make)
