"""The JSON documents of a run directory (``settings.json``, ``checkpoint.json``): read
bounded and checked, and their digests.

A document is read as text of at most :data:`~eantlang.limits.MAX_JSON_BYTES`, parsed with
no integer of more than 100 digits, refused when a number in it is NaN or infinite, or when
its format name or version is not the expected one — each a :class:`CheckpointError` of one
line naming the file.  :func:`digest` is the SHA-256 of a document's canonical JSON, which
both files carry.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

from ..errors import EantError
from ..fileio import read_bytes
from ..limits import MAX_JSON_BYTES

__all__ = [
    "FORMAT_VERSION",
    "CheckpointError",
    "digest",
    "loads_json",
    "non_finite",
    "read_document",
    "read_json_text",
    "settings_fields",
]

FORMAT_VERSION = 1


class CheckpointError(EantError, ValueError):
    """A run directory's settings or checkpoint are missing, corrupt or foreign."""


def digest(data: dict[str, Any]) -> str:
    """The SHA-256 of a document's canonical JSON (sorted keys, no spaces), its own
    ``digest`` field left out: what ``settings.json`` and ``checkpoint.json`` carry."""
    body = {k: v for k, v in data.items() if k != "digest"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def settings_fields(settings: dict[str, Any]) -> dict[str, str]:
    """A digest per field of the settings (``config.<name>`` per configuration field), so
    that a checkpoint can name the field of ``settings.json`` changed since it was written."""
    out: dict[str, str] = {}
    for key, value in settings.items():
        if key in ("format", "version", "digest"):
            continue
        if key == "config" and isinstance(value, dict):
            for name, v in value.items():
                out[f"config.{name}"] = digest({"v": v})
        else:
            out[key] = digest({"v": value})
    return out


def _bounded_int(text: str) -> int:
    # More digits than int() converts (4,300) would raise a bare ValueError; no file
    # eantlang writes has an integer of more than 40 digits (an RNG state's 128 bits).
    if len(text.lstrip("-")) > 100:
        raise ValueError(f"an integer of {len(text.lstrip('-')):,} digits")
    return int(text)


def loads_json(text: str) -> Any:
    """JSON as eantlang writes it, with no integer of more than 100 digits (ValueError;
    RecursionError for nesting too deep).  NaN and infinities are read (and refused by
    :func:`non_finite`, naming the field)."""
    return json.loads(text, parse_int=_bounded_int)


def non_finite(data: Any, where: str = "") -> str | None:
    """The dotted name of the first number in ``data`` that is NaN or infinite (``NaN``,
    ``Infinity``, ``1e400`` in a file), or None."""
    if isinstance(data, float) and not math.isfinite(data):
        return where or "(the document)"
    if isinstance(data, dict):
        items = data.items()
    elif isinstance(data, list):
        items = enumerate(data)
    else:
        return None
    for key, value in items:
        found = non_finite(value, f"{where}.{key}" if where else str(key))
        if found:
            return found
    return None


def read_json_text(path: Path) -> str:
    """The text of a run directory's JSON file: a regular file of at most
    :data:`~eantlang.limits.MAX_JSON_BYTES` (OSError, UnicodeDecodeError)."""
    return read_bytes(path, limit=MAX_JSON_BYTES).decode("utf-8")


def read_document(path: Path, fmt: str) -> dict[str, Any]:
    """The document ``path`` of format ``fmt`` and version :data:`FORMAT_VERSION`, checked
    as the module docstring says (:class:`CheckpointError`)."""
    try:
        text = read_json_text(path)
    except FileNotFoundError:
        raise CheckpointError(f"{path}: missing; is this an eantlang run directory?") from None
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise CheckpointError(f"{path}: cannot read: {exc}") from None
    try:
        data = loads_json(text)
    except json.JSONDecodeError as exc:
        raise CheckpointError(f"{path}: corrupt (not JSON: {exc})") from None
    except RecursionError:  # 10^5 nested brackets: no file eantlang writes nests that deep
        raise CheckpointError(f"{path}: corrupt (JSON nested too deeply)") from None
    except ValueError as exc:
        raise CheckpointError(f"{path}: corrupt ({exc})") from None
    bad = non_finite(data)
    if bad is not None:
        raise CheckpointError(f"{path}: corrupt (field {bad!r} is not a finite number)")
    if not isinstance(data, dict) or data.get("format") != fmt:
        raise CheckpointError(f"{path}: not an eantlang {fmt[9:]} file (format is not {fmt!r})")
    if type(data.get("version")) is not int or data.get("version") != FORMAT_VERSION:
        raise CheckpointError(
            f"{path}: format version {data.get('version')!r} is not supported "
            f"(this eantlang reads version {FORMAT_VERSION})"
        )
    return data
