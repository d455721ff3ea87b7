"""Recently read files, by content: the same file sent again is answered from memory.

Reading is deterministic (the same bytes, name and limits give the same result), and CI systems
and the browser page send the same files again and again: the page sends each file to
``/v1/validate``, then ``/v1/parse`` and ``/v1/evaluate`` (several times for a big file's
batches of plots), and a file of 8 MB takes half a second of CPU to read each time. Every size is
kept, in an LRU bounded by a budget of bytes shared by the request threads, so that the file is
read once and its later requests start from its result.

Measuring the Python objects of a result would cost as much as reading it, so an entry is
charged ``held_estimate``: an upper bound of what a result holds, from the counts that make it
(bytes of text, hierarchy nodes, diagnostics; ``tests/test_operations_cache.py`` checks it
against ``tracemalloc`` on the shapes of files that cost most per byte). A result larger than the
whole budget is read and not kept. Results are read-only once made, so threads may share them.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict

from ..sdl.reading import Limits, Result, read

__all__ = ["DEFAULT_BUDGET", "ReadCache", "held_estimate"]

#: The budget of a cache made without one (bytes of results held).
DEFAULT_BUDGET = 256 << 20

#: What one result holds at most, per unit of what it is made of (measured with tracemalloc:
#: a generated 8 MB file holds 2.2 bytes per byte of text, a file of typed nodes about 600 bytes
#: per node, one of 10,000 diagnostics about 1.8 KB per diagnostic), with a margin.
_PER_TEXT_BYTE = 3
_PER_NODE = 800
_PER_DIAGNOSTIC = 2048
_PER_RESULT = 32 * 1024


def held_estimate(data: bytes, result: Result) -> int:
    """An upper bound of the bytes ``result`` (read from ``data``) holds."""
    nodes = len(result.document.hierarchy) if result.document is not None else 0
    return (
        _PER_RESULT
        + _PER_TEXT_BYTE * len(data)
        + _PER_NODE * nodes
        + _PER_DIAGNOSTIC * len(result.diagnostics)
    )


#: Pieces hashed with the GIL held: hashlib lets it go for a piece of 2048 bytes or more, and a
#: request thread that lets it go waits for it behind the event loop (up to the interpreter's
#: switch interval, 5 ms) for what hashes in a microsecond or two.
_PIECE = 2047


def _digest(data: bytes) -> bytes:
    """blake2b of ``data`` (20 bytes), hashed in pieces that keep the GIL."""
    digest = hashlib.blake2b(digest_size=20)
    view = memoryview(data)
    for start in range(0, len(data), _PIECE):
        digest.update(view[start : start + _PIECE])
    return digest.digest()


class ReadCache:
    """Results by (digest of the bytes, name, limits): at most ``max_entries`` of them, holding
    at most ``budget`` bytes (``held_estimate``), least recently used evicted first."""

    __slots__ = ("_entries", "_held", "_lock", "budget", "max_entries")

    def __init__(self, max_entries: int, budget: int = DEFAULT_BUDGET) -> None:
        self.max_entries = max_entries
        self.budget = budget
        #: Key -> (result, its estimated bytes), least recently used first.
        self._entries: OrderedDict[tuple[bytes, str, Limits], tuple[Result, int]] = OrderedDict()
        self._held = 0
        self._lock = threading.Lock()

    @property
    def held(self) -> int:
        """The estimated bytes of the results kept now."""
        return self._held

    def read(self, data: bytes, name: str, limits: Limits) -> Result:
        if self.max_entries <= 0 or self.budget <= 0:
            return read(data, name, limits)
        key = (_digest(data), name, limits)
        with self._lock:
            found = self._entries.get(key)
            if found is not None:
                self._entries.move_to_end(key)
                return found[0]
        result = read(data, name, limits)
        size = held_estimate(data, result)
        if size > self.budget:
            return result
        with self._lock:
            if key not in self._entries:
                self._entries[key] = (result, size)
                self._held += size
            while len(self._entries) > self.max_entries or self._held > self.budget:
                _, (_, dropped) = self._entries.popitem(last=False)
                self._held -= dropped
        return result
