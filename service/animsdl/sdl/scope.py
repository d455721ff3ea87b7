"""What a file sees through its ``#include`` lines: other files' declarations, shared, not copied.

In a chain of files each including the next, every file sees every declaration below it; a copy
of them in each file would cost the square of the chain's length in memory (500 files of 4 KB
took 1.8 GB). Instead each file that others include is registered once in its batch's
``Library`` as ``Exports`` (its own declarations and what it sees itself), and a file's
``Visible`` declarations are a view over the ``Exports`` it includes, in include order. Memory
is then linear in the batch. A lookup goes through the library's index of names with the set of
files the view reaches (a bit set), so it costs about what a lookup in a copy would; only a name
declared in several reachable files walks the includes to find the one that stands (the first in
include order, depth first, as a copy made include by include would keep).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence

from .model import Declaration

__all__ = ["Exports", "Library", "Visible"]


class Library:
    """The files of one batch that others include, and an index of the names they declare.

    The index is made when a name is first looked up, not when a file is registered: a file
    that nothing includes (a batch of one, the last file of a chain) then costs no index entry
    per declaration (a 16 MiB file of scalars: about 35 bytes each). It is made file by file in
    the order they were registered, so what it says is what an index made at registration says.
    """

    __slots__ = ("_exports", "_first", "_indexed", "_more")

    def __init__(self) -> None:
        self._exports: list[Exports] = []
        #: Name -> the first file declaring it; ``_more`` the further ones (rare).
        self._first: dict[str, int] = {}
        self._more: dict[str, list[int]] = {}
        #: How many of the registered files the index covers.
        self._indexed = 0

    def export(self, own: Mapping[str, Declaration], seen: Visible) -> Exports:
        """Register a file read in full: ``own`` its declarations (no longer changed), ``seen``
        what it includes."""
        exports = Exports(self, len(self._exports), own, seen)
        self._exports.append(exports)
        return exports

    def candidates(self, name: str) -> list[Exports]:
        """The files declaring ``name``, in the order they were registered."""
        if self._indexed < len(self._exports):
            self._index()
        first = self._first.get(name)
        if first is None:
            return []
        return [self._exports[n] for n in (first, *self._more.get(name, ()))]

    def _index(self) -> None:
        first, more = self._first, self._more
        for exports in self._exports[self._indexed :]:
            number = exports.number
            for name in exports.own:
                if first.setdefault(name, number) != number:
                    more.setdefault(name, []).append(number)
        self._indexed = len(self._exports)


class Exports:
    """What one file brings to a file that includes it: what it sees, then its own declarations."""

    __slots__ = ("library", "number", "own", "seen")

    def __init__(self, library: Library, number: int, own: Mapping[str, Declaration], seen: Visible) -> None:
        self.library = library
        self.number = number
        self.own = own
        self.seen = seen


class Visible(Mapping[str, Declaration]):
    """The declarations brought in by a file's ``#include`` lines, read-only and shared."""

    __slots__ = ("_library", "_parts", "_reach")

    def __init__(self, parts: Sequence[Exports] = ()) -> None:
        self._parts: tuple[Exports, ...] = tuple(parts)
        self._library = self._parts[0].library if self._parts else None
        reach = 0
        for part in self._parts:
            if part.library is not self._library:
                raise ValueError("the files a file includes belong to one library")
            reach |= (1 << part.number) | part.seen._reach
        #: Bit ``n`` is set when the ``n``-th exported file is reachable from here.
        self._reach: int = reach

    def find(self, name: str) -> Declaration | None:
        """The declaration of ``name`` that stands, or None."""
        if self._library is None:
            return None
        reach = self._reach
        hits = [e for e in self._library.candidates(name) if reach >> e.number & 1]
        if len(hits) <= 1:
            return hits[0].own.get(name) if hits else None
        for own in self._walk():
            found = own.get(name)
            if found is not None:
                return found
        return None  # pragma: no cover - every hit is on the walk

    def __getitem__(self, name: str) -> Declaration:
        found = self.find(name)
        if found is None:
            raise KeyError(name)
        return found

    def get(self, name: str, default: object = None) -> Declaration | None:  # type: ignore[override]
        found = self.find(name)
        return found if found is not None else default  # type: ignore[return-value]

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and self.find(name) is not None

    def __iter__(self) -> Iterator[str]:
        seen: set[str] = set()
        for own in self._walk():
            for name in own:
                if name not in seen:
                    seen.add(name)
                    yield name

    def __len__(self) -> int:
        return sum(1 for _ in self)

    def _walk(self) -> Iterator[Mapping[str, Declaration]]:
        """Each reachable file's own declarations, in the order a copy would have taken them:
        each include depth first (what it sees before its own), each file once."""
        visited: set[int] = set()
        stack: list[Exports | Mapping[str, Declaration]] = list(reversed(self._parts))
        while stack:
            top = stack.pop()
            if not isinstance(top, Exports):
                yield top
                continue
            if top.number in visited:
                continue
            visited.add(top.number)
            stack.append(top.own)
            stack.extend(reversed(top.seen._parts))
