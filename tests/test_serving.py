"""How the server runs (``serving``): h11 on uvloop's event loop, no thread trip for a
dependency, and the start-up heap kept out of the garbage collector's full collections."""

from __future__ import annotations

import asyncio
import gc
import hashlib
import inspect
import os
import sys
import threading
import time
import uuid
from collections.abc import Callable
from typing import Any

import httpx
import pytest
from fastapi.dependencies.models import Dependant
from fastapi.routing import APIRoute

from animsdl.api import params, routing
from animsdl.api.routes import ROUTERS
from animsdl.app import YOUNG_COLLECTION, create_app
from animsdl.cli import main
from animsdl.operations.cache import _digest
from animsdl.settings import Settings

TEXT = {"content-type": "text/plain"}


def test_serve_runs_uvicorn_with_h11_and_uvloop(monkeypatch: pytest.MonkeyPatch) -> None:
    import uvicorn

    asked: dict[str, Any] = {}
    monkeypatch.setattr(uvicorn, "run", lambda app, **options: asked.update(options, app=app))
    assert main(["serve", "--port", "0", "--workers", "2"]) == 0
    assert (asked["http"], asked["loop"], asked["workers"]) == ("h11", "uvloop", 2)
    # A dependency: uvicorn finds it (it would fail to start otherwise).
    import uvloop  # noqa: F401


def _calls(dependant: Dependant) -> list[Any]:
    found, pending = [], [dependant]
    while pending:
        current = pending.pop()
        found += [d.call for d in current.dependencies]
        pending.extend(current.dependencies)
    return found


def test_no_api_dependency_is_a_plain_function() -> None:
    """FastAPI runs a plain ``def`` dependency in its thread pool: a trip there and back per
    request, each a wait for the GIL behind the CPU threads, for what costs a microsecond."""
    routes = [r for router in ROUTERS for r in router.routes if isinstance(r, APIRoute)]
    assert len(routes) > 5 and any(_calls(r.dependant) for r in routes)
    plain = {
        f"{route.path}: {getattr(call, '__qualname__', call)}"
        for route in routes
        for call in _calls(route.dependant)
        if not inspect.iscoroutinefunction(call)
    }
    assert not plain


def test_no_api_dependency_has_dependencies_of_its_own() -> None:
    """Each dependency FastAPI solves costs CPU on every request: the graph stays one level deep
    (a handler's dependencies read what they need from the request)."""
    routes = [r for router in ROUTERS for r in router.routes if isinstance(r, APIRoute)]
    nested = {
        f"{route.path}: {getattr(d.call, '__qualname__', d.call)}"
        for route in routes
        for d in route.dependant.dependencies
        if d.dependencies
    }
    assert any(route.dependant.dependencies for route in routes)
    assert not nested


def test_every_route_is_the_apps_route_class() -> None:
    """The single-valued query check and the direct call are the route class's: a route made
    by a plain ``APIRouter`` would have neither."""
    routes = [r for router in ROUTERS for r in router.routes if isinstance(r, APIRoute)]
    assert routes and all(isinstance(r, routing.Route) for r in routes)


def test_the_routes_called_directly_are_those_that_only_read_the_request() -> None:
    """Validate and parse (dependencies of the request alone, a ``Response`` answered) are called
    without FastAPI's dependency solving; healthz (a dict: FastAPI serialises it) is not."""
    routes = {r.path: r for router in ROUTERS for r in router.routes if isinstance(r, APIRoute)}
    for path in ("/v1/validate", "/v1/parse", "/v1/evaluate", "/v1/format"):
        plan = routing.lean_plan(routes[path].dependant, routes[path].body_field is not None)
        assert plan is not None, path
    assert routing.lean_plan(routes["/healthz"].dependant, False) is None
    assert routing.lean_plan(routes["/v1/rules"].dependant, False) is None


