"""The HTTP API: JSON documents and report formats, problem+json for request errors.

``install`` puts it on an app: the shared services, the problem handlers, the routers, the
transport checks (framing, the deadline and body timeouts) and, around them, the per-request
context (request id, access log, metrics, the last-resort 500).
"""

from __future__ import annotations

from fastapi import FastAPI

from ..settings import Settings
from . import problems
from .context import RequestContext
from .deps import Services
from .framing import RefuseAmbiguousFraming
from .routes import ROUTERS
from .timeouts import RequestTimeouts

__all__ = ["install"]


def install(app: FastAPI, settings: Settings) -> None:
    app.state.settings = settings
    app.state.services = Services.from_settings(settings)
    problems.install(app)
    for router in ROUTERS:
        # No prefix or dependencies of the inclusion's own: every route is a ``routing.Route``
        # (its query checks and its direct call, worked out from the route alone).
        app.include_router(router)
    # The last added is the outermost: the context sees what the transport checks answer.
    app.add_middleware(
        RequestTimeouts,
        max_request_seconds=settings.max_request_seconds,
        body_timeout_seconds=settings.body_timeout_seconds,
    )
    app.add_middleware(RefuseAmbiguousFraming)
    app.add_middleware(RequestContext)
