"""Signed webhook deliveries for the tests: bodies, signatures, apps, and a gate that holds
concurrent deliveries until all of them have passed the replay check."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from typing import TypeVar

import anyio
import httpx
from fastapi import FastAPI

from animsdl.api.params import Offload
from animsdl.api.signing import sign
from animsdl.app import create_app
from animsdl.settings import Settings

from .conftest import FIXTURES

__all__ = ["CYLINDER", "IK_MANUAL", "SECRET", "Gate", "batch", "client", "gate", "post", "problem", "race"]

T = TypeVar("T")

SECRET = "s3cret-for-tests"
CYLINDER = (FIXTURES / "valid" / "cylinder.sdl").read_text()
IK_MANUAL = (FIXTURES / "invalid" / "ik-manual.sdl").read_text()


def batch(*files: tuple[str, str], **extra: object) -> bytes:
    body = {
        "repository": "studio/shots",
        "commit": "4f2c9e1",
        "files": [{"path": p, "content": c} for p, c in files],
        **extra,
    }
    return json.dumps(body).encode()


def client(app: FastAPI | None = None, **settings: object) -> httpx.AsyncClient:
    app = app or create_app(Settings(webhook_secret=SECRET, **settings))
    return httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://animsdl.test")


async def post(
    api: httpx.AsyncClient,
    body: bytes,
    *,
    query: str = "",
    headers: dict[str, str] | None = None,
    secret: str = SECRET,
) -> httpx.Response:
    base = {"content-type": "application/json", "x-animsdl-signature-256": sign(secret, body)}
    return await api.post(f"/v1/webhooks/ci{query}", content=body, headers={**base, **(headers or {})})


def problem(response: httpx.Response, status: int, kind: str) -> str:
    """The detail of a problem response, after checking its status, media type and type."""
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/problem+json"
    assert response.json()["type"] == f"/problems/{kind}"
    return str(response.json()["detail"])


class Gate:
    """Holds the work of each delivery until ``count`` have arrived, or until ``open`` is called.

    Work starts only after the replay check, so deliveries held here have all passed it; which
    one is spent first is then up to the store. A delivery that ends without arriving (refused
    earlier) opens the gate, so nothing waits forever, and no clock decides anything.
    """

    def __init__(self, count: int) -> None:
        self.count = count
        self.arrived = 0
        self._open = anyio.Event()

    def open(self) -> None:
        self._open.set()

    async def arrive(self) -> None:
        self.arrived += 1
        if self.arrived >= self.count:
            self._open.set()
        await self._open.wait()


class _Held(Offload):
    """An app's CPU pool whose every call first waits at a gate."""

    def __init__(self, inner: Offload, shared: Gate) -> None:
        self._inner = inner
        self._gate = shared

    async def __call__(self, function: Callable[[], T], *, size: int | None = None) -> T:
        await self._gate.arrive()
        return await self._inner(function, size=size)


def gate(app: FastAPI, shared: Gate) -> FastAPI:
    """``app`` with its CPU work held by ``shared``."""
    services = app.state.services
    app.state.services = dataclasses.replace(services, off_loop=_Held(services.off_loop, shared))
    return app


async def race(apis: list[httpx.AsyncClient], shared: Gate, delivery: str) -> list[int]:
    """Deliver one id to every app at once; ``shared`` holds each until all passed the check."""
    statuses = [0] * len(apis)

    async def deliver(index: int) -> None:
        try:
            response = await post(
                apis[index], batch(("a.sdl", CYLINDER)), headers={"x-github-delivery": delivery}
            )
            statuses[index] = response.status_code
        finally:
            shared.open()

    async with anyio.create_task_group() as group:
        for index in range(len(apis)):
            group.start_soon(deliver, index)
    return statuses
