"""The memory of spent webhook delivery ids, which makes a replay a 409.

A delivery id (``X-Animsdl-Delivery`` or ``X-GitHub-Delivery``) is **spent only by a delivery
answered 2xx**: GitHub redelivers a failed delivery with the same id, so an id spent before the
body was checked (a 400, a 422 from ``fail_on``, a 5xx) would lock the sender out for five
minutes. A replay of a spent id is refused before any work (``refuse_replay``); the id is spent
once the answer is ready (``spend``), with an atomic set-if-absent, so that of two concurrent
deliveries of one id exactly one is answered 2xx and the other gets the 409.

Where the ids live decides who shares them:

* ``RedisIds`` (``ANIMSDL_REDIS_URL``): every host behind one address, with ``SET key 1 NX EX``;
  Redis expires them. When Redis cannot be reached the webhook answers 503: accepting without
  the check would let a replay through.
* ``FolderIds`` (``ANIMSDL_STATE_DIR``, made by ``animsdl serve``): the workers of one host, one
  file per id, its age the file's modification time.
* ``MemoryIds``: one process (an app built without either, as in tests).

The stores are synchronous and run in worker threads: a Redis client used from threads is bound
to no event loop, and the folder's lock is a blocking ``flock``.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import math
import os
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Protocol

import anyio.to_thread
import redis
from redis.backoff import NoBackoff
from redis.retry import Retry

from ..settings import Settings
from .problems import ProblemError
from .signing import WINDOW_SECONDS

__all__ = ["Deliveries", "FolderIds", "MemoryIds", "RedisIds", "SpentIds", "StoreUnavailable"]

Clock = Callable[[], float]


class StoreUnavailable(Exception):
    """The store of spent ids cannot answer; the delivery must be refused, not waved through."""


class SpentIds(Protocol):
    """Delivery ids spent within the window."""

    def is_spent(self, delivery: str) -> bool:
        """Whether ``delivery`` was spent within the window."""
        ...

    def spend(self, delivery: str) -> bool:
        """Spend ``delivery`` atomically; False when it was already spent within the window."""
        ...

    def check(self) -> None:
        """Raise ``StoreUnavailable`` when the store cannot answer now (readiness)."""
        ...

    def close(self) -> None:
        """Release connections or handles."""
        ...


def _key(delivery: str) -> str:
    """A fixed-length name for any id, whatever characters the header carried."""
    return hashlib.sha256(delivery.encode()).hexdigest()


class MemoryIds:
    """Spent ids of one process."""

    def __init__(self, window: float = WINDOW_SECONDS, clock: Clock = time.time) -> None:
        self.window = window
        self.clock = clock
        self._spent: dict[str, float] = {}
        self._lock = threading.Lock()

    def is_spent(self, delivery: str) -> bool:
        with self._lock:
            when = self._spent.get(_key(delivery))
            return when is not None and self.clock() - when < self.window

    def spend(self, delivery: str) -> bool:
        now = self.clock()
        key = _key(delivery)
        with self._lock:
            self._spent = {k: t for k, t in self._spent.items() if now - t < self.window}
            if key in self._spent:
                return False
            self._spent[key] = now
            return True

    def check(self) -> None:
        """Memory always answers."""

    def close(self) -> None:
        self._spent.clear()


class FolderIds:
    """Spent ids in a folder the workers of one host share: one empty file per id.

    Spending takes an exclusive ``flock`` on ``.lock`` in the folder, so the check, the removal
    of expired ids and the creation are one step for every worker and thread (each call opens
    the lock file anew: ``flock`` excludes open files, not processes). Reading needs no lock.
    """

    LOCK = ".lock"

    def __init__(self, folder: str, window: float = WINDOW_SECONDS, clock: Clock = time.time) -> None:
        self.folder = Path(folder)
        self.window = window
        self.clock = clock
        self.folder.mkdir(parents=True, exist_ok=True)

    def is_spent(self, delivery: str) -> bool:
        try:
            return self._fresh(self.folder / _key(delivery), self.clock())
        except OSError as error:
            raise StoreUnavailable(f"the state folder cannot be read: {error.strerror}") from error

    def spend(self, delivery: str) -> bool:
        path = self.folder / _key(delivery)
        try:
            with self._locked():
                now = self.clock()
                if self._fresh(path, now):
                    return False
                self._prune(now)
                path.touch()
                os.utime(path, (now, now))  # the file's age is measured on the same clock
                return True
        except OSError as error:
            raise StoreUnavailable(f"the state folder cannot be written: {error.strerror}") from error

    def check(self) -> None:
        if not (self.folder.is_dir() and os.access(self.folder, os.W_OK | os.X_OK)):
            raise StoreUnavailable(f"the state folder {str(self.folder)!r} cannot be written")

    def close(self) -> None:
        """Nothing is held between calls."""

    @contextlib.contextmanager
    def _locked(self) -> Iterator[None]:
        with open(self.folder / self.LOCK, "a") as handle:
            fcntl.flock(handle, fcntl.LOCK_EX)
            yield  # closing the file releases the lock

    def _fresh(self, path: Path, now: float) -> bool:
        try:
            return now - path.stat().st_mtime < self.window
        except FileNotFoundError:
            return False

    def _prune(self, now: float) -> None:
        """Remove expired ids; called with the lock held, so no fresh id can be removed."""
        for entry in self.folder.iterdir():
            if entry.name != self.LOCK and not self._fresh(entry, now):
                entry.unlink(missing_ok=True)


class RedisIds:
    """Spent ids in Redis, shared by every host: ``SET <prefix><sha256> 1 NX EX <window>``.

    One retry without back-off replaces a pooled connection that Redis closed (a restart); beyond
    that a failure is the caller's 503, within ``timeout`` seconds, rather than a request left
    waiting on a dead server.
    """

    PREFIX = "animsdl:delivery:"

    def __init__(self, url: str, window: float = WINDOW_SECONDS, timeout: float = 2.0) -> None:
        self.seconds = max(1, math.ceil(window))
        self._client = redis.Redis.from_url(
            url,
            socket_timeout=timeout,
            socket_connect_timeout=timeout,
            retry=Retry(NoBackoff(), 1),
        )

    def is_spent(self, delivery: str) -> bool:
        try:
            return bool(self._client.exists(self.PREFIX + _key(delivery)))
        except redis.RedisError as error:
            raise StoreUnavailable(f"Redis cannot be reached ({type(error).__name__})") from error

    def spend(self, delivery: str) -> bool:
        try:
            return bool(self._client.set(self.PREFIX + _key(delivery), b"1", nx=True, ex=self.seconds))
        except redis.RedisError as error:
            raise StoreUnavailable(f"Redis cannot be reached ({type(error).__name__})") from error

    def check(self) -> None:
        try:
            self._client.ping()
        except redis.RedisError as error:
            raise StoreUnavailable(f"Redis cannot be reached ({type(error).__name__})") from error

    def close(self) -> None:
        self._client.close()


class Deliveries:
    """What the webhook route asks: refuse a replay before the work, spend after a 2xx answer."""

    def __init__(self, store: SpentIds) -> None:
        self.store = store

    @classmethod
    def from_settings(cls, settings: Settings) -> Deliveries:
        """Redis when ``ANIMSDL_REDIS_URL`` is set, else the state folder, else memory."""
        store: SpentIds
        if settings.redis_url:
            store = RedisIds(settings.redis_url, timeout=settings.redis_timeout)
        elif settings.state_dir:
            store = FolderIds(settings.state_dir)
        else:
            store = MemoryIds()
        return cls(store)

    async def refuse_replay(self, delivery: str | None) -> None:
        """A 409 when ``delivery`` was already spent; a 503 when that cannot be known."""
        if delivery is not None and await self._ask(self.store.is_spent, delivery):
            raise _replayed(delivery)

    async def spend(self, delivery: str | None) -> None:
        """Spend ``delivery`` for a 2xx answer; a 409 when a concurrent delivery spent it first."""
        if delivery is not None and not await self._ask(self.store.spend, delivery):
            raise _replayed(delivery)

    async def unready(self) -> str | None:
        """Why the store of spent ids cannot answer now (readiness), or None when it can: a host
        whose Redis is gone is taken out of the balancer rather than refusing every delivery."""
        try:
            await anyio.to_thread.run_sync(self.store.check)
        except StoreUnavailable as error:
            return f"the memory of spent delivery ids cannot be consulted: {error}"
        return None

    def close(self) -> None:
        self.store.close()

    @staticmethod
    async def _ask(question: Callable[[str], bool], delivery: str) -> bool:
        try:
            return await anyio.to_thread.run_sync(question, delivery)
        except StoreUnavailable as error:
            raise ProblemError(
                "unavailable", f"the memory of spent delivery ids cannot be consulted: {error}"
            ) from error


def _replayed(delivery: str) -> ProblemError:
    shown = delivery if len(delivery) <= 100 else delivery[:100] + "…"
    return ProblemError("replayed-delivery", f"delivery {shown!r} was already received")
