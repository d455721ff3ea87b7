"""The stores of spent delivery ids on one host: in memory and in a folder the workers share.

Their clocks are injected, so expiry is tested without waiting; the Redis store, shared by
hosts, is tested against a real server in ``test_redis.py``.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from pathlib import Path

import pytest

from animsdl.api.deliveries import Deliveries, FolderIds, MemoryIds, RedisIds, SpentIds
from animsdl.settings import Settings


class Clock:
    def __init__(self) -> None:
        self.now = 1_797_000_000.0

    def __call__(self) -> float:
        return self.now


Stores = Callable[[Clock], list[SpentIds]]


def _memory(clock: Clock) -> list[SpentIds]:
    store = MemoryIds(clock=clock)
    return [store, store]


@pytest.fixture(params=["memory", "folder"])
def stores(request: pytest.FixtureRequest, tmp_path: Path) -> Stores:
    """Two handles on one memory: the same object in memory, two workers on one folder."""
    if request.param == "memory":
        return _memory
    return lambda clock: [FolderIds(str(tmp_path / "state"), clock=clock) for _ in range(2)]


def test_an_id_is_spent_once_within_the_window(stores: Stores) -> None:
    clock = Clock()
    first, second = stores(clock)
    assert not first.is_spent("d-1") and not second.is_spent("d-1")
    assert first.spend("d-1")
    assert first.is_spent("d-1") and second.is_spent("d-1")
    assert not second.spend("d-1") and not first.spend("d-1")
    assert not second.is_spent("d-2") and second.spend("d-2")


def test_an_id_expires_after_the_window(stores: Stores) -> None:
    clock = Clock()
    first, second = stores(clock)
    assert first.spend("d-1")
    clock.now += 299
    assert second.is_spent("d-1") and not second.spend("d-1")
    clock.now += 1
    assert not second.is_spent("d-1")
    assert second.spend("d-1") and first.is_spent("d-1")


def test_ids_are_names_whatever_they_hold(stores: Stores) -> None:
    first, second = stores(Clock())
    odd = ["../../etc/passwd", "a/b", "", "x" * 10_000, "é\u0000\n", ".lock"]
    assert all(first.spend(d) for d in odd)
    assert all(second.is_spent(d) and not second.spend(d) for d in odd)


@pytest.mark.parametrize("kind", ["memory", "folder"])
def test_of_threads_spending_one_id_exactly_one_wins(kind: str, tmp_path: Path) -> None:
    """Every thread has passed the check before any spends (the barrier); one store each for the
    folder, as separate workers would have."""
    count = 8
    shared = MemoryIds()
    handles: list[SpentIds] = (
        [shared] * count if kind == "memory" else [FolderIds(str(tmp_path)) for _ in range(count)]
    )
    barrier = threading.Barrier(count)
    wins: list[bool] = []

    def deliver(store: SpentIds) -> None:
        fresh = not store.is_spent("race")
        barrier.wait()
        wins.append(fresh and store.spend("race"))

    threads = [threading.Thread(target=deliver, args=(handle,)) for handle in handles]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert sorted(wins) == [False] * (count - 1) + [True]


def test_the_folder_keeps_fresh_ids_and_drops_expired_ones(tmp_path: Path) -> None:
    clock = Clock()
    store = FolderIds(str(tmp_path), clock=clock)
    assert store.spend("old")
    clock.now += 200
    assert store.spend("young")
    clock.now += 150  # "old" is 350 s old, "young" 150 s
    assert store.spend("new")
    names = {p.name for p in tmp_path.iterdir()}
    assert len(names - {FolderIds.LOCK}) == 2  # "old" was removed while spending "new"
    assert store.is_spent("young") and not store.is_spent("old")


def test_the_store_follows_the_settings(tmp_path: Path) -> None:
    assert isinstance(Deliveries.from_settings(Settings()).store, MemoryIds)
    folder = Deliveries.from_settings(Settings(state_dir=str(tmp_path)))
    assert isinstance(folder.store, FolderIds) and folder.store.folder == tmp_path
    both = Deliveries.from_settings(Settings(state_dir=str(tmp_path), redis_url="redis://127.0.0.1:1/0"))
    assert isinstance(both.store, RedisIds)  # hosts share Redis; the folder serves one host only
    both.close()


def test_the_redis_settings_are_read_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ANIMSDL_REDIS_URL", "redis://cache.internal:6379/2")
    monkeypatch.setenv("ANIMSDL_REDIS_TIMEOUT", "0.5")
    settings = Settings()
    assert (settings.redis_url, settings.redis_timeout) == ("redis://cache.internal:6379/2", 0.5)
    assert Settings.model_fields["redis_timeout"].default == 2.0
    assert Settings.model_fields["redis_url"].default is None
