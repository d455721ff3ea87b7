"""Reading a file: bytes to text, text to document, document to diagnostics.

``read`` is the core's one entry point for a file; it never raises for any content. Binary input
stops at SDL001 with no document; text that is not UTF-8 is read as Windows-1252 (SDL003);
everything else is parsed and checked in full, however broken it is. Text given as a ``str``
is read as the UTF-8 bytes it stands for, so a control character or a lone surrogate (an
undecodable byte kept by Python's ``surrogateescape``) reads as it would in a file.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field

from .catalogue import Severity
from .checks.actions import check_actions
from .checks.items import resolve_items
from .checks.scene import check_scene
from .diagnostics import (
    DEFAULT_MAX_DIAGNOSTICS,
    DEFAULT_MAX_REPORT_DIAGNOSTICS,
    Diagnostic,
    DiagnosticSink,
    SourceMap,
    not_listed,
)
from .escapes import escape_text
from .evaluate import kernels
from .model import Document
from .scope import Exports, Visible
from .syntax import bulk
from .syntax.lexer import EOF, scan, scan_directives
from .syntax.parser import DEFAULT_MAX_DEPTH, parse
from .syntax.spans import ItemSpans

__all__ = ["Limits", "Result", "decode", "include_targets", "label_problem", "read", "warm_up"]

#: What a ``str`` holds that UTF-8 text from a file cannot: a binary byte (``_BINARY``), or a
#: surrogate (never valid alone).
_NOT_TEXT = re.compile("[\x00-\x08\x0e-\x1f\x7f\ud800-\udfff]")
_SURROGATE = re.compile("[\ud800-\udfff]")
_NOT_BLANK = re.compile("[^ \t\n\r\f\v\ufeff]")
#: Bytes no text file holds (binary SDL does): C0 controls but tab, line breaks and form feed, DEL.
_BINARY = re.compile(b"[\x00-\x08\x0e-\x1f\x7f]")
#: The same bytes, to delete: a text without any keeps its length (many times quicker than the
#: search, which then only runs on a text that has one, to find the first), looked at a slice of
#: ``_SLICE`` bytes at a time (the copy stays small).
_BINARY_BYTES = bytes([*range(0x00, 0x09), *range(0x0E, 0x20), 0x7F])
_SLICE = 1 << 20
#: Latin-1 characters 0x80-0x9F to Windows-1252's; the five bytes it leaves undefined (0x81,
#: 0x8D, 0x8F, 0x90, 0x9D) stay Latin-1, as the WHATWG encoding standard (browsers) reads them.
_WINDOWS_1252 = str.maketrans(
    {
        chr(b): bytes([b]).decode("cp1252")
        for b in range(0x80, 0xA0)
        if b not in (0x81, 0x8D, 0x8F, 0x90, 0x9D)
    }
)


@dataclass(frozen=True, slots=True)
class Limits:
    max_depth: int = DEFAULT_MAX_DEPTH
    max_diagnostics: int = DEFAULT_MAX_DIAGNOSTICS
    #: Diagnostics listed by a report over all its files (``Result.listing_at_most``); a read
    #: of one file lists at most ``max_diagnostics`` whatever this is.
    max_report_diagnostics: int = DEFAULT_MAX_REPORT_DIAGNOSTICS
    #: Read plainly written lists and curve heads with regular expressions. Off, everything goes
    #: through the precise parser: the results are the same, which the tests check.
    fast_paths: bool = True


#: The limits a read uses unless told otherwise.
DEFAULT_LIMITS = Limits()


@dataclass(frozen=True, slots=True)
class Include:
    """What one ``#include`` target resolved to: the declarations it brings, or why none."""

    declarations: Exports | None = None
    #: ``"missing"``, ``"unsafe"`` or ``"cycle"`` when nothing is brought in; ``detail`` is the
    #: SDL106 variant of an unsafe target (``"absolute"``, ``"climbs"``) or the cycle's chain.
    problem: str | None = None
    detail: str = ""


