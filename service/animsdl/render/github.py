"""GitHub Actions workflow commands: each diagnostic becomes an annotation on the pull request.

Contract: one ``::error``/``::warning``/``::notice`` line per diagnostic (by its own severity,
info → notice), carrying the file, the range and the code as title; the hint follows the message
in parentheses. Values are escaped the way GitHub's toolkit escapes them (``%``, CR and LF in the
message; additionally ``:`` and ``,`` in properties), so nothing in a path or message can end the
command early or inject another. Any other control or invisible character is written as an
escape first (``\\x00``, ``\\u0085``: the one escaping messages use too), since a runner reads a
NUL or a NEXT LINE no better than a terminal. The path is otherwise written as the report has
it: the runner itself turns an absolute path inside the workspace into a repository path. A clean
report is empty.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from ..documents import DiagnosticModel, ValidationReport
from ..sdl.escapes import escape_text

if TYPE_CHECKING:
    from . import RenderContext

__all__ = ["render_github"]

_COMMANDS = {"error": "error", "warning": "warning", "info": "notice"}
_DATA_ESCAPES = str.maketrans({"%": "%25", "\r": "%0D", "\n": "%0A"})
_PROPERTY_ESCAPES = str.maketrans({"%": "%25", "\r": "%0D", "\n": "%0A", ":": "%3A", ",": "%2C"})
_LINE = re.compile(r"[^\r\n]+")


def _escape(text: str, escapes: dict[int, str]) -> str:
    """The toolkit's escapes, after every invisible character but CR and LF is made visible."""
    return _LINE.sub(lambda m: escape_text(m.group()), text).translate(escapes)


def _command(file: str, d: DiagnosticModel) -> str:
    """One diagnostic's line; ``file`` its file's ``file=`` property, escaped."""
    start, end = d.range.start, d.range.end
    title = _escape(d.code, _PROPERTY_ESCAPES)
    message = f"{d.message} ({d.hint})" if d.hint else d.message
    return (
        f"::{_COMMANDS[d.severity]} {file},line={start.line},col={start.column},"
        f"endLine={end.line},endColumn={end.column},title={title}::{_escape(message, _DATA_ESCAPES)}\n"
    )


def render_github(report: ValidationReport, context: RenderContext) -> str:
    """The report as workflow commands, one line each; the empty string when there is nothing."""
    lines: list[str] = []
    for file in report.files:
        prefix = "file=" + _escape(file.path, _PROPERTY_ESCAPES)
        lines.extend(_command(prefix, d) for d in file.diagnostics)
    return "".join(lines)
