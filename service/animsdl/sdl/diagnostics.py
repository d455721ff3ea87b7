"""Diagnostics: what the core says about a document, and where.

A diagnostic is recorded with 0-based character offsets only; line and column are computed when it
is reported (``SourceMap``), as tomli does, so the hot path never counts lines. Codes, default
severities and message templates come from ``catalogue``: this module only assembles them.
"""

from __future__ import annotations

import array
import functools
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .catalogue import RULES, Severity
from .escapes import escape_text

__all__ = [
    "DEFAULT_MAX_DIAGNOSTICS",
    "DEFAULT_MAX_REPORT_DIAGNOSTICS",
    "Diagnostic",
    "DiagnosticSink",
    "Hint",
    "Position",
    "Related",
    "Severity",
    "SourceMap",
    "not_listed",
]

#: A file may hold millions of independent mistakes; past this many the rest are counted, not kept.
#: A listed one costs about 75 µs in all (made, modelled, a SARIF result with its excerpt) where a
#: counted one costs next to nothing: at 10,000 a 20 KB file of errors took a second to report
#: (14 MB of SARIF). javac lists 100 by default; a thousand, then the count, is what anyone reads.
DEFAULT_MAX_DIAGNOSTICS = 1_000
#: Diagnostics listed in one report over all its files (the rest counted, file by file, in the
#: order the files were given): GitHub code scanning shows the top 5,000 results of a SARIF run
#: (and refuses runs past 25,000); fifty files of 20 KB with ten thousand errors each took 70 s
#: and 1.2 GB to report when all were listed, 3 s with 25,000 listed.
DEFAULT_MAX_REPORT_DIAGNOSTICS = 5_000


@dataclass(frozen=True, slots=True)
class Position:
    """1-based line, 1-based column in code points, 0-based character offset."""

    line: int
    column: int
    offset: int


@dataclass(frozen=True, slots=True)
class Related:
    """Another place a diagnostic refers to, such as the first declaration of a duplicate."""

    message: str
    start: int
    end: int


@dataclass(frozen=True, slots=True)
class Diagnostic:
    code: str
    severity: Severity
    message: str
    start: int
    end: int
    hint: str | None = None
    related: tuple[Related, ...] = ()
    where: str | None = None
    #: The catalogue template the message was made from, and its fields as the message shows
    #: them (``Rule.render``): SARIF writes the message as ``id`` and ``arguments`` too.
    variant: str = "default"
    arguments: tuple[str, ...] = ()

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR


