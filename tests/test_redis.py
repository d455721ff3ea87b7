"""Delivery ids shared by several hosts through a real Redis (``ANIMSDL_REDIS_URL``).

Each "host" is an app of its own, with its own state folder, so a replay refused by the other
one can only have been refused through Redis. The server is started here on a free loopback port
(``redis_server``); without ``redis-server`` these tests skip unless ``ANIMSDL_REQUIRE_REDIS`` is
set.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import AsyncIterator, Iterator
from contextlib import ExitStack, asynccontextmanager
from pathlib import Path

import httpx
import pytest
import redis

from animsdl.api.deliveries import RedisIds
from animsdl.api.signing import sign
from animsdl.app import create_app
from animsdl.settings import Settings

from .redis_server import running_redis
from .server import free_port, running_server
from .signed import CYLINDER, IK_MANUAL, SECRET, Gate, batch, client, gate, post, problem, race

pytestmark = [pytest.mark.anyio, pytest.mark.redis]


@pytest.fixture(scope="module")
def redis_url() -> Iterator[str]:
    with running_redis() as url:
        yield url


@pytest.fixture
def direct(redis_url: str) -> Iterator[redis.Redis]:
    """A plain client on the test server, emptied before each test."""
    connection = redis.Redis.from_url(redis_url)
    connection.flushdb()
    yield connection
    connection.close()


@asynccontextmanager
async def host(
    folder: Path, shared: Gate | None = None, **settings: object
) -> AsyncIterator[httpx.AsyncClient]:
    """One host of several: an app with its own state folder, and its Redis client closed after."""
    app = create_app(Settings(webhook_secret=SECRET, state_dir=str(folder), **settings))
    if shared is not None:
        gate(app, shared)
    try:
        async with client(app) as api:
            yield api
    finally:
        app.state.services.deliveries.close()


def test_spending_is_set_if_absent_with_the_window_as_expiry(redis_url: str, direct: redis.Redis) -> None:
    one, other = RedisIds(redis_url), RedisIds(redis_url)
    try:
        assert not one.is_spent("d-1") and one.spend("d-1")
        key = RedisIds.PREFIX + hashlib.sha256(b"d-1").hexdigest()
        assert direct.get(key) == b"1"
        assert 0 < direct.ttl(key) <= 300
        assert other.is_spent("d-1") and not other.spend("d-1") and not one.spend("d-1")
        assert 0 < direct.ttl(key) <= 300  # a refused spend does not extend the window
        assert other.spend("d-2") and direct.dbsize() == 2
    finally:
        one.close()
        other.close()


def test_an_id_expires_after_its_window(redis_url: str, direct: redis.Redis) -> None:
    """Redis itself expires the id: polled until it has, with no assertion on how long it took."""
    short, other = RedisIds(redis_url, window=1), RedisIds(redis_url, window=1)
    try:
        assert short.spend("brief")
        key = RedisIds.PREFIX + hashlib.sha256(b"brief").hexdigest()
        assert direct.ttl(key) != -1  # -1: no expiry at all (-2: already gone)
        deadline = time.monotonic() + 120  # only a broken expiry gets near this
        while other.is_spent("brief"):
            assert time.monotonic() < deadline, "the id never expired"
            time.sleep(0.1)
        assert other.spend("brief") and not short.spend("brief")
    finally:
        short.close()
        other.close()


async def test_two_hosts_refuse_a_replay_sent_to_the_other(
    tmp_path: Path, redis_url: str, direct: redis.Redis
) -> None:
    async with host(tmp_path / "a", redis_url=redis_url) as a, host(tmp_path / "b", redis_url=redis_url) as b:
        body = batch(("a.sdl", CYLINDER))
        headers = {"x-github-delivery": "72d3162e-cc78-11e3-81ab-4c9367dc0958"}
        assert (await post(a, body, headers=headers)).status_code == 200
        problem(await post(b, body, headers=headers), 409, "replayed-delivery")
        problem(await post(a, body, headers=headers), 409, "replayed-delivery")
        # Rejected by one host, the delivery is sent again to the other and spent there.
        again = {"x-github-delivery": "second"}
        failing = await post(b, batch(("ik.sdl", IK_MANUAL)), query="?fail_on=error", headers=again)
        assert failing.status_code == 422
        assert (await post(a, body, query="?fail_on=error", headers=again)).status_code == 200
        problem(await post(b, body, headers=again), 409, "replayed-delivery")
    assert not any(tmp_path.rglob("*"))  # nothing went to the hosts' state folders


async def test_of_concurrent_deliveries_to_two_hosts_exactly_one_succeeds(
    tmp_path: Path, redis_url: str, direct: redis.Redis
) -> None:
    shared = Gate(2)
    async with (
        host(tmp_path / "a", shared, redis_url=redis_url) as a,
        host(tmp_path / "b", shared, redis_url=redis_url) as b,
    ):
        statuses = await race([a, b], shared, "at-once")
    assert shared.arrived == 2  # both passed the replay check; SET NX decided
    assert sorted(statuses) == [200, 409]


async def test_an_unreachable_redis_is_a_503_never_an_accept(tmp_path: Path) -> None:
    nowhere = f"redis://:hunter2@127.0.0.1:{free_port()}/0"  # nothing listens there
    async with host(tmp_path, redis_url=nowhere, redis_timeout=5) as api:
        body = batch(("a.sdl", CYLINDER))
        response = await post(api, body, headers={"x-animsdl-delivery": "d-1"})
        detail = problem(response, 503, "unavailable")
        assert "hunter2" not in response.text and "cannot be consulted" in detail
        assert (await post(api, body)).status_code == 200  # without an id there is nothing to look up


async def test_redis_going_away_is_a_503_and_nothing_is_spent(tmp_path: Path) -> None:
    """The host's pooled connection dies with the server: the retry finds nothing, and the
    delivery is refused rather than accepted unchecked."""
    with ExitStack() as stack:
        url = stack.enter_context(running_redis())
        async with host(tmp_path, redis_url=url) as api:
            body = batch(("a.sdl", CYLINDER))
            assert (await post(api, body, headers={"x-animsdl-delivery": "before"})).status_code == 200
            stack.close()  # the server stops
            response = await post(api, body, headers={"x-animsdl-delivery": "after"})
            assert "cannot be consulted" in problem(response, 503, "unavailable")
            problem(await post(api, body, headers={"x-animsdl-delivery": "before"}), 503, "unavailable")


@pytest.mark.server
def test_two_served_hosts_share_spent_ids(redis_url: str, direct: redis.Redis) -> None:
    """Two real ``animsdl serve`` processes, each with its own state folder, configured only by
    the environment as hosts behind a load balancer would be."""
    env = {"ANIMSDL_REDIS_URL": redis_url, "ANIMSDL_WEBHOOK_SECRET": SECRET}
    body = batch(("a.sdl", CYLINDER))
    headers = {
        "content-type": "application/json",
        "x-animsdl-delivery": "served",
        "x-animsdl-signature-256": sign(SECRET, body),
    }
    with running_server(env=env) as first, running_server(env=env, workers=2) as second:
        assert (
            httpx.post(f"{first}/v1/webhooks/ci", content=body, headers=headers, timeout=60).status_code
            == 200
        )
        replay = httpx.post(f"{second}/v1/webhooks/ci", content=body, headers=headers, timeout=60)
        assert replay.status_code == 409 and replay.json()["type"] == "/problems/replayed-delivery"
    assert direct.dbsize() == 1


async def test_the_redis_connection_is_closed_when_the_app_stops(
    tmp_path: Path, redis_url: str, direct: redis.Redis
) -> None:
    app = create_app(Settings(webhook_secret=SECRET, state_dir=str(tmp_path), redis_url=redis_url))
    before = len(direct.client_list())
    async with app.router.lifespan_context(app):
        assert app.state.services.deliveries.store.is_spent("some-delivery") is False
        assert len(direct.client_list()) == before + 1
    assert len(direct.client_list()) == before


async def test_readiness_follows_redis(tmp_path: Path) -> None:
    """A host whose Redis is gone is not ready (503 on /readyz, so a balancer stops sending it
    deliveries); liveness is not Redis's business."""
    with ExitStack() as stack:
        url = stack.enter_context(running_redis())
        app = create_app(Settings(webhook_secret=SECRET, state_dir=str(tmp_path), redis_url=url))
        async with app.router.lifespan_context(app), client(app) as api:
            assert (await api.get("/readyz")).json() == {"status": "ready"}
            stack.close()  # the server stops
            response = await api.get("/readyz")
            assert "Redis cannot be reached" in problem(response, 503, "unavailable")
            assert (await api.get("/healthz")).status_code == 200
