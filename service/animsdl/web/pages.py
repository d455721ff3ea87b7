"""HTML: the browser page at ``/`` (its assets under ``/static``), a page per diagnostic (the
``helpUri`` of SARIF rules) and one per problem type."""

from __future__ import annotations

from collections.abc import Sequence
from html import escape
from pathlib import Path

from fastapi import APIRouter
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import FileResponse, HTMLResponse

from .. import operations
from ..api.problems import TYPES, ProblemError

__all__ = ["STATIC", "router"]

#: The page's files, inside the package: nothing is fetched from anywhere else.
STATIC = Path(__file__).with_name("static")

_STYLE = """
:root { color-scheme: light dark; --ink: #1d1d1f; --paper: #fff; --soft: #f3f3f5; --link: #2457a6; }
@media (prefers-color-scheme: dark) { :root { --ink: #e8e8ee; --paper: #1c1c22; --soft: #2a2a33; --link: #8ab4ff; } }
body { font: 16px/1.5 system-ui, sans-serif; max-width: 46rem; margin: 2rem auto; padding: 0 1rem; color: var(--ink); background: var(--paper); }
a { color: var(--link); }
code { font: 0.95em ui-monospace, monospace; background: var(--soft); padding: 0.1em 0.3em; border-radius: 3px; }
.severity { display: inline-block; padding: 0 0.5em; border-radius: 3px; font-size: 0.85em; color: #fff; background: #666; }
.error { background: #b3261e; } .warning { background: #8a5a00; } .info { background: #2457a6; }
dt { font-weight: 600; margin-top: 1em; }
.rules { list-style: none; padding: 0; } .rules li { margin: 0.6em 0; }
"""


def _page(title: str, body: str) -> HTMLResponse:
    return HTMLResponse(
        f'<!doctype html><html lang="en"><head><meta charset="utf-8"><meta name="viewport" '
        f'content="width=device-width, initial-scale=1"><title>{escape(title)}</title>'
        f'<link rel="icon" href="/static/favicon.svg" type="image/svg+xml"><style>{_STYLE}</style>'
        f"</head><body><main>{body}</main></body></html>"
    )


router = APIRouter(include_in_schema=False)


@router.get("/", response_class=FileResponse)
def page() -> FileResponse:
    return FileResponse(STATIC / "index.html", media_type="text/html")


@router.get("/docs", response_class=HTMLResponse)
def docs() -> HTMLResponse:
    """Swagger UI from the package's own copy (FastAPI's default loads it from a CDN)."""
    return get_swagger_ui_html(
        openapi_url="/openapi.json",
        title="animsdl API",
        swagger_js_url="/static/vendor/swagger-ui/swagger-ui-bundle.js",
        swagger_css_url="/static/vendor/swagger-ui/swagger-ui.css",
        swagger_favicon_url="/static/favicon.svg",
        swagger_ui_parameters={"validatorUrl": None},
    )


def _severities(severities: Sequence[str]) -> str:
    return " ".join(f'<span class="severity {s}">{s}</span>' for s in severities)


@router.get("/rules", response_class=HTMLResponse)
def rules_page() -> HTMLResponse:
    """The whole catalogue for people, one line per code linked to its page (the footer's link;
    ``/v1/rules`` is the same as JSON)."""
    items = "".join(
        f'<li><a href="/rules/{r.code}"><code>{r.code}</code></a> {escape(r.title)} {_severities(r.severities)}</li>'
        for r in operations.rules().rules
    )
    return _page(
        "animsdl diagnostic catalogue",
        "<h1>Diagnostic catalogue</h1><p>Every diagnostic animsdl reports, with its severities. "
        f'<a href="/v1/rules">As JSON</a> · <a href="/">animsdl</a></p><ul class="rules">{items}</ul>',
    )


@router.get("/rules/{code}", response_class=HTMLResponse)
def rule_page(code: str) -> HTMLResponse:
    rule = operations.rule(code)
    severities = _severities(rule.severities)
    messages = "".join(f"<li><code>{escape(m)}</code></li>" for m in rule.messages.values())
    return _page(
        f"{rule.code}: {rule.title}",
        f"<h1>{rule.code}: {escape(rule.title)}</h1><p>{severities}</p>"
        f"<dl><dt>Why</dt><dd>{escape(rule.description)}</dd><dt>What to do</dt><dd>{escape(rule.help)}</dd>"
        f"<dt>Messages</dt><dd><ul>{messages}</ul></dd></dl>"
        f'<p><a href="/v1/rules/{rule.code}">As JSON</a> · <a href="/rules">All diagnostics</a> · <a href="/">animsdl</a></p>',
    )


@router.get("/problems/{kind}", response_class=HTMLResponse)
def problem_page(kind: str) -> HTMLResponse:
    if kind not in TYPES:
        raise ProblemError("not-found", f"no problem type {kind!r}")
    status, title, description = TYPES[kind]
    return _page(title, f"<h1>{status} {escape(title)}</h1><p>{escape(description)}</p>")
