"""Finding the items of a list again, for diagnostics that point inside one.

The fast path reads lists without remembering where each item is (that would cost memory and time
for every file, to help only the few with problems). When a check needs to point at the 7th vertex
or at its out-tangent, it re-reads just that list here with the lexer.
"""

from __future__ import annotations

from ..offsets import Span, make_span, span_end, span_start
from .lexer import EOF, PUNCT, scan

__all__ = ["ItemSpans"]


class ItemSpans:
    """Item and argument spans of lists in one text, each list scanned at most once."""

    __slots__ = ("_items", "_referred", "_src")

    def __init__(self, src: str) -> None:
        self._src = src
        self._items: dict[int, list[Span]] = {}
        self._referred: dict[tuple[int, int], Span] = {}

    def refer(self, list_span: Span, index: int, written: Span) -> None:
        """Item ``index`` of the list is written at ``written``: a vertex or CV the list names,
        declared on its own (from its keyword to its ``)``), so checks point there."""
        self._referred[span_start(list_span), index] = written

    def item(self, list_span: Span, index: int) -> Span:
        """The ``index``-th top-level item of the list opening at ``span_start(list_span)``."""
        referred = self._referred.get((span_start(list_span), index))
        if referred is not None:
            return referred
        items = self._items.get(span_start(list_span))
        if items is None:
            items = self._items[span_start(list_span)] = _split(
                self._src, span_start(list_span) + 1, span_end(list_span)
            )
        return items[index] if index < len(items) else list_span

    def argument(self, list_span: Span, index: int, argument: int) -> Span:
        """The ``argument``-th top-level argument inside the parentheses of an item."""
        item = self.item(list_span, index)
        opening = self._src.find("(", span_start(item), span_end(item))
        if opening < 0:
            return item
        arguments = _split(self._src, opening + 1, span_end(item))
        return arguments[argument] if argument < len(arguments) else item


def _split(src: str, start: int, end: int) -> list[Span]:
    """Comma-separated spans at depth 0 from ``start`` up to the ``)`` that closes the level."""
    spans: list[Span] = []
    depth = 0
    first: int | None = None
    last = start
    pos = start
    while pos < end:
        token = scan(src, pos)
        if token.kind == EOF or token.start >= end:
            break
        if token.punct_in("([{"):
            depth += 1
        elif token.punct_in(")]}"):
            if depth == 0:
                break
            depth -= 1
        elif token.kind == PUNCT and token.value == "," and depth == 0:
            spans.append(make_span(first if first is not None else token.start, last))
            first = None
            pos = token.end
            continue
        if first is None:
            first = token.start
        last = token.end
        pos = token.end
    if first is not None:
        spans.append(make_span(first, last))
    return spans
