"""HTML: the browser page at ``/`` (its assets under ``/static``), a page per diagnostic (the
``helpUri`` of SARIF rules) and one per problem type."""

from __future__ import annotations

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
body { font: 16px/1.5 system-ui, sans-serif; max-width: 46rem; margin: 2rem auto; padding: 0 1rem; color: #1d1d1f; }
code { font: 0.95em ui-monospace, monospace; background: #f3f3f5; padding: 0.1em 0.3em; border-radius: 3px; }
.severity { display: inline-block; padding: 0 0.5em; border-radius: 3px; font-size: 0.85em; color: #fff; background: #666; }
.error { background: #b3261e; } .warning { background: #8a5a00; } .info { background: #2457a6; }
dt { font-weight: 600; margin-top: 1em; }
"""


def _page(title: str, body: str) -> HTMLResponse:
    return HTMLResponse(
        f'<!doctype html><html lang="en"><head><meta charset="utf-8"><meta name="viewport" '
        f'content="width=device-width, initial-scale=1"><title>{escape(title)}</title><style>{_STYLE}</style>'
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


@router.get("/rules/{code}", response_class=HTMLResponse)
def rule_page(code: str) -> HTMLResponse:
    rule = operations.rule(code)
    severities = " ".join(f'<span class="severity {s}">{s}</span>' for s in rule.severities)
    messages = "".join(f"<li><code>{escape(m)}</code></li>" for m in rule.messages.values())
    return _page(
        f"{rule.code}: {rule.title}",
        f"<h1>{rule.code}: {escape(rule.title)}</h1><p>{severities}</p>"
        f"<dl><dt>Why</dt><dd>{escape(rule.description)}</dd><dt>What to do</dt><dd>{escape(rule.help)}</dd>"
        f"<dt>Messages</dt><dd><ul>{messages}</ul></dd></dl>"
        f'<p><a href="/v1/rules/{rule.code}">As JSON</a> · <a href="/">animsdl</a></p>',
    )


@router.get("/problems/{kind}", response_class=HTMLResponse)
def problem_page(kind: str) -> HTMLResponse:
    if kind not in TYPES:
        raise ProblemError("not-found", f"no problem type {kind!r}")
    status, title, description = TYPES[kind]
    return _page(title, f"<h1>{status} {escape(title)}</h1><p>{escape(description)}</p>")
