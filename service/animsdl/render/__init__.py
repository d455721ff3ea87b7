"""Renderers of the validation report: one function per output format.

Every format renders the same ``ValidationReport``; the command line (``--format``) and the API
(``format=``) pick from ``REPORT_FORMATS``, so a new format is one module and one entry here. A
renderer also gets a ``RenderContext``: what the report alone does not say (where rule pages are
published, for links; the folder paths are relative to; the repository and revision checked).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

from ..documents import ValidationReport, json_chunks, to_json
from .github import render_github
from .junit import render_junit
from .sarif import render_sarif, sarif_chunks
from .text import render_text

__all__ = ["MEDIA_TYPES", "REPORT_FORMATS", "Provenance", "RenderContext", "ReportRenderer", "report_chunks"]


@dataclass(frozen=True, slots=True)
class Provenance:
    """The version of the files checked (SARIF ``versionControlProvenance``)."""

    #: An absolute URI of the repository, without credentials.
    repository_uri: str
    revision_id: str | None = None
    branch: str | None = None


@dataclass(frozen=True, slots=True)
class RenderContext:
    #: Base of rule pages, ``{public_url}/rules/{code}`` (``ANIMSDL_PUBLIC_URL``); without it
    #: no link to a rule page is written.
    public_url: str | None = None
    #: The absolute folder paths are relative to (SARIF ``%SRCROOT%``): a checkout's top or the
    #: current directory on the command line; None where paths are labels (HTTP, the webhook).
    source_root: str | None = None
    #: The repository and revision of the files, when known.
    provenance: Provenance | None = None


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


def report_chunks(report: ValidationReport, format: str, context: RenderContext) -> Iterator[str]:
    """The report in ``format`` as pieces of text that join to ``REPORT_FORMATS[format]``'s, for
    a writer that sends each as it comes. SARIF (many times the report, 1.5 KB a result) and
    JSON are made piece by piece; the other formats are one piece."""
    if format == "sarif":
        return sarif_chunks(report, context)
    if format == "json":
        return json_chunks(report)
    return iter((REPORT_FORMATS[format](report, context),))


#: The media type each format is served with over HTTP.
MEDIA_TYPES: dict[str, str] = {
    "text": "text/plain; charset=utf-8",
    "json": "application/json",
    "sarif": "application/sarif+json",
    "junit": "application/xml",
    "github": "text/plain; charset=utf-8",
}
