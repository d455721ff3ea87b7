"""The HTTP API: JSON documents and report formats, problem+json for request errors.

``install`` puts it on an app: the shared services, the problem handlers, the routers and the
per-request context (request id, access log, metrics, the last-resort 500).
"""

from __future__ import annotations

from fastapi import FastAPI

from ..settings import Settings
from . import problems
from .context import RequestContext
from .deps import Services
from .routes import ROUTERS

__all__ = ["install"]


def install(app: FastAPI, settings: Settings) -> None:
    app.state.settings = settings
    app.state.services = Services.from_settings(settings)
    problems.install(app)
    for router in ROUTERS:
        app.include_router(router)
    app.add_middleware(RequestContext)
