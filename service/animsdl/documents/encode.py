"""Documents as JSON text.

Nothing in a document nests more than a few levels (the hierarchy is one flat list, warp chains
are flattened), so pydantic's serializer writes every document, however deep the file; what it
is given instead of the long lists (``written``) is their text, spliced in here.
"""

from __future__ import annotations

from collections.abc import Iterator

from pydantic import BaseModel

from .written import SPLICE, Splice

__all__ = ["json_chunks", "to_json"]


def json_chunks(model: BaseModel, *, indent: int | None = None) -> Iterator[str]:
    """The model as JSON text in pieces, for a writer that need not hold it all at once."""
    splice = Splice()
    text = model.model_dump_json(by_alias=True, indent=indent, context={SPLICE: splice})
    return splice.expand(text, indent)


def to_json(model: BaseModel, *, indent: int | None = None) -> str:
    """The model as JSON (``indent`` spaces per level, or compact)."""
    return "".join(json_chunks(model, indent=indent))