@dataclass(slots=True, eq=False)
class Result:
    """One file read: its text (the decodable prefix after SDL001), model and diagnostics."""

    path: str
    text: str
    document: Document | None
    diagnostics: list[Diagnostic]
    #: Diagnostics past the listing limit, by severity (the closing SDL209 gives their number).
    unlisted: Mapping[Severity, int] = field(default_factory=dict)
    #: Positions in ``text`` (the parser's own when it made one: one line index per text).
    source: SourceMap = field(init=False)

    def __post_init__(self) -> None:
        self.source = SourceMap(self.text)

    @property
    def valid(self) -> bool:
        return not any(d.is_error for d in self.diagnostics) and not self.unlisted.get(Severity.ERROR)

    def without_document(self) -> Result:
        """This result with no document: all a report needs. A report's models are made after
        the documents are let go, so the two are never held at once (a block-dense file's
        hierarchy is as large as the models of its ten thousand listed diagnostics)."""
        bare = Result(self.path, self.text, None, self.diagnostics, self.unlisted)
        bare.source = self.source
        return bare

    def listing_at_most(self, count: int, report_limit: int) -> Result:
        """This result with at most ``count`` diagnostics listed, the first by position: the rest
        are counted as those past a file's limit are, and the closing SDL209 numbers them all and
        names the report's limit (a report's files share ``report_limit``). The counts, and so
        the summary and whether the file is valid, stay those of the file."""
        listed = [d for d in self.diagnostics if d.code != "SDL209"]
        # Listing none, a file read listing none (``BatchPlan.read``) still says why by the report.
        if len(listed) <= count and (count or not self.unlisted):
            return self
        unlisted = dict(self.unlisted)
        for d in listed[count:]:
            unlisted[d.severity] = unlisted.get(d.severity, 0) + 1
        closing = not_listed(sum(unlisted.values()), report_limit, len(self.text), variant="report")
        trimmed = Result(self.path, self.text, self.document, [*listed[:count], closing], unlisted)
        trimmed.source = self.source
        return trimmed

    def counts(self) -> dict[Severity, int]:
        """Every diagnostic of the file by severity, those past the listing limit included."""
        counts = {severity: self.unlisted.get(severity, 0) for severity in Severity}
        for diagnostic in self.diagnostics:
            counts[diagnostic.severity] += 1
        return counts


def decode(data: bytes, sink: DiagnosticSink) -> tuple[str, bool]:
    """``(text, ok)``: the file's text, or its text up to the first binary byte after SDL001.

    UTF-8 first; text that is not UTF-8 but holds no binary byte was written in an 8-bit code
    page by an older tool and is read as Windows-1252 (SDL003 at the first byte that is not
    UTF-8), one character per byte, so positions are in characters of that text.
    """
    binary = _BINARY.search(data) if _maybe_binary(data) else None
    limit = binary.start() if binary is not None else len(data)
    text, first = _text(data[:limit])
    if binary is not None:
        byte = data[limit]
        variant = "nul" if byte == 0 else "control"
        sink.add("SDL001", len(text), len(text) + 1, variant=variant, byte=f"0x{byte:02X}", offset=limit)
        return text, False
    if first is not None:
        sink.add("SDL003", first, first + 1, byte=f"0x{data[first]:02X}", offset=first)
    return text, True


def _maybe_binary(data: bytes) -> bool:
    for start in range(0, len(data), _SLICE):
        part = data[start : start + _SLICE]
        if len(part.translate(None, _BINARY_BYTES)) != len(part):
            return True
    return False


def _text(data: bytes) -> tuple[str, int | None]:
    """The bytes as UTF-8, else as Windows-1252 with the offset of the first byte not UTF-8."""
    try:
        return data.decode("utf-8"), None
    except UnicodeDecodeError as error:
        return data.decode("latin-1").translate(_WINDOWS_1252), error.start


