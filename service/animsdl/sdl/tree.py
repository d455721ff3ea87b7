"""The shape of HIERARCHY as columns: one row of integers per brace block, in document order.

An empty ``{}`` is a meaningful placeholder (Alias matches objects by position), so a 16 MiB
file may hold eight million blocks; as objects they took over 500 bytes each. Here a block is
four 4-byte integers (where its braces are, its parent, how many rows its subtree spans), and
what a block says (a type statement, channels) is a body kept only for the blocks that say
something. A block's position among its siblings and its number of children follow from the
sizes (``position``, ``child_count``; ``rows`` works them out in one pass), and node ids (``0.2.0``) are
derived when asked for, never stored for every block.

The reader builds the columns while it reads (``open`` and ``close`` one block at a time, or
``append`` for the rows of a run of braces read at once); ``stack`` and ``open_counts`` are the
blocks still open and how many children each has so far.
"""

from __future__ import annotations

from array import array
from collections.abc import Iterator
from typing import Generic, TypeVar

import numpy as np

__all__ = ["Tree"]

B = TypeVar("B")


class Tree(Generic[B]):
    """Blocks in document (pre-)order: block ``i``'s subtree is rows ``i`` to ``i + sizes[i]``."""

    __slots__ = (
        "_indices",
        "_open_ids",
        "bodies",
        "ends",
        "open_counts",
        "parents",
        "sizes",
        "stack",
        "starts",
    )

    def __init__(self) -> None:
        #: Offsets of each block's ``{`` and one past its ``}`` (past its ``{`` when unclosed).
        self.starts = array("I")
        self.ends = array("I")
        #: The parent's row, -1 at the top.
        self.parents = array("i")
        #: Rows the subtree spans, the block's own included.
        self.sizes = array("I")
        #: What the blocks that hold statements say, by row.
        self.bodies: dict[int, B] = {}
        #: While reading: the rows of the blocks still open, outermost first.
        self.stack: list[int] = []
        #: While reading: the roots so far, then the children so far of each open block.
        self.open_counts: list[int] = [0]
        self._open_ids: list[str | None] = []
        #: Each block's position among its siblings, worked out when a node id is first asked for.
        self._indices = array("I")

    @property
    def node_count(self) -> int:
        return len(self.starts)

    @property
    def root_count(self) -> int:
        return self.open_counts[0]

    # -- building --------------------------------------------------------------------------

    def open(self, start: int) -> int:
        """A block whose ``{`` is at ``start``, inside the innermost open one; its row."""
        row = len(self.starts)
        stack = self.stack
        self.starts.append(start)
        self.ends.append(start + 1)
        self.parents.append(stack[-1] if stack else -1)
        self.sizes.append(1)
        self.open_counts[-1] += 1
        self.open_counts.append(0)
        stack.append(row)
        self._open_ids.append(None)
        return row

    def close(self, end: int | None = None) -> int:
        """Close the innermost open block (its ``}`` ends at ``end``; None: left unclosed)."""
        row = self.stack.pop()
        if end is not None:
            self.ends[row] = end
        self.sizes[row] = len(self.starts) - row
        self.open_counts.pop()
        self._open_ids.pop()
        return row

    def set_stack(self, stack: list[int], open_counts: list[int]) -> None:
        """The open blocks after rows were appended in bulk (their ids are worked out anew)."""
        kept = 0
        while kept < min(len(stack), len(self.stack)) and stack[kept] == self.stack[kept]:
            kept += 1
        self._open_ids = self._open_ids[:kept] + [None] * (len(stack) - kept)
        self.stack = stack
        self.open_counts = open_counts

    def open_id(self) -> str:
        """The id of the innermost open block (worked out from its ancestors' ids, kept)."""
        ids = self._open_ids
        known = len(ids) - 1
        while known >= 0 and ids[known] is None:
            known -= 1
        for level in range(known + 1, len(ids)):
            # The innermost open block at a level is the latest child of the one around it.
            index = self.open_counts[level] - 1
            ids[level] = f"{ids[level - 1]}.{index}" if level else str(index)
        last = ids[-1]
        assert last is not None
        return last

    # -- reading ---------------------------------------------------------------------------

    def position(self, row: int) -> int:
        """Block ``row``'s position among its siblings (among the roots at the top)."""
        indices = self._indices
        if len(indices) != len(self.starts):
            indices = self._indices = self._all_indices()
        return indices[row]

    def _all_indices(self) -> array[int]:
        sizes = self.sizes
        indices = array("I", bytes(4 * len(sizes)))
        following = [0]
        ends: list[int] = []
        for row in range(len(sizes)):
            while ends and row >= ends[-1]:
                ends.pop()
                following.pop()
            indices[row] = following[-1]
            following[-1] += 1
            size = sizes[row]
            if size > 1:
                ends.append(row + size)
                following.append(0)
        return indices

    def child_count(self, row: int) -> int:
        """Block ``row``'s number of children (the roots' for ``-1``)."""
        if row < 0:
            return self.root_count
        sizes = self.sizes
        child, end, count = row + 1, row + sizes[row], 0
        while child < end:
            count += 1
            child += sizes[child]
        return count

    def node_id(self, row: int) -> str:
        """The dotted path of child indices of block ``row`` (``0.2.0``)."""
        parts: list[str] = []
        while row >= 0:
            parts.append(str(self.position(row)))
            row = self.parents[row]
        return ".".join(reversed(parts))

    def id_characters_at_least(self) -> int:
        """A lower bound of the characters of every node id together, worked out without making
        one: an id at depth ``d`` is ``d + 1`` indices of a digit or more and ``d`` dots. A tower
        of empty blocks 900 deep is 1,800 bytes whose ids hold 810,000 characters: what a
        document model may write is bounded by this, not by the file's size. The depths add up
        to the sizes less one each (a block is an ancestor of the rest of its subtree), so the
        bound is a sum over the sizes, read in place."""
        spans = int(np.frombuffer(self.sizes, dtype=np.uint32).sum(dtype=np.int64))
        return 2 * spans - len(self.sizes)

    def depth(self, row: int) -> int:
        depth = 0
        row = self.parents[row]
        while row >= 0:
            depth += 1
            row = self.parents[row]
        return depth

    def children(self, row: int) -> Iterator[int]:
        """The rows of block ``row``'s children (``-1``: the roots), in order."""
        sizes = self.sizes
        child = row + 1
        end = row + sizes[row] if row >= 0 else len(sizes)
        while child < end:
            yield child
            child += sizes[child]

    def row(self, row: int) -> tuple[str, str | None, int, int, B | None]:
        """One node as the documents list it: id, parent id (None at the top), depth, number of
        children, body (None for a placeholder)."""
        own = self.node_id(row)
        parent = own.rpartition(".")[0] if self.parents[row] >= 0 else None
        return own, parent, own.count("."), self.child_count(row), self.bodies.get(row)

    def rows(self) -> Iterator[tuple[str, str | None, int, int, B | None]]:
        """Every ``row`` in document order, each id made from its parent's (no walk up)."""
        sizes, bodies = self.sizes, self.bodies
        ids: list[str] = []
        ends: list[int] = []
        following = [0]
        for row in range(len(sizes)):
            while ends and row >= ends[-1]:
                ends.pop()
                ids.pop()
                following.pop()
            index = following[-1]
            following[-1] = index + 1
            if ids:
                parent: str | None = ids[-1]
                own = f"{parent}.{index}"
            else:
                parent = None
                own = str(index)
            size = sizes[row]
            if size == 1:
                yield own, parent, len(ids), 0, bodies.get(row)
                continue
            end = row + size
            child, count = row + 1, 0
            while child < end:
                count += 1
                child += sizes[child]
            yield own, parent, len(ids), count, bodies.get(row)
            ids.append(own)
            ends.append(end)
            following.append(0)

    def ordered_bodies(self) -> list[B]:
        """The bodies in document order (a body may be made after its children's)."""
        return [self.bodies[row] for row in sorted(self.bodies)]
