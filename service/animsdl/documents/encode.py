"""Documents as JSON text, however deeply they nest.

Hierarchies and warp chains may nest up to the configured depth (1,000 by default), deeper than
pydantic's serializer goes; ``to_json`` falls back to an iterative encoder for those documents.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from typing import Any

from pydantic import BaseModel
from pydantic_core import PydanticSerializationError

__all__ = ["to_json"]


def to_json(model: BaseModel, *, indent: int | None = None) -> str:
    """The model as JSON; documents nested deeper than pydantic serializes go iteratively
    (and compactly: ``indent`` applies to the usual case only)."""
    try:
        return model.model_dump_json(by_alias=True, indent=indent)
    except (PydanticSerializationError, ValueError, RecursionError):
        return _encode(model)


def _plain(value: Any) -> Any:
    """One level of a model as plain data; nested models are left for the caller to open."""
    if isinstance(value, BaseModel):
        fields = type(value).model_fields
        return {(info.alias or name): getattr(value, name) for name, info in fields.items()}
    return value


def _encode(model: BaseModel) -> str:
    """Compact JSON for arbitrarily deep models, with an explicit stack instead of recursion."""
    out: list[str] = []
    stack: list[Iterator[tuple[str | None, Any]] | str] = []

    def open_value(value: Any) -> None:
        value = _plain(value)
        if isinstance(value, dict):
            out.append("{")
            stack.extend(("}", iter(value.items())))
        elif isinstance(value, list):
            out.append("[")
            stack.extend(("]", iter((None, v) for v in value)))
        elif isinstance(value, float) and not math.isfinite(value):
            out.append("null")
        else:
            out.append(json.dumps(value))

    open_value(model)
    while stack:
        top = stack[-1]
        if isinstance(top, str):
            out.append(stack.pop())  # type: ignore[arg-type]
            continue
        entry = next(top, None)
        if entry is None:
            stack.pop()
            continue
        key, value = entry
        if out[-1] not in ("{", "["):
            out.append(",")
        if key is not None:
            out.append(json.dumps(key) + ":")
        open_value(value)
    return "".join(out)