class SourceMap:
    """Turns character offsets into positions; line starts are indexed on first use.

    The index is an array of 8 bytes a line (a list of Python integers would take 36), found a
    million characters at a time with numpy: a file of a million short lines each with a
    problem needs every line's start.
    """

    __slots__ = ("_starts", "_text")

    def __init__(self, text: str) -> None:
        self._text = text
        self._starts: npt.NDArray[np.int64] | None = None

    @property
    def text(self) -> str:
        return self._text

    def position(self, offset: int) -> Position:
        starts = self._line_index()
        offset = max(0, min(offset, len(self._text)))
        line = int(np.searchsorted(starts, offset, side="right")) - 1
        # An offset between the '\r' and '\n' of a CRLF pair still belongs to the earlier line.
        return Position(line + 1, offset - int(starts[line]) + 1, offset)

    def positions(
        self, offsets: npt.NDArray[np.int64]
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """The 1-based lines and columns of many ``offsets`` at once (as ``position`` gives each):
        a document that writes a position per declaration asks for millions."""
        starts = self._line_index()
        offsets = np.clip(offsets, 0, len(self._text))
        lines = np.searchsorted(starts, offsets, side="right") - 1
        return lines + 1, offsets - starts[lines] + 1

    @property
    def line_count(self) -> int:
        return len(self._line_index())

    def line_span(self, line: int) -> tuple[int, int]:
        """Where 1-based ``line`` starts and ends, its line break left out (clamped to the file)."""
        starts = self._line_index()
        index = max(0, min(line, len(starts)) - 1)
        start = int(starts[index])
        if index + 1 == len(starts):
            return start, len(self._text)
        end = int(starts[index + 1])
        if self._text[end - 1] == "\n":
            end -= 1
        if end > start and self._text[end - 1] == "\r":
            end -= 1
        return start, end

    def _line_index(self) -> npt.NDArray[np.int64]:
        if self._starts is None:
            self._starts = _line_starts(self._text)
        return self._starts


def _line_starts(text: str) -> npt.NDArray[np.int64]:
    """Offsets where lines start: 0, and after every LF, CRLF or lone CR."""
    breaks = text.count("\n") + text.count("\r") - text.count("\r\n")
    starts = np.empty(breaks + 1, np.int64)
    starts[0] = 0
    filled = 1
    for base in range(0, len(text), _LINES_CHUNK):
        # One character more than the chunk, to see whether its last CR is followed by LF.
        piece = text[base : base + _LINES_CHUNK + 1].encode("utf-32-le", "surrogatepass")
        codes = np.frombuffer(piece, np.uint32)
        size = min(_LINES_CHUNK, len(text) - base)
        ends = codes[:size] == 13
        if len(codes) > size:
            ends &= codes[1 : size + 1] != 10
        else:
            ends[:-1] &= codes[1:size] != 10
        ends |= codes[:size] == 10
        found = np.flatnonzero(ends)
        starts[filled : filled + len(found)] = found + (base + 1)
        filled += len(found)
    return starts


#: Characters indexed at once for line starts (1 MB of UTF-32 at a time).
_LINES_CHUNK = 1 << 18


_CODES = tuple(RULES)
_INDEX = {code: index for index, code in enumerate(_CODES)}

#: A hint, or how to make it: a did-you-mean is only worked out for a diagnostic that is listed.
Hint = str | Callable[[], str | None] | None


#: A new sink's counts past the limit (copied: an enumeration walked a sink was a tenth of a
#: small file's reading setup).
_NONE_UNLISTED: dict[Severity, int] = dict.fromkeys(Severity, 0)


@dataclass(slots=True)
class DiagnosticSink:
    """Collects diagnostics for one document, keeping at most ``limit`` of them.

    Messages are built from the catalogue's template for the code with ``fields``; a caller never
    writes message text itself, so one code always reads the same way.
    """

    limit: int = DEFAULT_MAX_DIAGNOSTICS
    items: list[Diagnostic] = field(default_factory=list)
    dropped: int = 0
    #: The diagnostics past the limit, by severity: a file's summary counts them too.
    unlisted: dict[Severity, int] = field(default_factory=_NONE_UNLISTED.copy)
    #: The code of every error recorded (its index in the catalogue, two bytes), kept even past
    #: the limit: a reader takes a ``mark`` before a construct and asks ``errors_since`` after it
    #: to learn which errors make that construct unusable.
    error_codes: array.array[int] = field(default_factory=functools.partial(array.array, "H"))

    def add(
        self,
        code: str,
        start: int,
        end: int,
        *,
        hint: Hint = None,
        related: Iterable[Related] = (),
        where: str | None = None,
        severity: Severity | None = None,
        variant: str = "default",
        **fields: Any,
    ) -> None:
        if len(self.items) >= self.limit:
            self.count(code, severity)
            return
        rule = RULES[code]
        severity = severity or rule.severity
        if severity is Severity.ERROR:
            self.error_codes.append(_INDEX[code])
        if callable(hint):
            hint = hint()
        message, arguments = rule.render(variant, **fields)
        self.items.append(
            Diagnostic(
                code,
                severity,
                message,
                start,
                max(end, start),
                None if hint is None else escape_text(hint),
                tuple(related),
                where,
                variant,
                arguments,
            )
        )

    def count(self, code: str, severity: Severity | None = None, times: int = 1) -> None:
        """Record ``times`` diagnostics past the limit: only their code (if an error) and severity."""
        severity = severity or RULES[code].severity
        if severity is Severity.ERROR:
            if times == 1:
                self.error_codes.append(_INDEX[code])
            else:
                self.error_codes.extend(array.array("H", [_INDEX[code]]) * times)
        self.dropped += times
        self.unlisted[severity] += times

    @property
    def full(self) -> bool:
        """Whether a further diagnostic would only be counted: costly details need not be made."""
        return len(self.items) >= self.limit

    def note(self, codes: Iterable[str]) -> None:
        """Count ``codes`` as errors of the construct being read, without a diagnostic here.

        For a value that depends on something broken elsewhere (its diagnostic is there) or on a
        name whose diagnostic is emitted once the whole file is known.
        """
        self.error_codes.extend(_INDEX[code] for code in codes)

    def mark(self) -> int:
        """Where the errors recorded so far end, for ``errors_since``."""
        return len(self.error_codes)

    def errors_since(self, mark: int) -> set[str]:
        """Codes of the errors recorded since ``mark``."""
        return {_CODES[index] for index in self.error_codes[mark:]}

    def extend(self, diagnostics: Iterable[Diagnostic]) -> None:
        for diagnostic in diagnostics:
            if diagnostic.is_error:
                self.error_codes.append(_INDEX[diagnostic.code])
            if len(self.items) >= self.limit:
                self.dropped += 1
                self.unlisted[diagnostic.severity] += 1
            else:
                self.items.append(diagnostic)

    def has_error(self, code: str) -> bool:
        """Whether an error ``code`` was recorded, listed or only counted past the limit."""
        return _INDEX[code] in self.error_codes

    def codes(self) -> set[str]:
        return {d.code for d in self.items}

    def finish(self, text_length: int) -> list[Diagnostic]:
        """The diagnostics sorted by position, with a closing SDL209 when some were dropped."""
        result = sorted(self.items, key=_order)
        if self.dropped:
            result.append(not_listed(self.dropped, self.limit, text_length))
        return result

    def __iter__(self) -> Iterator[Diagnostic]:
        return iter(self.items)


def not_listed(count: int, limit: int, text_length: int, variant: str = "default") -> Diagnostic:
    """The closing SDL209 of a file: ``count`` diagnostics not listed past ``limit`` (a file's,
    or with ``variant="report"`` a report's), at the end of the text."""
    rule = RULES["SDL209"]
    message, arguments = rule.render(variant, count=count, limit=limit)
    return Diagnostic(
        "SDL209", rule.severity, message, text_length, text_length, variant=variant, arguments=arguments
    )


def _order(d: Diagnostic) -> tuple[int, int, str]:
    return (d.start, d.end, d.code)
