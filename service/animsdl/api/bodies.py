"""Response bodies written in pieces: an answer that grows with the file is never held whole."""

from __future__ import annotations

from collections.abc import Iterator

from .. import operations
from ..documents import ValidationReport
from ..operations import Deadline
from ..render import RenderContext

__all__ = ["batched", "report_body"]

#: A SARIF log of more results than this is streamed, not sent as one body (1.5 KB a result).
_WHOLE_BODY_RESULTS = 1_000


def batched(chunks: Iterator[str], size: int = 1 << 20) -> Iterator[str]:
    """The text of ``chunks`` in pieces of about ``size`` characters.

    Each piece of a streamed body crosses to the thread pool and back: big ones, not many.
    """
    pending: list[str] = []
    length = 0
    for chunk in chunks:
        pending.append(chunk)
        length += len(chunk)
        if length >= size:
            yield "".join(pending)
            pending.clear()
            length = 0
    if pending:
        yield "".join(pending)


def report_body(
    report: ValidationReport, format: str, context: RenderContext, deadline: Deadline | None
) -> str | Iterator[str]:
    """The rendered report: one string, or for a SARIF log of many results its pieces, made
    while they are sent (checking ``deadline``), so the log is never held whole. A small report
    stays one body: made in the same trip to the thread pool as the report."""
    results = sum(len(file.diagnostics) for file in report.files)
    if format != "sarif" or results <= _WHOLE_BODY_RESULTS:
        return operations.render_report(report, format, context)
    return batched(operations.until(deadline, operations.render_report_chunks(report, format, context)))