def read(
    data: bytes | str,
    path: str = "-",
    limits: Limits = DEFAULT_LIMITS,
    includes: Mapping[str, Include] | None = None,
    *,
    labels: bool = True,
) -> Result:
    """Decode, parse and check one file.

    ``includes`` tells what each ``#include`` target resolved to (``batch`` works it out for a
    set of files); a target it does not name is reported unresolved (SDL106). ``labels``: the
    path only names the file (it is never opened), so one that is absolute or climbs out with
    ``..`` cannot mean what it says (SDL108); off for paths that are files on disk.
    """
    path = _SURROGATE.sub(lambda m: escape_text(m.group()), path)
    sink = DiagnosticSink(limit=limits.max_diagnostics)
    reason = label_problem(path) if labels else None
    if reason is not None:
        sink.add("SDL108", 0, 0, variant=reason, path=path)
    if isinstance(data, str) and _NOT_TEXT.search(data):
        data = _as_bytes(data)
    if isinstance(data, bytes):
        text, ok = decode(data, sink)
        if not ok:
            return _result(path, text, None, sink)
    else:
        text = data
    if _NOT_BLANK.search(text) is None:
        sink.add("SDL002", 0, len(text), variant="blank" if text else "default", path=path)
        return _result(path, text, None, sink)
    first = scan(text, 1 if text.startswith("\ufeff") else 0)
    if first.kind == EOF and first.problem is None:
        sink.add("SDL002", 0, len(text), variant="comments", path=path)
        return _result(path, text, None, sink)
    includes = includes or {}
    exports = [outcome.declarations for outcome in includes.values() if outcome.declarations]
    included = Visible(exports) if exports else {}
    source = SourceMap(text)
    document = parse(
        text, sink, max_depth=limits.max_depth, fast_paths=limits.fast_paths, included=included, source=source
    )
    _report_includes(document, sink, includes)
    locator = ItemSpans(text)
    resolve_items(document, sink, locator, source)
    check_actions(document, sink, locator, source)
    check_scene(document, sink)
    return _result(path, text, document, sink, source)


def warm_up(*, evaluation: bool = True) -> bool:
    """Put the compiled loops in use, compiling or loading them now: the bulk lists'
    (``syntax.bulk``) and, unless ``evaluation`` is False, the curves' (``evaluate.kernels``);
    True when they are, False without numba. For a long-running process (the server at start):
    numba's import alone takes about 0.3 s. Reading uses only the bulk lists' loop: a command
    that evaluates nothing (``validate``) spares the curves' load (0.4 s)."""
    lists = bulk.warm_up()
    return (kernels.warm_up() if evaluation else True) and lists


def include_targets(data: bytes) -> list[str]:
    """The targets of a file's ``#include`` lines, found without reading the file: exactly those
    ``read`` would find (none when it is not text)."""
    text, ok = decode(data, DiagnosticSink(limit=0))
    if not ok:
        return []
    return [d.target for d in scan_directives(text) if d.name == "include" and d.target is not None]


def label_problem(path: str) -> str | None:
    """Why a path cannot be a relative label inside a batch, as SDL108's variant (``"default"``:
    it is absolute; ``"climbs"``: it climbs out with ``..``), or None."""
    if path.startswith(("/", "\\")) or (len(path) > 1 and path[1] == ":"):
        return "default"
    if ".." in path.replace("\\", "/").split("/"):
        return "climbs"
    return None


def _result(
    path: str, text: str, document: Document | None, sink: DiagnosticSink, source: SourceMap | None = None
) -> Result:
    unlisted = {severity: n for severity, n in sink.unlisted.items() if n}
    result = Result(path, text, document, sink.finish(len(text)), unlisted)
    if source is not None:
        result.source = source
    return result


def _as_bytes(text: str) -> bytes:
    """The UTF-8 bytes a ``str`` stands for: U+DC80 to U+DCFF are the undecodable bytes 0x80 to
    0xFF that ``surrogateescape`` keeps; any other surrogate becomes its three bytes, which no
    UTF-8 decoder accepts either."""
    parts: list[bytes] = []
    last = 0
    for match in _SURROGATE.finditer(text):
        parts.append(text[last : match.start()].encode("utf-8"))
        code = ord(match.group())
        escaped = 0xDC80 <= code <= 0xDCFF
        parts.append(bytes([code - 0xDC00]) if escaped else match.group().encode("utf-8", "surrogatepass"))
        last = match.end()
    parts.append(text[last:].encode("utf-8"))
    return b"".join(parts)


def _report_includes(document: Document, sink: DiagnosticSink, includes: Mapping[str, Include]) -> None:
    for directive in document.directives:
        if directive.name != "include" or directive.target is None:
            continue
        outcome = includes.get(directive.target)
        span = (directive.start, directive.end)
        if outcome is None or outcome.problem == "missing":
            sink.add("SDL106", *span, target=directive.target)
        elif outcome.problem == "unsafe":
            sink.add("SDL106", *span, variant=outcome.detail, target=directive.target)
        elif outcome.problem == "cycle":
            sink.add("SDL107", *span, target=directive.target, chain=outcome.detail)
