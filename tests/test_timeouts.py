"""The request deadline and the body timeouts, in the app and in the middleware on its own.

Work that is "slow" here is blocked on an event the test holds, and a client that stalls is a
``receive`` that never answers: what happens never depends on how fast the machine is, only when.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Awaitable, Callable
from typing import Any

import anyio
import httpx
import pytest
from prometheus_client import REGISTRY

from animsdl import operations
from animsdl.api.timeouts import RequestTimeouts
from animsdl.app import create_app
from animsdl.operations import DeadlineExceeded
from animsdl.sdl.reading import read as real_read
from animsdl.settings import Settings

from .conftest import FIXTURES
from .test_api import TEXT, assert_problem

pytestmark = pytest.mark.anyio

CYLINDER = (FIXTURES / "valid" / "cylinder.sdl").read_bytes()
Message = dict[str, Any]


def client_for(settings: Settings) -> httpx.AsyncClient:
    return httpx.AsyncClient(
        transport=httpx.ASGITransport(app=create_app(settings)), base_url="http://animsdl.test"
    )


async def test_work_past_the_deadline_is_a_503_while_its_thread_still_runs(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    release, finished = threading.Event(), threading.Event()

    def stuck(*args: Any) -> Any:
        try:
            release.wait(30)
            return real_read(*args)
        finally:
            finished.set()

    monkeypatch.setattr("animsdl.operations.cache.read", stuck)
    try:
        async with client_for(Settings(max_request_seconds=0.5, inline_bytes=0)) as client:
            response = await client.post("/v1/validate", content=CYLINDER, headers=TEXT)
            still_running = not finished.is_set()
            healthy = await client.get("/healthz")
    finally:
        release.set()
    problem = assert_problem(response, 503, "deadline-exceeded")
    assert still_running, "the answer waited for the thread"
    assert healthy.status_code == 200
    assert response.headers["retry-after"] == "1"
    assert problem["max_request_seconds"] == 0.5
    assert "ANIMSDL_MAX_REQUEST_SECONDS" in str(problem["detail"])


async def test_a_batch_past_the_deadline_stops_in_its_thread_before_the_next_file(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The answer does not wait for the thread; the thread then stops at its next check."""
    release, done = threading.Event(), threading.Event()
    read: list[str] = []
    outcome: list[BaseException | None] = []
    real_validate = operations.validate

    def first_is_slow(data: bytes, path: str, *args: Any, **options: Any) -> Any:
        read.append(path)
        if len(read) == 1:
            release.wait(30)
        return real_read(data, path, *args, **options)

    def watched(*args: Any, **kwargs: Any) -> Any:
        try:
            result = real_validate(*args, **kwargs)
        except BaseException as error:
            outcome.append(error)
            raise
        else:
            outcome.append(None)
            return result
        finally:
            done.set()

    monkeypatch.setattr("animsdl.sdl.batch.read", first_is_slow)
    monkeypatch.setattr(operations, "validate", watched)
    files = [("file", (f"f{i}.sdl", CYLINDER)) for i in range(4)]
    try:
        async with client_for(Settings(max_request_seconds=0.5, inline_bytes=0)) as client:
            response = await client.post("/v1/validate", files=files)
    finally:
        release.set()
    assert_problem(response, 503, "deadline-exceeded")
    assert done.wait(30)
    assert isinstance(outcome[0], DeadlineExceeded)
    assert read == ["f0.sdl"]


async def test_a_client_gone_mid_upload_is_499_in_the_metrics_and_one_log_line(
    caplog: pytest.LogCaptureFixture,
) -> None:
    def count(status: str) -> float:
        labels = {"method": "POST", "route": "/v1/validate", "status": status}
        return REGISTRY.get_sample_value("animsdl_http_requests_total", labels) or 0.0

    messages: list[Message] = [
        {"type": "http.request", "body": b"DEFINITION\n", "more_body": True},
        {"type": "http.disconnect"},
    ]

    async def receive() -> Message:
        return messages.pop(0) if messages else {"type": "http.disconnect"}

    sent: list[Message] = []

    async def send(message: Message) -> None:
        sent.append(message)

    before = {status: count(status) for status in ("499", "500")}
    scope = _scope("/v1/validate", [(b"content-type", b"text/plain"), (b"content-length", b"1000")])
    with caplog.at_level(logging.INFO, logger="animsdl"):
        await create_app(Settings())(scope, receive, send)
    assert sent == []
    assert count("499") == before["499"] + 1 and count("500") == before["500"]
    records = [r for r in caplog.records if r.name.startswith("animsdl")]
    assert [(r.name, r.status, r.outcome) for r in records] == [  # type: ignore[attr-defined]
        ("animsdl.access", 499, "client closed request")
    ]
    assert records[0].exc_info is None


def _scope(path: str, headers: list[tuple[bytes, bytes]]) -> dict[str, Any]:
    return {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": "POST",
        "scheme": "http",
        "server": ("animsdl.test", 80),
        "client": ("127.0.0.1", 5000),
        "path": path,
        "raw_path": path.encode(),
        "root_path": "",
        "query_string": b"",
        "headers": headers,
        "state": {},
    }


App = Callable[[dict[str, Any], Callable[[], Awaitable[Message]], Callable[[Message], Awaitable[None]]], Any]


async def _run(
    app: App, receive: Callable[[], Awaitable[Message]], *, body_timeout: float = 30, deadline: float = 30
) -> tuple[list[Message], dict[str, Any]]:
    """Run ``app`` behind the middleware; the messages it sent out and the request's state."""
    sent: list[Message] = []

    async def send(message: Message) -> None:
        sent.append(message)

    scope = _scope("/v1/validate", [(b"content-length", b"100")])
    middleware = RequestTimeouts(
        app,
        max_request_seconds=deadline,
        body_timeout_seconds=body_timeout,
    )
    await middleware(scope, receive, send)
    return sent, scope["state"]


