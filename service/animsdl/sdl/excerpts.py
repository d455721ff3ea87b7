"""Excerpts of a file around a diagnostic: the text a viewer shows without the checkout.

Contract: ``snippet`` is the text of a range, ``context`` the lines around it (``CONTEXT_LINES``
before and after, whole lines, the last line break left out), both escaped with
``escape_excerpt`` (control characters as escapes, tabs and line breaks as written). Both are
bounded whatever the file: a snippet holds at most ``SNIPPET_MAX`` characters of its range (a
longer range is cut at that length), a context at most ``CONTEXT_MAX`` (a longer one, such as a
line of a 16 MiB one-line file, is the window that starts ``CONTEXT_MAX // 4`` characters before
the range, within its lines). A context always holds its range and more (SARIF requires a proper
superset): there is none for a range that is the whole file or longer than ``CONTEXT_MAX``.
Offsets are characters of the text, as in every diagnostic.
"""

from __future__ import annotations

from dataclasses import dataclass

from .diagnostics import Position, SourceMap
from .escapes import escape_excerpt

__all__ = ["CONTEXT_LINES", "CONTEXT_MAX", "SNIPPET_MAX", "Excerpt", "context", "snippet"]

#: Characters of a range a snippet holds at most.
SNIPPET_MAX = 1024
#: Characters a context holds at most.
CONTEXT_MAX = 4096
#: Lines shown before and after the lines of the range.
CONTEXT_LINES = 2


@dataclass(frozen=True, slots=True)
class Excerpt:
    """A stretch of the file: where it starts and ends, and its text (escaped)."""

    start: Position
    end: Position
    text: str


def snippet(source: SourceMap, start: int, end: int) -> str:
    """The text from ``start`` to ``end`` (at most ``SNIPPET_MAX`` characters of it), escaped."""
    start = max(0, start)
    return escape_excerpt(source.text[start : min(max(end, start), start + SNIPPET_MAX)])


def context(source: SourceMap, start: int, end: int) -> Excerpt | None:
    """The lines around ``start``–``end``: from ``CONTEXT_LINES`` lines before the first to as
    many after the last, at most ``CONTEXT_MAX`` characters; None when no such stretch is
    larger than the range and holds it."""
    first, last = source.position(start), source.position(max(end, start))
    low = source.line_span(first.line - CONTEXT_LINES)[0]
    high = max(source.line_span(last.line + CONTEXT_LINES)[1], last.offset)
    if high - low > CONTEXT_MAX:
        low = max(low, first.offset - CONTEXT_MAX // 4)
        high = min(high, low + CONTEXT_MAX)
    if high < last.offset or (low, high) == (first.offset, last.offset):
        return None
    return Excerpt(source.position(low), source.position(high), escape_excerpt(source.text[low:high]))
