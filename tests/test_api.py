"""The HTTP API, through httpx against the app."""

from __future__ import annotations

from collections.abc import AsyncIterator

import httpx
import pytest

from service.api.app import create_app

from .conftest import FIXTURES

pytestmark = pytest.mark.anyio


@pytest.fixture
def anyio_backend() -> str:
    return "asyncio"


@pytest.fixture
async def api() -> AsyncIterator[httpx.AsyncClient]:
    transport = httpx.ASGITransport(app=create_app())
    async with httpx.AsyncClient(transport=transport, base_url="http://animsdl.test") as client:
        yield client


async def test_healthz(api: httpx.AsyncClient) -> None:
    response = await api.get("/healthz")
    assert response.status_code == 200 and response.json() == {"status": "ok"}


async def test_validate_a_raw_body(api: httpx.AsyncClient) -> None:
    body = (FIXTURES / "invalid" / "ik-manual.sdl").read_bytes()
    response = await api.post("/v1/validate?filename=ik-manual.sdl", content=body, headers={"content-type": "text/plain"})
    assert response.status_code == 200
    report = response.json()
    assert report["valid"] is False
    assert [d["range"]["start"]["line"] for d in report["files"][0]["diagnostics"]] == [27, 29]
    assert report["files"][0]["path"] == "ik-manual.sdl"
