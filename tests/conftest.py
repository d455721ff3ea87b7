"""Shared test setup: fixture locations and the hypothesis profiles."""

from __future__ import annotations

import os
from collections.abc import AsyncIterator, Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from hypothesis import HealthCheck, settings

from animsdl.app import create_app
from animsdl.sdl.reading import Limits, Result, read
from animsdl.sdl.syntax import lexer
from animsdl.settings import Settings

from .node_tools import GltfValidator, validator_process

FIXTURES = Path(__file__).parent / "fixtures"

settings.register_profile(
    "default", deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture
def anyio_backend() -> str:
    """The async tests run on asyncio, as uvicorn serves the app."""
    return "asyncio"


@pytest.fixture
async def api() -> AsyncIterator[httpx.AsyncClient]:
    """The app with its lifespan run (ready, services made), called in process."""
    app = create_app(Settings())
    transport = httpx.ASGITransport(app=app)
    async with (
        app.router.lifespan_context(app),
        httpx.AsyncClient(transport=transport, base_url="http://animsdl.test") as client,
    ):
        yield client


@pytest.fixture(scope="session")
def gltf_validator() -> Iterator[GltfValidator]:
    """The Khronos glTF-Validator, installed and started once per session (``node_tools``)."""
    yield from validator_process()


@pytest.fixture
def fixture_bytes() -> FixtureReader:
    return FixtureReader()


class FixtureReader:
    def __call__(self, name: str) -> bytes:
        for folder in ("valid", "invalid"):
            path = FIXTURES / folder / name
            if path.exists():
                return path.read_bytes()
        raise FileNotFoundError(name)


def counted_scans(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Where the lexer scans a token from now on, one position a token (a test counts them)."""
    scanned: list[int] = []
    scan = lexer.scan

    def counted(src: str, pos: int) -> lexer.Token:
        scanned.append(pos)
        return scan(src, pos)

    monkeypatch.setattr(lexer, "scan", counted)
    return scanned


@pytest.fixture
def listing(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """The diagnostics each file a batch reads may list (``max_diagnostics``), by file name, as
    the batch asks for them from here on."""
    asked: dict[str, int] = {}

    def spied(data: bytes | str, path: str, limits: Limits, *args: Any, **kwargs: Any) -> Result:
        asked[os.path.basename(path)] = limits.max_diagnostics
        return read(data, path, limits, *args, **kwargs)

    monkeypatch.setattr("animsdl.sdl.batch.read", spied)
    return asked
