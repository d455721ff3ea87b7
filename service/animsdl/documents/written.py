"""Lists of models held as their JSON text, for the lists of a document that grow with the file.

A hierarchy node, a vertex or a CV is a few bytes of SDL; as a pydantic object it costs hundreds
(a ``__dict__``, a fields set, a list per list field), so a 2 MB file of empty blocks once took a
gigabyte as a document model. These lists are written once, straight from the core's objects, as
compact JSON text (``text``); ``Written`` keeps that text and makes a model only for an item that
is asked for, by reading its text back, so the JSON is the one mapping from the core to the
contract and a model read back from JSON is the same as one built from a file.

Serialized by pydantic alone, a ``Written`` list is read back into models first (slow, correct);
``encode`` instead asks pydantic for the rest of the document with a ``Splice`` in the context:
each list is written as a token there, and its text goes in place of the token.
"""

from __future__ import annotations

import json
import re
import secrets
from array import array
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any, Generic, TypeVar, overload

from pydantic import BaseModel, GetCoreSchemaHandler, SerializationInfo, TypeAdapter
from pydantic_core import core_schema

__all__ = ["AS_WRITTEN", "SPLICE", "Splice", "Streamed", "Written"]

M = TypeVar("M", bound=BaseModel)

#: Items joined into one string at a time: few strings to keep, little to copy at once.
_BATCH = 4096
#: A streamed batch ends sooner when it is this long (a node 900 levels deep is 5 kB of JSON).
_BATCH_CHARACTERS = 1 << 20

#: The key of the serialization context under which ``encode`` passes its ``Splice``.
SPLICE = "animsdl.splice"


class Written(Sequence[M], Generic[M]):
    """A read-only sequence of ``item`` models whose JSON texts are given in order; ``item`` is
    a model class or, for a list of a union of models (the actions), its ``TypeAdapter``."""

    __slots__ = ("_bounds", "_item", "_length", "_pieces", "_read")

    def __init__(self, item: type[M] | TypeAdapter[M], texts: Iterable[str]) -> None:
        self._item = item
        self._read: Callable[[str], M] = (
            item.validate_json if isinstance(item, TypeAdapter) else item.model_validate_json
        )
        self._pieces: list[str] = []
        #: Per piece, where each item starts, and one past the end of the piece (plus its comma).
        self._bounds: list[array[int]] = []
        batch: list[str] = []
        for text in texts:
            batch.append(text)
            if len(batch) == _BATCH:
                self._add(batch)
                batch = []
        if batch:
            self._add(batch)
        self._length = sum(len(b) - 1 for b in self._bounds)

    def _add(self, batch: list[str]) -> None:
        bounds = array("q", [0])
        for text in batch:
            bounds.append(bounds[-1] + len(text) + 1)
        self._pieces.append(",".join(batch))
        self._bounds.append(bounds)

    def __len__(self) -> int:
        return self._length

    def text(self, index: int) -> str:
        """The JSON text of one item."""
        if not -self._length <= index < self._length:
            raise IndexError("index out of range")
        piece, at = divmod(index % self._length, _BATCH)
        bounds = self._bounds[piece]
        return self._pieces[piece][bounds[at] : bounds[at + 1] - 1]

    def texts(self) -> Iterator[str]:
        for piece, bounds in zip(self._pieces, self._bounds, strict=True):
            for at in range(len(bounds) - 1):
                yield piece[bounds[at] : bounds[at + 1] - 1]

    def chunks(self) -> Iterator[str]:
        """The list as a compact JSON array, in the pieces it is kept in (not copied)."""
        yield "["
        for number, piece in enumerate(self._pieces):
            if number:
                yield ","
            yield piece
        yield "]"

    @overload
    def __getitem__(self, index: int) -> M: ...

    @overload
    def __getitem__(self, index: slice) -> list[M]: ...

    def __getitem__(self, index: int | slice) -> M | list[M]:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self._length))]
        return self._read(self.text(index))

    def __iter__(self) -> Iterator[M]:
        return map(self._read, self.texts())

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Written):
            return self._item is other._item and "".join(self.chunks()) == "".join(other.chunks())
        if isinstance(other, Sequence) and not isinstance(other, str | bytes):
            return list(self) == list(other)
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        name = getattr(self._item, "__name__", type(self._item).__name__)
        return f"Written({name}, {self._length} items)"


