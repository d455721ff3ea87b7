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


def context(source: SourceMap, start: int, end: int, lines: tuple[int, int] | None = None) -> Excerpt | None:
    """The lines around ``start``–``end``: from ``CONTEXT_LINES`` lines before the first to as
    many after the last, at most ``CONTEXT_MAX`` characters; None when no such stretch is
    larger than the range and holds it. ``lines``, the range's first and last lines when the
    caller knows them, spares looking them up."""
    end = max(end, start)
    first, last = lines or (source.position(start).line, source.position(end).line)
    low_line = max(1, first - CONTEXT_LINES)
    high_line = min(source.line_count, last + CONTEXT_LINES)
    low = source.line_span(low_line)[0]
    high_start, high = source.line_span(high_line)
    if high < end:
        high_line, high_start, high = last, source.line_span(last)[0], end
    if high - low > CONTEXT_MAX:
        low = max(low, start - CONTEXT_MAX // 4)
        high = min(high, low + CONTEXT_MAX)
        lower, upper = source.position(low), source.position(high)
    else:
        lower, upper = Position(low_line, 1, low), Position(high_line, high - high_start + 1, high)
    if high < end or (low, high) == (start, end):
        return None
    return Excerpt(lower, upper, escape_excerpt(source.text[low:high]))
