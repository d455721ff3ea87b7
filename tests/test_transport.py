"""The HTTP transport against a real uvicorn: slow, stalled and vanishing clients, framing, gzip.

Timeouts are set short (a second or two) so that each test takes about that long; every
assertion is on what happened (the status, the log line, the metrics), never on how long it took.
Sockets wait at most a minute for an answer, a safety net only.
"""

from __future__ import annotations

import gzip
import json
import socket
import time
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import httpx
import pytest

from .conftest import FIXTURES
from .server import running_server

pytestmark = pytest.mark.server

CYLINDER = (FIXTURES / "valid" / "cylinder.sdl").read_bytes()
SAFETY = 60.0


def _connect(base: str) -> socket.socket:
    parts = urlsplit(base)
    assert parts.hostname and parts.port
    connection = socket.create_connection((parts.hostname, parts.port))
    connection.settimeout(SAFETY)
    return connection


def _head(path: str, *headers: str) -> bytes:
    lines = [f"POST {path} HTTP/1.1", "Host: animsdl.test", *headers, "", ""]
    return "\r\n".join(lines).encode()


def _until_closed(connection: socket.socket) -> bytes:
    """Everything the server sends until it closes the connection."""
    answer = b""
    while chunk := connection.recv(65536):
        answer += chunk
    return answer


def _problem(answer: bytes) -> tuple[int, dict[str, str], dict[str, Any]]:
    head, _, body = answer.partition(b"\r\n\r\n")
    status_line, *lines = head.decode("latin-1").split("\r\n")
    headers = {k.lower(): v.strip() for k, _, v in (line.partition(":") for line in lines)}
    return int(status_line.split()[1]), headers, json.loads(body)


def _log_lines(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.startswith("{")]


def _requests(path: Path, route: str) -> list[dict[str, Any]]:
    return [
        line for line in _log_lines(path) if line.get("logger") == "animsdl.access" and line["path"] == route
    ]


@pytest.fixture
def log(tmp_path: Path) -> Path:
    return tmp_path / "server.log"


@pytest.fixture
def short_timeouts(log: Path) -> Iterator[str]:
    """A short body timeout; a long deadline, so that only the body timeout can decide."""
    env = {"ANIMSDL_BODY_TIMEOUT_SECONDS": "1", "ANIMSDL_MAX_REQUEST_SECONDS": "60"}
    with running_server(env=env, log_path=log) as base:
        yield base


def test_a_body_shorter_than_its_content_length_is_a_408_and_frees_the_worker(
    short_timeouts: str, log: Path
) -> None:
    with _connect(short_timeouts) as connection:
        connection.sendall(
            _head("/v1/validate", "Content-Type: text/plain", "Content-Length: 1000") + CYLINDER[:100]
        )
        status, headers, problem = _problem(_until_closed(connection))
    assert (status, headers["connection"], problem["type"]) == (408, "close", "/problems/request-timeout")
    assert problem["body_timeout_seconds"] == 1
    assert httpx.get(f"{short_timeouts}/healthz").status_code == 200
    (line,) = _requests(log, "/v1/validate")
    assert (line["status"], line["outcome"]) == (408, "body timeout")
    assert not [entry for entry in _log_lines(log) if "exception" in entry or entry["level"] == "error"]


def test_a_chunked_body_that_stalls_is_a_408(short_timeouts: str) -> None:
    with _connect(short_timeouts) as connection:
        connection.sendall(
            _head("/v1/parse", "Content-Type: text/plain", "Transfer-Encoding: chunked")
            + b"a\r\nDEFINITION\r\n"
        )
        status, _, problem = _problem(_until_closed(connection))
    assert (status, problem["instance"]) == (408, "/v1/parse")


def test_a_body_trickling_past_the_deadline_is_a_408(log: Path) -> None:
    """Each byte comes well within the body timeout, but the whole is still arriving at the deadline.

    The body timeout is long, so that only the deadline can decide.
    """
    env = {"ANIMSDL_BODY_TIMEOUT_SECONDS": "60", "ANIMSDL_MAX_REQUEST_SECONDS": "3"}
    with running_server(env=env, log_path=log) as base:
        _trickle(base, log)


def _trickle(base: str, log: Path) -> None:
    with _connect(base) as connection:
        connection.sendall(_head("/v1/validate", "Content-Type: text/plain", "Content-Length: 100000"))
        connection.settimeout(0.2)
        answer = b""
        for _ in range(int(SAFETY / 0.2)):
            connection.sendall(b" ")
            try:
                answer = connection.recv(65536)
            except TimeoutError:
                continue
            break
        connection.settimeout(SAFETY)
        status, headers, problem = _problem(answer + _until_closed(connection))
    assert (status, headers["connection"], problem["max_request_seconds"]) == (408, "close", 3)
    (line,) = _requests(log, "/v1/validate")
    assert line["status"] == 408


