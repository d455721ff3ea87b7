"""Skipped declarations: the regular-SDL declarations (lights, shaders, ...) an animation file
holds that animsdl keeps as text (language reference §3.6), and the list a document keeps them in.
"""

from __future__ import annotations

import array
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import overload

from .codes import NO_ERRORS
from .offsets import Span, span_end, span_start

__all__ = ["Skipped", "SkippedList"]


@dataclass(slots=True, eq=False)
class Skipped:
    """A regular-SDL declaration kept as text (language reference §3.6): its text is the
    document's from ``span`` (``text_in``), not a copy, since a file of a million light
    declarations would hold every one twice."""

    keyword: str
    name: str | None
    span: Span
    name_span: Span
    errors: frozenset[str] = NO_ERRORS

    kind = "skipped declaration"

    def text_in(self, source: str) -> str:
        """The declaration as written in ``source`` (its document's text), without its ``;``."""
        return source[span_start(self.span) : span_end(self.span)]


class SkippedList(Sequence[Skipped]):
    """A document's skipped declarations, in order, kept as columns: a keyword's number and two
    spans each, the ``Skipped`` made again when asked for.

    A file of ``x;`` lines is a million of them in 3 MB: as objects, 140 bytes each (the object
    and its two spans), 47 times the file; here 18. One with a name or errors is kept as it was
    given, since it is also among the declarations (by identity) and may change there.
    """

    __slots__ = ("_index", "_kept", "_keywords", "_spans", "_words")

    def __init__(self, items: Iterable[Skipped] = ()) -> None:
        self._words: list[str] = []
        self._index: dict[str, int] = {}
        self._keywords = array.array("I")
        #: Each declaration's span and name span, one after the other.
        self._spans = array.array("Q")
        self._kept: dict[int, Skipped] = {}
        for item in items:
            self.append(item)

    def append(self, skipped: Skipped) -> None:
        if skipped.name is not None or skipped.errors:
            self._kept[len(self._keywords)] = skipped
        self.add(skipped.keyword, skipped.span, skipped.name_span)

    def add(self, keyword: str, span: Span, name_span: Span) -> None:
        """Append a skipped declaration without a name or errors from its columns alone (a file of
        ``x;`` lines past the listing limit makes no ``Skipped`` to append)."""
        self._keywords.append(self._number(keyword))
        self._spans.append(span)
        self._spans.append(name_span)

    def _number(self, keyword: str) -> int:
        """A keyword's number in ``_words``, given when it first comes."""
        word = self._index.get(keyword)
        if word is None:
            word = self._index[keyword] = len(self._words)
            self._words.append(keyword)
        return word

    def add_run(self, keywords: list[str], spans: array.array[int]) -> None:
        """``add`` of many: ``spans`` holds each one's span and name span, one after the other."""
        known = self._index.get
        numbers = [known(keyword) for keyword in keywords]
        if None in numbers:  # a keyword new to the list: numbered as it first comes
            numbers = [self._number(keyword) for keyword in keywords]
        self._keywords.extend(numbers)  # type: ignore[arg-type]  # no None is left in it
        self._spans.extend(spans)

    def fields(self, start: int, stop: int) -> tuple[list[str], list[str | None], list[Span]]:
        """The keywords, names and spans of declarations ``start`` to ``stop``, without making
        them (what their JSON needs, a block at a time)."""
        stop = min(stop, len(self))
        words = self._words
        keywords = [words[k] for k in self._keywords[start:stop]]
        names: list[str | None] = [None] * len(keywords)
        spans: list[Span] = self._spans[2 * start : 2 * stop : 2].tolist()  # type: ignore[assignment]
        kept = self._kept
        if kept:
            for offset in range(len(keywords)):
                item = kept.get(start + offset)
                if item is not None:
                    keywords[offset], names[offset], spans[offset] = item.keyword, item.name, item.span
        return keywords, names, spans

    def __len__(self) -> int:
        return len(self._keywords)

    @overload
    def __getitem__(self, index: int) -> Skipped: ...

    @overload
    def __getitem__(self, index: slice) -> list[Skipped]: ...

    def __getitem__(self, index: int | slice) -> Skipped | list[Skipped]:
        if isinstance(index, slice):
            return [self._item(number) for number in range(*index.indices(len(self)))]
        count = len(self)
        if not -count <= index < count:
            raise IndexError("skipped declaration index out of range")
        return self._item(index % count)

    def __iter__(self) -> Iterator[Skipped]:
        return (self._item(number) for number in range(len(self)))

    def __repr__(self) -> str:
        return repr(list(self))

    def _item(self, number: int) -> Skipped:
        kept = self._kept.get(number)
        if kept is not None:
            return kept
        keyword, spans = self._words[self._keywords[number]], self._spans
        return Skipped(keyword, None, spans[2 * number], spans[2 * number + 1])  # type: ignore[arg-type]
