"""Recently read files, by content: the same file checked again is answered from memory.

Reading is deterministic (the same bytes, name and limits give the same result), and CI systems
and the browser page send the same files again and again. Only small files are kept (their
results are small too), in a bounded LRU shared by the request threads. Results are read-only
once made, so threads may share them.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict

from ..sdl.reading import Limits, Result, read

__all__ = ["ReadCache"]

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
    __slots__ = ("_entries", "_lock", "max_entries", "max_file_bytes")

    def __init__(self, max_entries: int, max_file_bytes: int = 256 * 1024) -> None:
        self.max_entries = max_entries
        self.max_file_bytes = max_file_bytes
        self._entries: OrderedDict[tuple[bytes, str, Limits], Result] = OrderedDict()
        self._lock = threading.Lock()

    def read(self, data: bytes, name: str, limits: Limits) -> Result:
        if self.max_entries <= 0 or len(data) > self.max_file_bytes:
            return read(data, name, limits)
        key = (_digest(data), name, limits)
        with self._lock:
            found = self._entries.get(key)
            if found is not None:
                self._entries.move_to_end(key)
                return found
        result = read(data, name, limits)
        with self._lock:
            self._entries[key] = result
            while len(self._entries) > self.max_entries:
                self._entries.popitem(last=False)
        return result
