"""The motion paths built recently, shared by the documents that have the same curve, within a
budget of memory rather than a number of entries.

Building a path's arc-length series costs milliseconds to tens of milliseconds, and the same
path is asked for again and again: X, Y and Z of one path are three channels, each evaluated
chunk by chunk, and a service answers the same file many times. What a path holds grows with
its pieces (a curve of 20,000 CVs: tens of MB, its inverse table built on first use included),
so a cache bounded by a count of entries would hold as much as that many of the largest paths
ever sent: a worker's memory set by its past requests. This one holds at most ``budget`` bytes
of paths (measured as they are when last used, tables included), evicting the least recently
used first, and always the path in use, whatever its size: that one is in proportion to the
input at hand.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable, Iterable
from enum import Enum

import numpy as np

from .paths import PathEvaluator

__all__ = ["PathCache", "held_bytes"]

#: Values that hold no array, skipped at once (most slots of a path hold one of these).
_PLAIN = (int, float, str, bytes, Enum)

#: Nesting followed through ``__slots__`` objects when a path's arrays are counted.
_DEPTH = 4


def held_bytes(value: object, depth: int = _DEPTH) -> int:
    """The bytes of the numpy arrays an object holds through its ``__slots__`` (and those of the
    objects in them, ``depth`` levels down): what a path costs, its lazily built tables included
    once built."""
    if isinstance(value, np.ndarray):
        return int(value.nbytes)
    if depth == 0 or value is None or isinstance(value, _PLAIN):
        return 0
    total = 0
    for slot in _slots(type(value)):
        total += held_bytes(getattr(value, slot, None), depth - 1)
    return total


_SLOTS: dict[type, tuple[str, ...]] = {}


def _slots(cls: type) -> tuple[str, ...]:
    """Every slot of a class, its bases' included (a path is measured twice: this is worked
    out once per class, not per object)."""
    found = _SLOTS.get(cls)
    if found is None:
        found = _SLOTS[cls] = tuple(slot for base in cls.__mro__ for slot in getattr(base, "__slots__", ()))
    return found


class PathCache:
    """Paths by key, least recently used evicted first past ``budget`` bytes (thread-safe)."""

    __slots__ = ("_budget", "_entries", "_last", "_lock", "_total")

    def __init__(self, budget: int) -> None:
        self._budget = budget
        #: Key -> (path, its bytes when last measured), least recently used first.
        self._entries: OrderedDict[Hashable, tuple[PathEvaluator, int]] = OrderedDict()
        self._total = 0
        #: The key returned last: its path may have built its tables since it was measured.
        self._last: Hashable | None = None
        self._lock = threading.Lock()

    @property
    def held(self) -> int:
        """The bytes of the paths kept, as last measured."""
        return self._total

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key: Hashable) -> bool:
        with self._lock:
            return key in self._entries

    def add(self, key: Hashable, path: PathEvaluator) -> int:
        """Keeps a path built ahead of its use (with others, ``build_paths``): measured now and
        evicted like any other, the path in use never. Returns its bytes (0 when one was kept
        for ``key`` already)."""
        with self._lock:
            if key in self._entries:
                return 0
            size = held_bytes(path)
            self._entries[key] = (path, size)
            self._total += size
            self._evict()
            return size

    def find(self, key: Hashable) -> PathEvaluator | None:
        """The path for ``key`` when it is kept (then the path in use), else None."""
        with self._lock:
            return self._find(key)

    def _find(self, key: Hashable) -> PathEvaluator | None:
        found = self._entries.get(key)
        if found is not None and key == self._last:
            # The path in use (the next chunk, the next axis): it is kept whatever its
            # size, so it is measured once another path is asked for, not at every call.
            return found[0]
        self._measure_last()
        found = self._entries.get(key)  # measuring the last may have evicted this one
        if found is not None:
            self._entries.move_to_end(key)
            self._last = key
            return found[0]
        return None

    def measure(self, keys: Iterable[Hashable]) -> int:
        """Measures again the kept paths of ``keys`` (used since they were measured: their
        tables may have been built) and evicts past the budget; returns the bytes they grew."""
        grown = 0
        with self._lock:
            for key in keys:
                entry = self._entries.get(key)
                if entry is not None:
                    size = held_bytes(entry[0])
                    grown += size - entry[1]
                    self._entries[key] = (entry[0], size)
            self._total += grown
            self._evict()
        return grown

    def discard(self, key: Hashable) -> int:
        """Lets the path of ``key`` go (never the path in use); returns the bytes it held."""
        with self._lock:
            entry = self._entries.get(key)
            if entry is None or key == self._last:
                return 0
            del self._entries[key]
            self._total -= entry[1]
            return entry[1]

    def get(self, key: Hashable, build: Callable[[], PathEvaluator]) -> PathEvaluator:
        """The path for ``key``, built by ``build`` when it is not kept."""
        with self._lock:
            found = self._find(key)
            if found is not None:
                return found
            measured = self._last
        path = build()
        with self._lock:
            if self._last != measured:  # another thread used a path meanwhile
                self._measure_last()
            if key not in self._entries:
                size = held_bytes(path)
                self._entries[key] = (path, size)
                self._total += size
            self._entries.move_to_end(key)
            self._last = key
            self._evict()
            return self._entries[key][0]

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()
            self._total = 0
            self._last = None

    def _measure_last(self) -> None:
        entry = self._entries.get(self._last) if self._last is not None else None
        if entry is not None:
            size = held_bytes(entry[0])
            self._total += size - entry[1]
            self._entries[self._last] = (entry[0], size)
        if self._total > self._budget:
            self._evict()

    def _evict(self) -> None:
        """Oldest first, never the path used last."""
        while self._total > self._budget and len(self._entries) > 1:
            key, (_, size) = next(iter(self._entries.items()))
            if key == self._last:
                # Older than paths built ahead of their use, but the one in use: kept.
                self._entries.move_to_end(key)
                continue
            del self._entries[key]
            self._total -= size
