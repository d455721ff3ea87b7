"""End to end: a real uvicorn process on a free loopback port, started and stopped here."""

from __future__ import annotations

import os
import socket
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from urllib.parse import urlsplit

import httpx
import pytest

from bench.sdlgen import generate

from .conftest import FIXTURES
from .server import running_server

pytestmark = pytest.mark.server

CYLINDER = (FIXTURES / "valid" / "cylinder.sdl").read_bytes()


def test_validate_and_evaluate_over_http() -> None:
    with running_server() as base:
        report = httpx.post(
            f"{base}/v1/validate?filename=cylinder.sdl",
            content=CYLINDER,
            headers={"content-type": "text/plain"},
        ).json()
        assert report["valid"] is True and report["files"][0]["path"] == "cylinder.sdl"
        samples = httpx.post(
            f"{base}/v1/evaluate?times=15.5&channel=X%20Scale",
            content=CYLINDER,
            headers={"content-type": "text/plain"},
        ).json()
        assert samples["channels"][0]["values"] == [2.5]
        assert httpx.get(f"{base}/openapi.json").json()["info"]["title"] == "animsdl"


def test_workers_that_start_slowly_are_not_killed_at_start() -> None:
    """uvicorn killed a worker that did not answer its health check within 5 s, which at load
    is a worker still importing: restarted, it was killed again, and the server never served."""
    slow = str(FIXTURES / "slow_start")
    path = os.pathsep.join(filter(None, [slow, os.environ.get("PYTHONPATH")]))
    log = Path(tempfile.mkdtemp()) / "server.log"
    environment = {"PYTHONPATH": path, "ANIMSDL_TEST_SLOW_START": "7"}
    with running_server(workers=2, env=environment, timeout=60, log_path=log) as base:
        assert httpx.get(f"{base}/healthz").status_code == 200
        deadline = time.monotonic() + 60
        while log.read_text().count("Application startup complete") < 2 and time.monotonic() < deadline:
            time.sleep(0.2)
        text = log.read_text()
    assert text.count("Application startup complete") == 2
    assert "died" not in text


def _upload_until_answered(base: str, *, chunked: bool, total: int) -> tuple[int, bytes]:
    """Send a huge body over a raw socket; return the bytes sent before the server answered."""
    host, port = urlsplit(base).hostname, urlsplit(base).port
    assert host and port
    with socket.create_connection((host, port)) as connection:
        framing = "Transfer-Encoding: chunked" if chunked else f"Content-Length: {total}"
        connection.sendall(
            f"POST /v1/validate HTTP/1.1\r\nHost: {host}\r\nContent-Type: text/plain\r\n{framing}\r\n\r\n".encode()
        )
        connection.settimeout(0.0)
        sent = 0
        block = b" " * 65536
        payload = f"{len(block):x}\r\n".encode() + block + b"\r\n" if chunked else block
        deadline = time.monotonic() + 60
        while sent < total and time.monotonic() < deadline:
            try:
                answer = connection.recv(65536)
                if answer:
                    return sent, answer
            except BlockingIOError:
                pass
            try:
                sent += connection.send(payload)
            except BlockingIOError:
                time.sleep(0.001)
            except (BrokenPipeError, ConnectionResetError):
                break
        connection.settimeout(10)
        return sent, connection.recv(65536)


@pytest.mark.parametrize("chunked", [False, True])
def test_a_2_gigabyte_upload_is_refused_after_at_most_the_limit(chunked: bool) -> None:
    limit = 1 << 20
    with running_server(env={"ANIMSDL_MAX_BODY_BYTES": str(limit)}) as base:
        sent, answer = _upload_until_answered(base, chunked=chunked, total=2 << 30)
    assert answer.startswith(b"HTTP/1.1 413")
    assert b"application/problem+json" in answer
    # The limit, plus what the kernel's socket buffers took before the server answered.
    assert sent < limit + (16 << 20)


def _validate_then_probe(base: str, body: bytes) -> tuple[float, list[tuple[float, float]]]:
    """Validate ``body`` and probe /healthz from the moment its last byte is sent until it is answered.

    Returns how long the validation took and each probe's (start, end), all on one monotonic clock
    measured from the validation's start. The body is sent from a generator so that the probes
    begin only once the server holds the whole file and is busy with it: no sleep decides that.
    """
    sent = threading.Event()
    answered = threading.Event()
    outcome: dict[str, float] = {}

    def body_then_signal() -> Iterator[bytes]:
        for offset in range(0, len(body), 1 << 20):
            yield body[offset : offset + (1 << 20)]
        sent.set()

    def validate() -> None:
        started = time.monotonic()
        outcome["start"] = started
        try:
            response = httpx.post(
                f"{base}/v1/validate",
                content=body_then_signal(),
                headers={"content-type": "text/plain"},
                timeout=600,
            )
            outcome["status"] = response.status_code
        finally:
            outcome["duration"] = time.monotonic() - started
            sent.set()
            answered.set()

    worker = threading.Thread(target=validate)
    worker.start()
    assert sent.wait(600)
    probes: list[tuple[float, float]] = []
    with httpx.Client(base_url=base, timeout=600) as client:
        while not answered.is_set():
            started = time.monotonic() - outcome["start"]
            assert client.get("/healthz").status_code == 200
            probes.append((started, time.monotonic() - outcome["start"]))
    worker.join()
    assert outcome["status"] == 200
    return outcome["duration"], probes


def test_healthz_answers_while_a_large_file_is_validated() -> None:
    """CPU-heavy work runs off the event loop, so a probe never waits for it to finish.

    Nothing here counts probes in a time window or compares with a fixed number of seconds: the
    probes start once the server holds the file, and each is compared with the validation it
    overlapped. Were the validation run on the event loop, the first probe would be answered only
    after it, taking about as long as the validation itself.
    """
    big = generate(12_000_000).encode()
    with running_server() as base:
        for run in range(3):
            # Other bytes each time: the read cache would answer the same file at once.
            duration, probes = _validate_then_probe(base, big + f"\n// run {run}\n".encode())
            _, first_end = probes[0]
            assert first_end < duration, (duration, probes)
            assert all(end - start < duration / 4 for start, end in probes), (duration, probes)


@pytest.mark.parametrize("workers", [1, 2])
def test_metrics_add_up_across_workers(workers: int) -> None:
    with running_server(workers=workers) as base:
        with httpx.Client(base_url=base) as client:
            for _ in range(30):
                client.get("/healthz")
        counts = []
        for _ in range(6):
            with httpx.Client(base_url=base) as fresh:  # new connections: any worker may answer
                text = fresh.get("/metrics").text
            line = next(
                row
                for row in text.splitlines()
                if row.startswith('animsdl_http_requests_total{method="GET",route="/healthz",status="200"}')
            )
            counts.append(float(line.rsplit(" ", 1)[1]))
    assert counts == [30.0] * 6