def _status_and_headers(sent: list[Message]) -> tuple[int, dict[bytes, bytes]]:
    return sent[0]["status"], dict(sent[0]["headers"])


async def _reads_the_body(scope: dict[str, Any], receive: Any, send: Any) -> None:
    while (await receive()).get("more_body"):
        pass


async def _never() -> Message:
    await anyio.sleep_forever()
    raise AssertionError("unreachable")


async def test_a_body_that_stops_arriving_is_a_408_that_closes_the_connection() -> None:
    sent, state = await _run(_reads_the_body, _never, body_timeout=0.2)
    status, headers = _status_and_headers(sent)
    assert (status, headers[b"connection"]) == (408, b"close")
    assert b'"body_timeout_seconds":0.2' in sent[1]["body"]
    assert state["outcome"] == "body timeout"


async def test_a_body_still_trickling_in_at_the_deadline_is_a_408() -> None:
    async def trickle() -> Message:
        await anyio.sleep(0.01)
        return {"type": "http.request", "body": b"x", "more_body": True}

    sent, _ = await _run(_reads_the_body, trickle, body_timeout=30, deadline=0.3)
    status, headers = _status_and_headers(sent)
    assert (status, headers[b"connection"]) == (408, b"close")
    assert b'"max_request_seconds":0.3' in sent[1]["body"]


async def test_deadline_exceeded_raised_by_the_work_is_a_503() -> None:
    async def app(scope: Any, receive: Any, send: Any) -> None:
        await _reads_the_body(scope, receive, send)
        raise DeadlineExceeded(30)

    async def whole() -> Message:
        return {"type": "http.request", "body": b"x" * 100, "more_body": False}

    sent, state = await _run(app, whole)
    status, headers = _status_and_headers(sent)
    assert (status, headers[b"retry-after"]) == (503, b"30")
    assert state["outcome"] == "deadline exceeded"


@pytest.mark.parametrize("how", ["cancelled", "raised", "raised in a group"])
async def test_a_response_streaming_at_the_deadline_is_cut(how: str) -> None:
    async def app(scope: Any, receive: Any, send: Any) -> None:
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b"[1,", "more_body": True})
        if how == "cancelled":
            await anyio.sleep_forever()
        error = DeadlineExceeded(0.2)
        raise error if how == "raised" else ExceptionGroup("stream", [error])

    async def whole() -> Message:
        return {"type": "http.request", "body": b"x" * 100, "more_body": False}

    sent, state = await _run(app, whole, deadline=0.2)
    assert [m["type"] for m in sent] == ["http.response.start", "http.response.body"]
    assert sent[-1]["more_body"] is True
    assert state["outcome"] == "response cut at the deadline"


async def test_other_errors_pass_through() -> None:
    async def app(scope: Any, receive: Any, send: Any) -> None:
        raise ValueError("not ours")

    with pytest.raises(ValueError, match="not ours"):
        await _run(app, _never)


#: 150,000 placeholder blocks: a parse document past the size answered whole, so streamed.
_MANY_BLOCKS = b"HIERARCHY\n" + b"{}\n" * 150_000


@pytest.mark.parametrize(
    ("path", "query", "module", "writer", "body"),
    [
        ("/v1/evaluate", b"start=0&end=600000", "animsdl.operations.evaluate", "samples_json", CYLINDER),
        ("/v1/parse", b"", "animsdl.api.routes.check", "json_chunks", _MANY_BLOCKS),
    ],
)
async def test_a_body_streaming_past_the_deadline_is_cut_and_its_thread_stops(
    monkeypatch: pytest.MonkeyPatch,
    caplog: pytest.LogCaptureFixture,
    path: str,
    query: bytes,
    module: str,
    writer: str,
    body: bytes,
) -> None:
    """The deadline passes (on a clock the test moves) once a few pieces of a streamed body are
    out: samples, and the document model of a file with many nodes."""
    import sys

    from animsdl.operations import Deadline

    now = [0.0]

    def clock() -> float:
        return now[0]

    monkeypatch.setattr(
        Deadline, "after", classmethod(lambda cls, seconds: cls(clock() + seconds, seconds, clock))
    )
    target = sys.modules[module]
    real = getattr(target, writer)
    pieces: list[int] = []

    def late(*args: Any) -> Any:
        for index, piece in enumerate(real(*args)):
            pieces.append(index)
            if index == 3:
                now[0] = 1e9
            yield piece

    monkeypatch.setattr(target, writer, late)
    messages = [{"type": "http.request", "body": body, "more_body": False}]

    async def receive() -> Message:
        if messages:
            return messages.pop(0)
        await anyio.sleep_forever()
        raise AssertionError("unreachable")

    sent: list[Message] = []

    async def send(message: Message) -> None:
        sent.append(message)

    headers = [(b"content-type", b"text/plain"), (b"content-length", str(len(body)).encode())]
    scope = {**_scope(path, headers), "query_string": query}
    with caplog.at_level(logging.INFO, logger="animsdl"):
        await create_app(Settings())(scope, receive, send)
    assert sent[0]["status"] == 200
    assert all(m.get("more_body") for m in sent[1:]), "the body was ended as if it were whole"
    assert pieces == [0, 1, 2, 3]
    (line,) = [r for r in caplog.records if r.name == "animsdl.access"]
    assert (line.status, line.outcome) == (200, "response cut at the deadline")  # type: ignore[attr-defined]