@pytest.fixture
def solved(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The requests FastAPI solved the dependencies of."""
    import fastapi.routing
    from fastapi.dependencies.utils import solve_dependencies as solve

    calls: list[Any] = []

    async def counted(**arguments: Any) -> Any:
        calls.append(arguments["dependant"].call)
        return await solve(**arguments)

    monkeypatch.setattr(fastapi.routing, "solve_dependencies", counted)
    return calls


@pytest.mark.anyio
async def test_a_validate_is_answered_without_solving_dependencies(
    api: httpx.AsyncClient, solved: list[Any]
) -> None:
    answer = await api.post("/v1/validate?format=text&filename=a.sdl", content=b"DEFINITION\n", headers=TEXT)
    assert answer.status_code == 200 and answer.text.startswith("a.sdl")
    assert solved == []
    assert (await api.get("/healthz")).status_code == 200
    assert len(solved) == 1


@pytest.mark.anyio
async def test_a_request_without_a_query_gets_the_defaults_worked_out_once(
    api: httpx.AsyncClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert (await api.post("/v1/validate", content=b"", headers=TEXT)).status_code == 200  # built
    from fastapi.dependencies.utils import request_params_to_args as validate

    validated: list[str] = []

    def counted(fields: Any, received: Any) -> Any:
        validated.append(str(received))
        return validate(fields, received)

    monkeypatch.setattr(routing, "request_params_to_args", counted)
    plain = await api.post("/v1/validate", content=b"DEFINITION\n", headers=TEXT)
    assert plain.status_code == 200 and plain.json()["files"][0]["path"] == "input.sdl"
    assert validated == []
    asked = await api.post("/v1/validate?format=text&filename=b.sdl", content=b"DEFINITION\n", headers=TEXT)
    assert asked.status_code == 200 and asked.text.startswith("b.sdl")
    assert validated == ["format=text&filename=b.sdl"]


@pytest.mark.anyio
async def test_an_invalid_parameter_is_answered_by_fastapi(api: httpx.AsyncClient, solved: list[Any]) -> None:
    """Its 422 comes from FastAPI's own handler: the same problem, after the same dependencies
    (a body over the limit is a 413 first, as before)."""
    answer = await api.post("/v1/validate?format=yaml", content=b"", headers=TEXT)
    assert answer.status_code == 422 and answer.headers["content-type"] == "application/problem+json"
    assert [e["loc"] for e in answer.json()["errors"]] == [["query", "format"]]
    assert len(solved) == 1


@pytest.mark.anyio
async def test_dependency_overrides_are_honoured() -> None:
    """While ``app.dependency_overrides`` is set, requests go through FastAPI's handler."""
    from animsdl.api import deps

    app = create_app(Settings())
    calls: list[str] = []

    async def deadline() -> None:
        calls.append("overridden")

    app.dependency_overrides[deps._deadline] = deadline
    transport = httpx.ASGITransport(app=app)
    async with (
        app.router.lifespan_context(app),
        httpx.AsyncClient(transport=transport, base_url="http://t") as client,
    ):
        assert (await client.post("/v1/validate", content=b"", headers=TEXT)).status_code == 200
    assert calls == ["overridden"]


@pytest.mark.anyio
async def test_a_routes_single_valued_names_are_found_once(
    api: httpx.AsyncClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    """When the route's handler is built (FastAPI builds an included router's at its first
    request), not on every request."""
    walks: list[Dependant] = []
    walk = routing.scalar_query_names

    def counted(dependant: Dependant) -> frozenset[str]:
        walks.append(dependant)
        return walk(dependant)

    monkeypatch.setattr(routing, "scalar_query_names", counted)
    seen = []
    for _ in range(3):
        answer = await api.post("/v1/validate?format=json&format=text", content=b"", headers=TEXT)
        assert answer.status_code == 422
        assert (await api.post("/v1/validate?format=json", content=b"", headers=TEXT)).status_code == 200
        seen.append(len(walks))
    assert seen[0] == seen[-1] and len({d.path for d in walks}) == len(walks)


def _reads_on(monkeypatch: pytest.MonkeyPatch, pause: float = 0.0) -> list[str]:
    """The name of the thread each file is read on (after ``pause`` seconds of sleep there)."""
    import time

    from animsdl.operations import cache
    from animsdl.sdl.reading import read

    threads: list[str] = []

    def recorded(*args: Any, **options: Any) -> Any:
        threads.append(threading.current_thread().name)
        time.sleep(pause)
        return read(*args, **options)

    monkeypatch.setattr(cache, "read", recorded)
    return threads


@pytest.mark.anyio
async def test_a_small_body_is_validated_on_the_event_loop_and_a_large_one_in_a_thread(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The trip to a CPU thread and back costs as much as reading a file of a few KB."""
    threads = _reads_on(monkeypatch)
    small = b"DEFINITION\nscalar a = 1;\n"
    large = small + b"// " + b"x" * 9000 + b"\n"
    loop = threading.current_thread().name
    for settings, expected in (
        (Settings(), [loop, "animsdl-cpu"]),
        (Settings(inline_bytes=0), ["animsdl-cpu"] * 2),
    ):
        threads.clear()
        app = create_app(settings)
        transport = httpx.ASGITransport(app=app)
        async with (
            app.router.lifespan_context(app),
            httpx.AsyncClient(transport=transport, base_url="http://t") as client,
        ):
            for body in (small, large):
                answer = await client.post("/v1/validate", content=body, headers=TEXT)
                assert answer.status_code == 200 and answer.json()["valid"]
        assert [name.rsplit("_", 1)[0] for name in threads] == expected


@pytest.mark.anyio
async def test_a_slow_read_on_the_loop_sends_the_next_ones_to_the_pool(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A small file full of errors may take tens of milliseconds: past the switch interval of CPU
    time, the loop stops lending itself to reads for a while (here 0 s after the first that overran)."""
    offload = params.Offload(1, inline_bytes=100)
    ran: list[str] = []

    def work(cpu: float) -> Callable[[], None]:
        def run() -> None:
            ran.append(threading.current_thread().name.rsplit("_", 1)[0])
            spent = time.thread_time() + cpu
            while time.thread_time() < spent:  # CPU time, not a sleep: the budget is CPU time
                pass

        return run

    here = threading.current_thread().name
    await offload(work(0), size=100)
    await offload(work(0), size=101)
    await offload(work(0), size=None)
    assert ran == [here, "animsdl-cpu", "animsdl-cpu"]
    ran.clear()
    await offload(work(0), size=10)  # a sleep costs no CPU time: the loop lends itself still
    await offload(lambda: time.sleep(2 * sys.getswitchinterval()), size=10)
    await offload(work(2 * sys.getswitchinterval()), size=10)
    await offload(work(0), size=10)
    assert ran == [here, here, "animsdl-cpu"]
    monkeypatch.setattr(params, "_INLINE_PAUSE", 0.0)
    offload = params.Offload(1, inline_bytes=100)
    await offload(work(2 * sys.getswitchinterval()), size=10)
    await offload(work(0), size=10)
    assert ran == [here, here, "animsdl-cpu", here, here]


@pytest.mark.anyio
async def test_a_read_on_the_loop_past_the_deadline_is_a_503(monkeypatch: pytest.MonkeyPatch) -> None:
    """It cannot be cancelled while it runs; its answer is the deadline's problem all the same."""
    threads = _reads_on(monkeypatch, pause=0.6)
    app = create_app(Settings(max_request_seconds=0.5))
    transport = httpx.ASGITransport(app=app)
    async with (
        app.router.lifespan_context(app),
        httpx.AsyncClient(transport=transport, base_url="http://t") as client,
    ):
        answer = await client.post("/v1/validate", content=b"DEFINITION\n", headers=TEXT)
    assert threads == [threading.current_thread().name]
    assert answer.status_code == 503 and answer.json()["type"].endswith("/deadline-exceeded")


def test_the_lifespan_freezes_the_start_up_heap_and_collects_less_often() -> None:
    before = gc.get_threshold()

    async def start() -> tuple[int, tuple[int, int, int]]:
        app = create_app(Settings(kernels="numpy"))
        async with app.router.lifespan_context(app):
            return gc.get_freeze_count(), gc.get_threshold()

    gc.unfreeze()
    assert gc.get_freeze_count() == 0
    frozen, thresholds = asyncio.run(start())
    assert frozen > 0
    assert thresholds == (YOUNG_COLLECTION, *before[1:]) and before[0] < YOUNG_COLLECTION
    # Undone at the end: a process that runs many apps (the tests) collects their garbage.
    assert gc.get_freeze_count() == 0 and gc.get_threshold() == before


@pytest.mark.anyio
async def test_a_request_id_is_made_without_the_os_random_source(
    api: httpx.AsyncClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``os.urandom`` lets the event loop's GIL go (a wait behind a request thread for it)."""

    def refused(size: int) -> bytes:
        raise AssertionError("os.urandom on the event loop")

    monkeypatch.setattr(os, "urandom", refused)
    ids = [(await api.get("/healthz")).headers["x-request-id"] for _ in range(3)]
    assert all(uuid.UUID(hex=i).version == 4 and uuid.UUID(hex=i).hex == i for i in ids)
    assert len(set(ids)) == 3


@pytest.mark.parametrize("size", [0, 1, 2046, 2047, 2048, 4094, 4095, 300_000])
def test_the_cache_key_is_blake2b_of_the_whole_file(size: int) -> None:
    data = (bytes(range(256)) * (size // 256 + 1))[:size]
    assert _digest(data) == hashlib.blake2b(data, digest_size=20).digest()
