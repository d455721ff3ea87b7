"""Renderers of the validation report: one function per output format.

Every format renders the same ``ValidationReport``; the command line (``--format``) and the API
(``format=``) pick from ``REPORT_FORMATS``, so a new format is one module and one entry here. A
renderer also gets a ``RenderContext``: what the report alone does not say (where rule pages are
published, for links).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..documents import ValidationReport, to_json
from .github import render_github
from .junit import render_junit
from .sarif import render_sarif
from .text import render_text

__all__ = ["MEDIA_TYPES", "REPORT_FORMATS", "RenderContext", "ReportRenderer"]


@dataclass(frozen=True, slots=True)
class RenderContext:
    #: Base of rule pages, ``{public_url}/rules/{code}`` (``ANIMSDL_PUBLIC_URL``).
    public_url: str = "http://127.0.0.1:8000"


ReportRenderer = Callable[[ValidationReport, RenderContext], str]


def _render_json(report: ValidationReport, context: RenderContext) -> str:
    return to_json(report)


def _render_text(report: ValidationReport, context: RenderContext) -> str:
    return render_text(report)


REPORT_FORMATS: dict[str, ReportRenderer] = {
    "text": _render_text,
    "json": _render_json,
    "sarif": render_sarif,
    "junit": render_junit,
    "github": render_github,
}

#: The media type each format is served with over HTTP.
MEDIA_TYPES: dict[str, str] = {
    "text": "text/plain; charset=utf-8",
    "json": "application/json",
    "sarif": "application/sarif+json",
    "junit": "application/xml",
    "github": "text/plain; charset=utf-8",
}