class Streamed(Written[M]):
    """A ``Written`` list whose texts are made when they are written, a batch at a time.

    For the hierarchy: its nodes' JSON is many times the file (ids, parents and children
    spelled out for every placeholder ``{}``), so a parse holds the core's columns and one
    batch of text, never the whole list. ``texts`` makes them all again on each call, ``one``
    makes item ``index`` alone; ``batches``, when given, makes the texts already joined by commas
    (called with the most items and about the most characters of one batch), for ``chunks``.
    """

    __slots__ = ("_batches", "_make", "_one")

    def __init__(
        self,
        item: type[M] | TypeAdapter[M],
        length: int,
        texts: Callable[[], Iterator[str]],
        one: Callable[[int], str],
        batches: Callable[[int, int], Iterator[str]] | None = None,
    ) -> None:
        super().__init__(item, ())
        self._length = length
        self._make = texts
        self._one = one
        self._batches = batches

    def text(self, index: int) -> str:
        if not -self._length <= index < self._length:
            raise IndexError("index out of range")
        return self._one(index % self._length)

    def texts(self) -> Iterator[str]:
        return self._make()

    def chunks(self) -> Iterator[str]:
        yield "["
        if self._batches is not None:
            for number, joined in enumerate(self._batches(_BATCH, _BATCH_CHARACTERS)):
                if number:
                    yield ","
                yield joined
            yield "]"
            return
        batch: list[str] = []
        size = 0
        first = True
        for text in self._make():
            batch.append(text)
            size += len(text)
            if len(batch) == _BATCH or size >= _BATCH_CHARACTERS:
                yield ("" if first else ",") + ",".join(batch)
                batch, size, first = [], 0, False
        if batch:
            yield ("" if first else ",") + ",".join(batch)
        yield "]"


class Splice:
    """Tokens for the ``Written`` lists of one serialization, and the text that replaces them.

    A token carries a random nonce, so no string of a document can be mistaken for one."""

    __slots__ = ("_lists", "_prefix")

    def __init__(self) -> None:
        self._lists: list[Written[Any]] = []
        self._prefix = ""

    def token(self, written: Written[Any]) -> str:
        if not self._prefix:
            self._prefix = f"animsdl-written-{secrets.token_hex(12)}-"
        self._lists.append(written)
        return f"{self._prefix}{len(self._lists) - 1}"

    def expand(self, text: str, indent: int | None) -> Iterator[str]:
        """``text`` (pydantic's JSON with tokens) with each token's list in its place."""
        if not self._lists:
            yield text
            return
        position = 0
        for match in re.finditer(f'"{re.escape(self._prefix)}([0-9]+)"', text):
            yield text[position : match.start()]
            written = self._lists[int(match.group(1))]
            if indent is None:
                yield from written.chunks()
            else:
                line = text.rfind("\n", 0, match.start()) + 1
                level = len(text[line:]) - len(text[line:].lstrip(" "))
                yield from _indented(written, indent, level)
            position = match.end()
        yield text[position:]


def _indented(written: Written[Any], indent: int, level: int) -> Iterator[str]:
    """The list laid out as pydantic lays out ``indent``ed JSON, for a key indented by ``level``."""
    if not len(written):
        yield "[]"
        return
    inner = "\n" + " " * (level + indent)
    yield "["
    for number, text in enumerate(written.texts()):
        item = json.dumps(json.loads(text), indent=indent, ensure_ascii=False)
        yield ("," if number else "") + inner + item.replace("\n", inner)
    yield "\n" + " " * level + "]"


def _serialize(value: Sequence[BaseModel], info: SerializationInfo) -> object:
    splice = info.context.get(SPLICE) if isinstance(info.context, dict) else None
    if isinstance(value, Written) and isinstance(splice, Splice):
        return splice.token(value)
    return list(value)


class _AsWritten:
    """A list field that may hold a ``Written`` list: its schema is the plain list's."""

    def __get_pydantic_core_schema__(
        self, source: Any, handler: GetCoreSchemaHandler
    ) -> core_schema.CoreSchema:
        listed = handler(source)
        return core_schema.json_or_python_schema(
            json_schema=listed,
            python_schema=core_schema.union_schema([core_schema.is_instance_schema(Written), listed]),
            serialization=core_schema.plain_serializer_function_ser_schema(_serialize, info_arg=True),
        )


#: ``Annotated[Sequence[SomeModel], AS_WRITTEN]``: a list field that ``build`` fills with text.
AS_WRITTEN = _AsWritten()
