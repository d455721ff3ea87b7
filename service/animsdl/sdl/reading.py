"""Reading a file: bytes to text, text to document, document to diagnostics.

``read`` is the core's one entry point for a file; it never raises for any content. Binary or
undecodable input stops at SDL001 with no document; everything else is parsed and checked in
full, however broken it is. Text given as a ``str`` is read as the UTF-8 bytes it stands for, so
a NUL or a lone surrogate (an undecodable byte kept by Python's ``surrogateescape``) is SDL001
as it would be in a file.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field

from .catalogue import Severity
from .checks.actions import check_actions
from .checks.scene import check_scene
from .diagnostics import DEFAULT_MAX_DIAGNOSTICS, Diagnostic, DiagnosticSink, SourceMap
from .escapes import escape_text
from .model import Document
from .scope import Exports, Visible
from .syntax.lexer import EOF, scan, scan_directives
from .syntax.parser import DEFAULT_MAX_DEPTH, parse
from .syntax.spans import ItemSpans

__all__ = ["Limits", "Result", "decode", "include_targets", "label_problem", "read"]

#: What a ``str`` holds that text from a file cannot: a NUL, or a surrogate (never valid alone).
_NOT_TEXT = re.compile("[\x00\ud800-\udfff]")
_SURROGATE = re.compile("[\ud800-\udfff]")
_NOT_BLANK = re.compile("[^ \t\n\r\f\v\ufeff]")


@dataclass(frozen=True, slots=True)
class Limits:
    max_depth: int = DEFAULT_MAX_DEPTH
    max_diagnostics: int = DEFAULT_MAX_DIAGNOSTICS
    #: Read plainly written lists and curve heads with regular expressions. Off, everything goes
    #: through the precise parser: the results are the same, which the tests check.
    fast_paths: bool = True


#: The limits a read uses unless told otherwise.
DEFAULT_LIMITS = Limits()


@dataclass(frozen=True, slots=True)
class Include:
    """What one ``#include`` target resolved to: the declarations it brings, or why none."""

    declarations: Exports | None = None
    #: ``"missing"``, ``"unsafe"`` or ``"cycle"`` when nothing is brought in.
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

    def counts(self) -> dict[Severity, int]:
        """Every diagnostic of the file by severity, those past the listing limit included."""
        counts = {severity: self.unlisted.get(severity, 0) for severity in Severity}
        for diagnostic in self.diagnostics:
            counts[diagnostic.severity] += 1
        return counts


def decode(data: bytes, sink: DiagnosticSink) -> tuple[str, bool]:
    """``(text, ok)``: the UTF-8 text, or its decodable prefix after reporting SDL001."""
    nul = data.find(b"\0")
    limit = nul if nul >= 0 else len(data)
    try:
        text = data[:limit].decode("utf-8")
    except UnicodeDecodeError as error:
        prefix = data[: error.start].decode("utf-8")
        offset = len(prefix)
        sink.add("SDL001", offset, offset + 1, byte=data[error.start], offset=error.start)
        return prefix, False
    if nul >= 0:
        sink.add("SDL001", len(text), len(text) + 1, variant="nul", offset=nul)
        return text, False
    return text, True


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
        sink.add("SDL108", 0, 0, path=path, reason=reason)
    if isinstance(data, str) and _NOT_TEXT.search(data):
        data = _as_bytes(data)
    if isinstance(data, bytes):
        text, ok = decode(data, sink)
        if not ok:
            return _result(path, text, None, sink)
    else:
        text = data
    if _NOT_BLANK.search(text) is None:
        sink.add("SDL002", 0, len(text), variant="blank" if text else "default")
        return _result(path, text, None, sink)
    first = scan(text, 1 if text.startswith("\ufeff") else 0)
    if first.kind == EOF and first.problem is None:
        sink.add("SDL002", 0, len(text), variant="comments")
        return _result(path, text, None, sink)
    includes = includes or {}
    exports = [outcome.declarations for outcome in includes.values() if outcome.declarations]
    included = Visible(exports) if exports else {}
    source = SourceMap(text)
    document = parse(
        text, sink, max_depth=limits.max_depth, fast_paths=limits.fast_paths, included=included, source=source
    )
    _report_includes(document, sink, includes)
    check_actions(document, sink, ItemSpans(text), source)
    check_scene(document, sink)
    return _result(path, text, document, sink, source)


def include_targets(data: bytes) -> list[str]:
    """The targets of a file's ``#include`` lines, found without reading the file: exactly those
    ``read`` would find (none when it is not text)."""
    text, ok = decode(data, DiagnosticSink(limit=0))
    if not ok:
        return []
    return [d.target for d in scan_directives(text) if d.name == "include" and d.target is not None]


def label_problem(path: str) -> str | None:
    """Why a path cannot be a relative label inside a batch (SDL108), or None."""
    if path.startswith(("/", "\\")) or (len(path) > 1 and path[1] == ":"):
        return "is absolute"
    if ".." in path.replace("\\", "/").split("/"):
        return "climbs out with '..'"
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
            sink.add("SDL106", *span, variant="unsafe", target=directive.target, reason=outcome.detail)
        elif outcome.problem == "cycle":
            sink.add("SDL107", *span, target=directive.target, chain=outcome.detail)
