"""How long a request may hold a worker: its deadline, and the wait for each piece of its body.

An ASGI middleware, inside ``context.RequestContext`` so that what it answers is logged and counted
with the request id like any other answer:

* **The deadline** (``ANIMSDL_MAX_REQUEST_SECONDS``, from the request's arrival): past it the app
  is cancelled wherever it waits, so the event loop is free at once. Work already running in a
  thread (``params.Offload``) cannot be killed; it gets the same ``Deadline`` (``request.state``)
  and stops itself at its next check (between files, between sample chunks). The client gets a
  503 ``deadline-exceeded`` problem with ``Retry-After``: 503 because the server, not the
  request, set the limit (a loaded server makes a request slow too, and the same request may
  pass later); ``Retry-After`` is the deadline itself, by when any work that was holding the
  server has been stopped. A response already streaming is cut instead (the connection closes
  before the body is complete, so the client cannot take it for a whole one).
* **The body** (``ANIMSDL_BODY_TIMEOUT_SECONDS``): while a body is arriving, a wait longer than
  that for its next piece is a 408 ``request-timeout`` problem, as is a body still arriving at the
  deadline (its sender is too slow, not the server). Both close the connection: the rest of the
  body would otherwise be read as the next request.
"""

from __future__ import annotations

import math

import anyio
from starlette.requests import Request
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from ..operations import Deadline, DeadlineExceeded
from .problems import problem_response

__all__ = ["BodyTimeout", "RequestTimeouts"]


class BodyTimeout(Exception):
    """Nothing of the body came within the wait allowed (raised by the wrapped ``receive``)."""


def _expects_body(scope: Scope) -> bool:
    headers = dict(scope.get("headers") or [])
    length = headers.get(b"content-length", b"0").strip()
    return b"transfer-encoding" in headers or not length.isdigit() or int(length) > 0


def _deadline_passed(error: BaseException) -> bool:
    """``DeadlineExceeded``, alone or as the one exception of a task group's group."""
    if isinstance(error, DeadlineExceeded):
        return True
    if isinstance(error, BaseExceptionGroup) and len(error.exceptions) == 1:
        return _deadline_passed(error.exceptions[0])
    return False


class RequestTimeouts:
    def __init__(self, app: ASGIApp, *, max_request_seconds: float, body_timeout_seconds: float) -> None:
        self.app = app
        self.max_request_seconds = max_request_seconds
        self.body_timeout_seconds = body_timeout_seconds

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        deadline = Deadline.after(self.max_request_seconds)
        state = scope.setdefault("state", {})
        state["deadline"] = deadline
        body_done = not _expects_body(scope)
        started = False

        async def timed_receive() -> Message:
            nonlocal body_done
            if body_done:
                return await receive()
            try:
                with anyio.fail_after(self.body_timeout_seconds):
                    message = await receive()
            except TimeoutError as error:
                raise BodyTimeout from error
            if message["type"] == "http.request" and not message.get("more_body", False):
                body_done = True
            return message

        async def tracking_send(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        reason: str | None = None
        try:
            with anyio.move_on_after(max(deadline.remaining(), 0.0)) as cancel:
                await self.app(scope, timed_receive, tracking_send)
            if cancel.cancelled_caught:
                reason = "deadline"
        except BodyTimeout:
            reason = "body"
        except BaseException as error:
            if not _deadline_passed(error):
                raise
            reason = "deadline"
        if reason is None:
            return
        if started:
            # Nothing can be said any more: returning without the body's end closes the connection.
            state["outcome"] = "response cut at the deadline"
            return
        await self._answer(reason, body_done, scope, receive, send)

    async def _answer(self, reason: str, body_done: bool, scope: Scope, receive: Receive, send: Send) -> None:
        request = Request(scope)
        seconds = self.max_request_seconds
        if reason == "body":
            scope["state"]["outcome"] = "body timeout"
            response = problem_response(
                request,
                "request-timeout",
                f"nothing of the body arrived for {self.body_timeout_seconds:g} s (ANIMSDL_BODY_TIMEOUT_SECONDS)",
                headers={"Connection": "close"},
                extensions={"body_timeout_seconds": self.body_timeout_seconds},
            )
        elif not body_done:
            scope["state"]["outcome"] = "body timeout"
            response = problem_response(
                request,
                "request-timeout",
                f"the body was still arriving after {seconds:g} s (ANIMSDL_MAX_REQUEST_SECONDS)",
                headers={"Connection": "close"},
                extensions={"max_request_seconds": seconds},
            )
        else:
            scope["state"]["outcome"] = "deadline exceeded"
            response = problem_response(
                request,
                "deadline-exceeded",
                f"the request took longer than {seconds:g} s (ANIMSDL_MAX_REQUEST_SECONDS) and was stopped",
                headers={"Retry-After": str(math.ceil(seconds))},
                extensions={"max_request_seconds": seconds},
            )
        await response(scope, receive, send)
