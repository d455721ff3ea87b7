"""gcc-style text: ``path:line:column: severity: message [CODE]``, then a summary.

One line per diagnostic whatever the path holds: its control and other invisible characters are
written as escapes (``\\x00``, ``\\u0085``), as messages already write what they quote.
"""

from __future__ import annotations

from ..documents import DiagnosticModel, ValidationReport
from ..sdl.escapes import escape_text

__all__ = ["diagnostic_line", "render_text"]


def diagnostic_line(path: str, d: DiagnosticModel) -> str:
    """``path:line:column: severity: message (hint) [CODE]``."""
    start = d.range.start
    hint = f" ({d.hint})" if d.hint else ""
    return escape_text(f"{path}:{start.line}:{start.column}: {d.severity}: {d.message}{hint} [{d.code}]")


def render_text(report: ValidationReport) -> str:
    lines = [diagnostic_line(file.path, d) for file in report.files for d in file.diagnostics]
    invalid = sum(not f.valid for f in report.files)
    totals = [sum(getattr(f.summary, kind) for f in report.files) for kind in ("errors", "warnings", "infos")]
    checked = len(report.files)
    lines.append(
        f"{checked} file{'s' if checked != 1 else ''} checked, {invalid} invalid: "
        f"{totals[0]} error{'s' if totals[0] != 1 else ''}, "
        f"{totals[1]} warning{'s' if totals[1] != 1 else ''}, "
        f"{totals[2]} info{'s' if totals[2] != 1 else ''}"
    )
    return "\n".join(lines) + "\n"
