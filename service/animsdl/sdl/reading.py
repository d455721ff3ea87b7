"""Reading a file: bytes to text, text to document, document to diagnostics.

``read`` is the core's one entry point for a file; it never raises for any content. Binary or
undecodable input stops at SDL001 with no document; everything else is parsed and checked in
full, however broken it is.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from .checks.actions import check_actions
from .checks.scene import check_scene
from .diagnostics import DEFAULT_MAX_DIAGNOSTICS, Diagnostic, DiagnosticSink, SourceMap
from .model import Declaration, Document
from .syntax.lexer import EOF, scan
from .syntax.parser import DEFAULT_MAX_DEPTH, parse
from .syntax.spans import ItemSpans

__all__ = ["Limits", "Result", "decode", "read"]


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

    declarations: Mapping[str, Declaration] | None = None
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
    source: SourceMap = field(init=False)

    def __post_init__(self) -> None:
        self.source = SourceMap(self.text)

    @property
    def valid(self) -> bool:
        return not any(d.is_error for d in self.diagnostics)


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
) -> Result:
    """Decode, parse and check one file.

    ``includes`` tells what each ``#include`` target resolved to (``batch`` works it out for a
    set of files); a target it does not name is reported unresolved (SDL106).
    """
    sink = DiagnosticSink(limit=limits.max_diagnostics)
    if isinstance(data, bytes):
        text, ok = decode(data, sink)
        if not ok:
            return Result(path, text, None, sink.finish(len(text)))
    else:
        text = data
    if not text.strip(" \t\n\r\f\v\ufeff"):
        sink.add("SDL002", 0, len(text), variant="blank" if text else "default")
        return Result(path, text, None, sink.finish(len(text)))
    first = scan(text, 1 if text.startswith("\ufeff") else 0)
    if first.kind == EOF and first.problem is None:
        sink.add("SDL002", 0, len(text), variant="comments")
        return Result(path, text, None, sink.finish(len(text)))
    includes = includes or {}
    included: dict[str, Declaration] = {}
    for outcome in includes.values():
        for name, declaration in (outcome.declarations or {}).items():
            included.setdefault(name, declaration)
    document = parse(text, sink, max_depth=limits.max_depth, fast_paths=limits.fast_paths, included=included)
    _report_includes(document, sink, includes)
    check_actions(document, sink, ItemSpans(text))
    check_scene(document, sink)
    return Result(path, text, document, sink.finish(len(text)))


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
