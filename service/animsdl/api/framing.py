"""Refuses a request whose body framing is ambiguous: ``Content-Length`` with ``Transfer-Encoding``.

h11 (uvicorn's parser) accepts such a request and lets ``Transfer-Encoding`` win, as RFC 9112
§6.3 allows; but a proxy in front that believed ``Content-Length`` would see other requests in
the same bytes (request smuggling). The RFC lets a server refuse it, and asks that the
connection be closed after answering: a 400 problem with ``Connection: close``, before anything
of the body is read.
"""

from __future__ import annotations

from starlette.requests import Request
from starlette.types import ASGIApp, Receive, Scope, Send

from .problems import problem_response

__all__ = ["RefuseAmbiguousFraming"]


class RefuseAmbiguousFraming:
    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            names = {name.lower() for name, _ in scope.get("headers") or []}
            if b"content-length" in names and b"transfer-encoding" in names:
                scope.setdefault("state", {})["outcome"] = "ambiguous framing"
                response = problem_response(
                    Request(scope),
                    "malformed-request",
                    "the request has both Content-Length and Transfer-Encoding: send one of them",
                    headers={"Connection": "close"},
                )
                await response(scope, receive, send)
                return
        await self.app(scope, receive, send)