def _metric(base: str, route: str, status: str) -> float:
    prefix = f'animsdl_http_requests_total{{method="POST",route="{route}",status="{status}"}}'
    text = httpx.get(f"{base}/metrics").text
    return sum(float(row.rsplit(" ", 1)[1]) for row in text.splitlines() if row.startswith(prefix))


def test_a_client_gone_mid_upload_is_one_log_line_and_a_499_not_a_500(log: Path) -> None:
    """Two workers, as deployed: the metrics are summed over them."""
    with running_server(workers=2, log_path=log) as base:
        _drop_mid_upload(base, log)


def _drop_mid_upload(base: str, log: Path) -> None:
    with _connect(base) as connection:
        connection.sendall(
            _head("/v1/validate", "Content-Type: text/plain", "Content-Length: 100000") + CYLINDER
        )
    # The server notices the close on its own time: wait for its count, bounded.
    for _ in range(int(SAFETY / 0.1)):
        if _metric(base, "/v1/validate", "499"):
            break
        time.sleep(0.1)
    assert _metric(base, "/v1/validate", "499") == 1
    assert _metric(base, "/v1/validate", "500") == 0
    (line,) = _requests(log, "/v1/validate")
    assert (line["status"], line["outcome"]) == (499, "client closed request")
    assert not [entry for entry in _log_lines(log) if "exception" in entry or entry["level"] == "error"]


def test_content_length_with_chunked_transfer_encoding_is_refused(short_timeouts: str) -> None:
    with _connect(short_timeouts) as connection:
        connection.sendall(
            _head(
                "/v1/validate",
                "Content-Type: text/plain",
                "Content-Length: 5",
                "Transfer-Encoding: chunked",
            )
            + b"3\r\nabc\r\n0\r\n\r\n"
        )
        status, headers, problem = _problem(_until_closed(connection))
    assert (status, headers["connection"], problem["type"]) == (400, "close", "/problems/malformed-request")
    assert "Content-Length and Transfer-Encoding" in problem["detail"]


@pytest.mark.parametrize(
    "framing",
    [
        ("Content-Length: 5", "Content-Length: 6"),
        ("Transfer-Encoding: gzip, chunked",),
        ("Transfer-Encoding: chunked", "Transfer-Encoding: chunked"),
    ],
)
def test_other_ambiguous_framings_are_refused_by_uvicorn_before_the_app(
    short_timeouts: str, log: Path, framing: tuple[str, ...]
) -> None:
    """Pinned, not re-implemented: h11 refuses these itself, so the app never sees them."""
    with _connect(short_timeouts) as connection:
        connection.sendall(_head("/v1/validate", "Content-Type: text/plain", *framing) + b"abcdef")
        answer = _until_closed(connection)
    assert answer.startswith(b"HTTP/1.1 400 ")
    assert _requests(log, "/v1/validate") == []


def test_gzip_bodies_are_decoded_raw_multipart_and_bombs(log: Path) -> None:
    limit = 1 << 20
    with running_server(env={"ANIMSDL_MAX_BODY_BYTES": str(limit)}, log_path=log) as base:
        gzipped = {"content-type": "text/plain", "content-encoding": "gzip"}
        raw = httpx.post(
            f"{base}/v1/validate?filename=c.sdl", content=gzip.compress(CYLINDER), headers=gzipped
        )
        assert raw.status_code == 200 and raw.json()["valid"] is True
        form = httpx.Request("POST", f"{base}/v1/validate", files=[("file", ("c.sdl", CYLINDER))])
        multipart = httpx.post(
            f"{base}/v1/validate",
            content=gzip.compress(form.read()),
            headers={"content-type": form.headers["content-type"], "content-encoding": "gzip"},
        )
        assert multipart.status_code == 200 and multipart.json()["files"][0]["path"] == "c.sdl"
        bomb = zlib.compressobj(9, zlib.DEFLATED, 31)
        body = bomb.compress(b"\0" * (64 << 20)) + bomb.flush()
        assert len(body) < limit
        refused = httpx.post(f"{base}/v1/validate", content=body, headers=gzipped)
        assert refused.status_code == 413 and refused.json()["max_bytes"] == limit
        assert "decodes to more than" in refused.json()["detail"]
        other = httpx.post(f"{base}/v1/validate", content=CYLINDER, headers={"content-encoding": "br"})
        assert other.status_code == 415 and other.headers["accept-encoding"] == "gzip, identity"
