"""The fast path of HIERARCHY: a run of braces and white space read with numpy, not token by token.

A file of empty placeholder blocks (``{}`` a line, ``{}{}{}``, towers ``{{{...}}}``) is nothing
but such runs; read a token at a time it cost about 3 µs a brace. Here a run is cut into chunks
of ``_CHUNK`` characters and each chunk becomes rows of the ``Tree`` with a few array operations.
A ``}`` that closes nothing (SDL202) is read here too, its offset given to the caller to report
(a file of blocks with a stray ``}`` a line went token by token after each one, ~1.5 µs a
brace); where a ``{`` would be deeper than the limit (SDL208) the fast path stops before it and
the token-by-token reader takes over, so both give the same nodes and diagnostics
(``tests/test_braces.py`` compares them).

How: with each brace's depth known (a running sum floored at zero: a ``}`` at depth 0 closes
nothing and leaves the depth at 0), blocks at one depth open and close in turn,
so a ``}`` closes the latest ``{`` at its depth before it, and a block's parent is the latest
``{`` one level up; both are found by a binary search among the ``{`` sorted by depth and
position. A ``}`` with no such ``{`` in the chunk closes a block that was already open.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

from ..tree import Tree

__all__ = ["early_problem", "read_braces"]

#: Braces with only white space (as the lexer knows it) between them, ending at a brace.
_RUN = re.compile(r"[{}](?:[ \t\n\r\f\v]*+[{}])*+")
#: Shorter runs go token by token: the arrays' fixed cost would outweigh what they save.
MIN_RUN = 48
#: Characters of a run handled at once: bounds the temporary arrays (about 3 MB; no faster longer).
_CHUNK = 1 << 15
#: The first window of a run: a few times ``MIN_RUN``, what a problem brace early in it can waste.
_FIRST_WINDOW = 256
#: White space between two windows of a run.
_GAP = re.compile(r"[ \t\n\r\f\v]*+")
_OPEN, _CLOSE = ord("{"), ord("}")
_BRACES = ("{", "}")

Ints = npt.NDArray[np.int64]
#: Takes the offsets, in order, of the braces of a run that close nothing.
Strays = Callable[[list[int]], None]


def read_braces(
    tree: Tree[Any], src: str, start: int, max_depth: int, strays: Strays
) -> tuple[int, int] | None:
    """Read the run of braces at ``start`` into ``tree``, up to the first ``{`` too deep;
    ``strays`` gets the offsets of the ``}`` that close nothing, a window at a time.

    Returns where the last brace read ends and where reading goes on, or None when the run is
    too short to be worth it or its first brace is too deep.

    Work is in proportion to what is read: a brace too deep among the first ``MIN_RUN``
    characters is seen without looking further, and the run is matched a window at a time, the
    first ``_FIRST_WINDOW`` characters, each next one twice as long up to ``_CHUNK``, so a
    problem brace soon after the start costs no more than the window it is in.
    """
    if early_problem(src, start, len(tree.stack), max_depth):
        return None
    window = min(_FIRST_WINDOW, _CHUNK)
    match = _RUN.match(src, start, start + window)
    if match is None or match.end() - start < MIN_RUN:
        return None
    last_end = None
    chunk_start, chunk_end = start, match.end()
    while True:
        read, stop = _chunk(tree, src, chunk_start, chunk_end, max_depth, strays)
        if read is not None:
            last_end = read
        if stop is not None:
            return None if last_end is None else (last_end, stop)
        following = _GAP.match(src, chunk_end).end()  # type: ignore[union-attr] # matches always
        if src[following : following + 1] not in _BRACES:  # the run ended with this window
            break
        window = min(2 * window, _CHUNK)
        chunk_start = following
        chunk_end = _RUN.match(src, following, following + window).end()  # type: ignore[union-attr]
    return None if last_end is None else (last_end, chunk_end)


def early_problem(src: str, start: int, depth: int, max_depth: int) -> bool:
    """Whether a ``{`` among the first ``MIN_RUN`` characters of the run at ``start`` is too
    deep: then the arrays would read less than they cost, and the braces go token by token."""
    for char in src[start : start + MIN_RUN]:
        if char == "{":
            if depth >= max_depth:
                return True
            depth += 1
        elif char == "}" and depth:
            depth -= 1
    return False


def _chunk(
    tree: Tree[Any], src: str, base: int, end: int, max_depth: int, strays: Strays
) -> tuple[int | None, int | None]:
    """Rows for the braces in ``src[base:end]``: (end of the last brace read or None, where a
    ``{`` too deep stopped the run or None)."""
    text = np.frombuffer(src[base:end].encode("ascii"), np.uint8)
    positions: Ints = np.flatnonzero((text == _OPEN) | (text == _CLOSE)).astype(np.int64)
    if not len(positions):
        return None, None
    opening = text[positions] == _OPEN
    stack, open_counts = tree.stack, tree.open_counts
    outer = len(stack)
    step = np.where(opening, 1, -1)
    # The depth after each brace, floored at zero (a '}' at depth 0 closes nothing): the
    # running sum less the lowest it has reached below zero.
    running: Ints = outer + np.cumsum(step, dtype=np.int64)
    after = running - np.minimum(np.minimum.accumulate(running), 0)
    before = np.concatenate(([outer], after[:-1]))
    stop = None
    too_deep = np.flatnonzero(opening & (before >= max_depth))
    if len(too_deep):
        first = int(too_deep[0])
        stop = base + int(positions[first])
        if first == 0:
            return None, stop
        positions, opening, after, before = positions[:first], opening[:first], after[:first], before[:first]
    read = base + int(positions[-1]) + 1
    closing_nothing = ~opening & (before == 0)
    if closing_nothing.any():
        strays((base + positions[closing_nothing]).tolist())
        kept = ~closing_nothing
        positions, opening, after, before = positions[kept], opening[kept], after[kept], before[kept]
        if not len(positions):
            return read, stop
    # A block's depth: where its '{' starts, where its '}' leaves.
    level = np.where(opening, before, after)
    opens, open_level = positions[opening], level[opening]
    closing = ~opening
    closes, close_level = positions[closing], level[closing]
    count = len(opens)
    width = int(end - base) + 1
    order = np.lexsort((opens, open_level))
    keys = open_level[order] * width + opens[order]

    def latest(levels: Ints, at: Ints) -> Ints:
        """The rank of the latest '{' at each of ``levels`` before ``at`` in the chunk, or -1."""
        found = np.searchsorted(keys, levels * width + at) - 1
        clipped = np.maximum(found, 0)
        valid = (found >= 0) & (open_level[order[clipped]] == levels) if count else np.zeros(len(at), bool)
        return np.where(valid, order[clipped] if count else 0, -1)

    # Parents as keys: 0 the top, 1 + l the block open before the chunk at level l, then
    # 1 + outer + rank for a block of this chunk.
    parent_rank = latest(open_level - 1, opens)
    parent_key = np.where(parent_rank >= 0, 1 + outer + parent_rank, open_level)
    children = np.bincount(parent_key, minlength=1 + outer + count)
    held = np.array([*stack, -1], np.int64)
    rows = tree.node_count
    parents = np.where(
        parent_key > outer, rows + parent_key - 1 - outer, held[np.minimum(parent_key, outer) - 1]
    )
    del parent_rank, parent_key

    # Closing braces: a block of the chunk, or one that was open before it.
    opens_before = np.cumsum(opening)[closing]
    closed = latest(close_level, closes)
    ends = opens + 1
    sizes = np.ones(count, np.int64)
    inner = closed >= 0
    ends[closed[inner]] = closes[inner] + 1
    sizes[closed[inner]] = opens_before[inner] - closed[inner]
    for at, level_of, before_count in zip(
        closes[~inner].tolist(), close_level[~inner].tolist(), opens_before[~inner].tolist(), strict=True
    ):
        row = stack[level_of]
        tree.ends[row] = base + at + 1
        tree.sizes[row] = rows + before_count - row

    # Blocks still open after the chunk: those above the lowest level reached, then the latest
    # '{' at each level up to the final depth.
    depth = int(after[-1])
    lowest = min(outer, int(after.min()))
    kept_counts = [open_counts[0] + int(children[0])]
    kept_counts += [open_counts[level + 1] + int(children[level + 1]) for level in range(lowest)]
    new_levels = np.arange(lowest, depth, dtype=np.int64)
    still_open = latest(new_levels, np.full(len(new_levels), width, np.int64)).tolist()
    tree.set_stack(
        stack[:lowest] + [rows + rank for rank in still_open],
        kept_counts + [int(children[1 + outer + rank]) for rank in still_open],
    )
    _append(tree, base + opens, base + ends, parents, sizes)
    return read, stop


def _append(tree: Tree[Any], starts: Ints, ends: Ints, parents: Ints, sizes: Ints) -> None:
    tree.starts.frombytes(starts.astype(np.uint32).tobytes())
    tree.ends.frombytes(ends.astype(np.uint32).tobytes())
    tree.parents.frombytes(parents.astype(np.int32).tobytes())
    tree.sizes.frombytes(sizes.astype(np.uint32).tobytes())
