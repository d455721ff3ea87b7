"""Renderers of the validation report: one function per output format.

Every format renders the same ``ValidationReport``; the command line (``--format``) and the API
(``format=``) pick from ``REPORT_FORMATS``, so a new format is one module and one entry here.
"""

from __future__ import annotations

from collections.abc import Callable

from ..documents import ValidationReport, to_json
from .text import render_text

__all__ = ["MEDIA_TYPES", "REPORT_FORMATS", "ReportRenderer"]

ReportRenderer = Callable[[ValidationReport], str]


def _render_json(report: ValidationReport) -> str:
    return to_json(report)


REPORT_FORMATS: dict[str, ReportRenderer] = {
    "text": render_text,
    "json": _render_json,
}

#: The media type each format is served with over HTTP.
MEDIA_TYPES: dict[str, str] = {
    "text": "text/plain; charset=utf-8",
    "json": "application/json",
}
