"""Per-request context: a request id, one JSON log line, metrics, and the last-resort 500.

A pure ASGI middleware, outside the app's transport checks (``framing``, ``timeouts``) so that
their answers are logged and counted too: it sees the route that matched (for metric labels that
stay few), the status that went out, and any exception that escaped a handler, which it logs with
the request id and answers with a problem that says nothing of the code.

A client that goes away before its body has arrived is no server error: nothing can be answered,
and the request is logged (one line, no traceback) and counted with status 499, nginx's "client
closed request".
"""

from __future__ import annotations

import logging
import random
import re
import time
import uuid

from starlette.requests import ClientDisconnect, Request
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from . import metrics
from .problems import problem_response

__all__ = ["CLIENT_CLOSED_REQUEST", "RequestContext"]

_log = logging.getLogger("animsdl.access")
_errors = logging.getLogger("animsdl.api")
_ACCEPTABLE_ID = re.compile(r"[A-Za-z0-9._:-]{1,128}")

#: The status logged and counted for a client that closed its connection before the answer.
CLIENT_CLOSED_REQUEST = 499


def _new_id() -> str:
    """A version-4 UUID in hex, from ``random`` (seeded from the OS in each worker): an id must
    be unique, not secret, and ``uuid4``'s ``os.urandom`` lets the event loop's GIL go, to wait
    for it behind a request thread (up to the switch interval) on every request."""
    return uuid.UUID(int=random.getrandbits(128), version=4).hex


def _log_request(fields: dict[str, object]) -> None:
    """The access line: the record made and handled directly, as ``_log.info`` would, without
    its search of the stack for the caller (its file and line are never written)."""
    _log.handle(_log.makeRecord(_log.name, logging.INFO, "", 0, "request", (), None, extra=fields))


class RequestContext:
    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        incoming = dict(scope.get("headers") or []).get(b"x-request-id", b"").decode("latin-1")
        request_id = incoming if _ACCEPTABLE_ID.fullmatch(incoming) else _new_id()
        scope.setdefault("state", {})["request_id"] = request_id
        started = time.perf_counter()
        status = 500
        response_started = False

        async def send_with_id(message: Message) -> None:
            nonlocal status, response_started
            if message["type"] == "http.response.start":
                status = message["status"]
                response_started = True
                message.setdefault("headers", [])
                message["headers"] = [*message["headers"], (b"x-request-id", request_id.encode())]
            await send(message)

        try:
            await self.app(scope, receive, send_with_id)
        except ClientDisconnect:
            status = CLIENT_CLOSED_REQUEST
            scope["state"]["outcome"] = "client closed request"
        except Exception as error:
            _errors.error(
                "unexpected error",
                exc_info=error,
                extra={"request_id": request_id, "path": scope.get("path")},
            )
            if not response_started:
                response = problem_response(
                    Request(scope),
                    "internal-error",
                    "the request failed on the server; report the request id",
                )
                await response(scope, receive, send_with_id)
        finally:
            elapsed = time.perf_counter() - started
            route = getattr(scope.get("route"), "path", None) or "unmatched"
            method = scope.get("method", "")
            metrics.REQUESTS.labels(method, route, str(status)).inc()
            metrics.LATENCY.labels(method, route, str(status)).observe(elapsed)
            outcome = scope["state"].get("outcome")
            if _log.isEnabledFor(logging.INFO):
                _log_request(
                    {
                        **({"outcome": outcome} if outcome else {}),
                        "request_id": request_id,
                        "method": method,
                        "path": scope.get("path"),
                        "route": route,
                        "status": status,
                        "duration_ms": round(elapsed * 1000, 3),
                        "client": (scope.get("client") or ("", 0))[0],
                    }
                )
