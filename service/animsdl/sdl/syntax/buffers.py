"""The fast path of bulk lists: runs of plainly written vertices, CVs and knots, converted in bulk.

Files are mostly long lists of numbers. For each list a regular expression recognises a run of
items written the plain way Alias writes them (numbers, known keywords, no comments or
expressions). Such runs are only located while parsing; once the whole file is read their text
is converted in large batches with numpy (``Buffers.finish``), so thousands of short curves cost
a few array operations, not thousands. Anything the expression does not match is read by the
precise parser, one item, and the fast path is tried again on the next item: the result and the
diagnostics are the same either way, only the speed differs.

Every list yields one row per item, in file order: an item with a syntax error becomes a row of
NaN, so row ``i`` is always the ``i``-th item of the text and a check can point at it.
"""

from __future__ import annotations

import array
import itertools
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model import TANGENT_WORDS, FloatArray, IntArray, Item
from . import bulk

__all__ = [
    "BLANK_PUNCTUATION",
    "CV_ARGUMENTS",
    "CV_ITEM",
    "FINITE_NUMBER",
    "KNOT_ITEM",
    "VERTEX_ARGUMENTS",
    "VERTEX_ITEM",
    "Assign",
    "Buffers",
    "Layout",
    "Part",
    "run_pattern",
]

#: Items per fast match, and characters per conversion batch: bound the transient memory; plain
#: parameter curves matched by one call of the compiled loop.
_CHUNK = bulk.CHUNK
_BATCH = 1 << 22
_CURVES = 256

# Possessive quantifiers (``*+``): these patterns never need to backtrack, and telling the
# regular-expression engine so makes the fast path almost twice as fast. Integer parts of at most
# 200 digits and exponents of at most 2 digits cannot overflow a double, nor can one digit before
# the point with an exponent up to 307 (as ``repr`` writes 1.5e+300), nor any negative exponent of
# up to 3 digits (it underflows at worst), so a fast-read number is always finite (a larger one is
# read precisely and reported, SDL104). The digits after the
# integer part are only read after a '.': without one they would lengthen the integer part.
_WS = r"[ \t\n\r\f\v]*+"
# Every number and keyword is followed by a ',' or ')' in these patterns, which rejects "1.2.3" or
# "TAN_FLATTER" without a look-ahead of their own.
_NUM = (
    r"-?+(?:(?:[0-9]{1,200}+(?:\.[0-9]*+)?+|\.[0-9]++)(?:[eE](?:-[0-9]{1,3}+|\+?+[0-9]{1,2}+))?+"
    r"|[0-9](?:\.[0-9]*+)?+[eE]\+?+(?:[12][0-9]{2}|30[0-7]))"
)
#: A plainly written number that is always finite (what the fast paths read without the lexer).
FINITE_NUMBER = _NUM
_TAN = r"TAN_(?:SMOOTH|LINEAR|FLAT|STEP|SLOW|INOUT|IN_OUT|FAST|FIXED)"
#: A fast-matched run is split into its words and numbers by blanking its punctuation.
BLANK_PUNCTUATION = str.maketrans("(),", "   ")


def _tokens(*parts: str) -> str:
    return _WS.join(parts)


# The item patterns read as the items are written, one token a word.
# fmt: off
VERTEX_ARGUMENTS = _tokens(
    r"\(", _NUM, ",", _NUM, ",", _TAN, ",", r"\(", _NUM, ",", _NUM,
    r"\)", ",", _TAN, ",", r"\(", _NUM, ",", _NUM, r"\)", r"\)",
)
# fmt: on
VERTEX_ITEM = _tokens(r"(?:parameter_vertex|pv)", VERTEX_ARGUMENTS)
#: A bare knot must be followed by its separator: ``1+2`` is an expression, read precisely.
KNOT_ITEM = _NUM + f"(?={_WS}[,)])"
CV_ARGUMENTS = _tokens(r"\(", r"\(", _NUM, ",", _NUM, ",", _NUM, r"\)", ",", _NUM, r"\)")
CV_ITEM = _tokens(r"cv", CV_ARGUMENTS)


def run_pattern(item: str) -> re.Pattern[str]:
    return re.compile(f"{item}(?:{_WS},{_WS}{item}){{0,{_CHUNK - 1}}}")


@dataclass(frozen=True, slots=True)
class Layout:
    """How the items of one kind of list are written, for the fast path and its conversion."""

    label: str
    #: Once its punctuation is blanked, an item is ``stride`` words: ``cv((1, 2, 3), 1)`` reads
    #: ``cv 1 2 3 1``, 5 words with the numbers at 1 to 4. Numbers and keywords are kept in the
    #: order the item writes them.
    stride: int
    number_columns: tuple[int, ...]
    word_columns: tuple[int, ...]
    fast: re.Pattern[str]
    #: How many items a fast-matched run holds, counted in its text.
    count: Callable[[str, int, int], int]
    #: The item as the compiled loop knows it (``bulk.VERTEX``, ``CV``, ``KNOT``).
    kind: int

    @property
    def width(self) -> int:
        return len(self.number_columns)

    @property
    def words(self) -> int:
        return len(self.word_columns)


#: What receives a list's rows once the file is read: ``assign(target, numbers, words)``.
Assign = Callable[[Any, FloatArray, IntArray], None]

#: What a kind's runs hold until converted: shared and read-only (two arrays a kind, three kinds
#: a file, were a tenth of the buffers' cost for a small file).
_NO_ROWS, _NO_WORD_ROWS = np.zeros((0, 0)), np.zeros((0, 0), np.int8)
_NO_ROWS.flags.writeable = _NO_WORD_ROWS.flags.writeable = False
#: The compiled loop's tables until a file's first list needs them (``Buffers._room``).
_NO_HANDED, _NO_TABLE = np.empty((0, 3), np.int64), np.empty((0, bulk.CURVE_COLUMNS), np.int64)
_NO_HANDED.flags.writeable = _NO_TABLE.flags.writeable = False


@dataclass(slots=True)
class _Runs:
    """The fast-matched runs of one kind of list, converted together."""

    spec: Layout
    spans: list[tuple[int, int]] = field(default_factory=list)
    counts: list[int] = field(default_factory=list)
    numbers: FloatArray = field(default_factory=itertools.repeat(_NO_ROWS).__next__)
    words: IntArray = field(default_factory=itertools.repeat(_NO_WORD_ROWS).__next__)
    offsets: list[int] = field(default_factory=list)
    #: The compiled loop's rows, item after item (``numbers`` and ``words`` once finished), and
    #: how many of them belong to kept runs.
    rows: FloatArray | None = None
    kinds: IntArray | None = None
    used: int = 0
    #: ``numbers`` and ``words`` are ``(items, width)`` (the loop's rows), not column-major.
    by_rows: bool = False
    #: The items read precisely, row after row (numbers, then words), into one array each once
    #: finished: a list of one broken vertex in each of thousands of curves made two arrays a
    #: curve (two calls, and about 270 bytes kept, six times the curve's text).
    held_numbers: array.array[float] = field(default_factory=lambda: array.array("d"))
    held_words: array.array[int] = field(default_factory=lambda: array.array("b"))
    held: tuple[FloatArray, IntArray] | None = None

    def add(self, start: int, end: int, count: int) -> int:
        self.spans.append((start, end))
        self.counts.append(count)
        return len(self.spans) - 1

    def room(self, most: int) -> tuple[FloatArray, IntArray]:
        """The rows with space for a run of ``most`` items after the kept ones."""
        rows, kinds = self.rows, self.kinds
        if rows is None or kinds is None or len(rows) < (self.used + most) * self.spec.width:
            width, words = self.spec.width, self.spec.words
            capacity = max(self.used + most, 0 if rows is None else 2 * len(rows) // width)
            grown, grown_kinds = np.empty(capacity * width), np.empty(capacity * words, np.int8)
            if rows is not None and kinds is not None:
                grown[: len(rows)] = rows
                grown_kinds[: len(kinds)] = kinds
            self.rows, self.kinds = rows, kinds = grown, grown_kinds
        return rows, kinds

    def convert(self, src: str) -> None:
        """Numbers as ``(width, items)`` and keywords as ``(words, items)``, column-major (the
        loop's as ``(items, width)`` rows: ``by_rows``)."""
        spec = self.spec
        self.offsets = [0, *itertools.accumulate(self.counts)]
        if self.rows is not None and self.kinds is not None:
            used = self.used
            self.numbers = self.rows[: used * spec.width].copy().reshape(used, spec.width)
            self.words = self.kinds[: used * spec.words].copy().reshape(used, spec.words)
            self.by_rows = True
            return
        number_blocks: list[FloatArray] = []
        word_blocks: list[IntArray] = []
        batch: list[str] = []
        size = 0
        for index, (start, end) in enumerate(self.spans):
            batch.append(src[start:end])
            size += end - start
            if size >= _BATCH or index == len(self.spans) - 1:
                parts = " ".join(batch).translate(BLANK_PUNCTUATION).split()
                stride = spec.stride
                items = len(parts) // stride
                number_blocks.append(
                    np.array([parts[c::stride] for c in spec.number_columns], dtype=np.float64)
                )
                kinds = [[TANGENT_WORDS[w] for w in parts[c::stride]] for c in spec.word_columns]
                word_blocks.append(np.array(kinds, dtype=np.int8).reshape(spec.words, items))
                batch.clear()
                size = 0
        self.numbers = number_blocks[0] if len(number_blocks) == 1 else np.concatenate(number_blocks, axis=1)
        self.words = word_blocks[0] if len(word_blocks) == 1 else np.concatenate(word_blocks, axis=1)

    def hold(self, numbers: list[float], words: list[int]) -> tuple[int, int]:
        """Keep rows read precisely: where they start among the held rows, and how many."""
        first = len(self.held_numbers) // self.spec.width
        self.held_numbers.extend(numbers)
        self.held_words.extend(words)
        return first, len(numbers) // self.spec.width

    def convert_held(self) -> None:
        """The held rows as ``(rows, width)`` and ``(rows, words)`` arrays over their buffers."""
        rows = len(self.held_numbers) // self.spec.width
        numbers = np.frombuffer(self.held_numbers, np.float64).reshape(rows, self.spec.width)
        words = np.frombuffer(self.held_words, np.int8).reshape(rows, self.spec.words)
        self.held = numbers, words

    def part(self, part: Part) -> tuple[FloatArray, IntArray]:
        """A list's part: a fast run by its index, or rows read precisely."""
        if isinstance(part, int):
            return self.block(part)
        assert self.held is not None
        first, rows = part
        return self.held[0][first : first + rows], self.held[1][first : first + rows]

    def block(self, index: int) -> tuple[FloatArray, IntArray]:
        start, end = self.offsets[index], self.offsets[index + 1]
        if self.by_rows:  # the same rows as the columns' transposed, one operation less each
            return self.numbers[start:end], self.words[start:end]
        return self.numbers[:, start:end].T, self.words[:, start:end].T


@dataclass(slots=True)
class _Named:
    """Rows of named items of one kind that a fast path read, assigned once the file is read."""

    spec: Layout
    items: list[Item] = field(default_factory=list)
    numbers: array.array[float] = field(default_factory=lambda: array.array("d"))
    words: array.array[int] = field(default_factory=lambda: array.array("b"))

    def assign(self) -> None:
        """Each item's row that of one array of its kind (its words too, if it has any)."""
        width, count = self.spec.width, len(self.items)
        numbers = np.frombuffer(self.numbers, np.float64).reshape(count, width)
        words = np.frombuffer(self.words, np.int8).reshape(count, self.spec.words)
        for row, item in enumerate(self.items):
            item.hold(numbers, words, row)


#: A list's content in file order: fast runs (by index) and precisely read rows (the first
#: among the rows its kind holds, and how many).
Part = int | tuple[int, int]


class Buffers:
    """Everything the fast path located in one parse; ``finish`` converts and assigns it.

    A run is matched (``match``), then kept (``keep``) if what follows it is right too. With the
    compiled loop in use (``bulk.warm_up``), matching a run converts it; otherwise the regular
    expression matches it and ``finish`` converts every kept run at once.
    """

    __slots__ = (
        "_bytes",
        "_handed",
        "_lists",
        "_missed",
        "_named",
        "_runs",
        "_scanner",
        "_src",
        "_staged",
        "_table",
    )

    def __init__(self, src: str) -> None:
        self._src = src
        self._runs: dict[str, _Runs] = {}
        self._lists: list[tuple[Layout, Part | list[Part], Assign, object]] = []
        self._named: dict[str, _Named] = {}
        self._scanner = bulk.active()
        self._bytes: np.ndarray | None = None
        #: Numbers of the matched run that ``float`` converts, by offset: ``(row index, start, end)``.
        self._handed = _NO_HANDED
        self._staged = 0
        self._table = _NO_TABLE
        #: Where the last ``match`` found no item, and of which kind: a fast path that gives up
        #: at a list's first item leaves it to the precise path, which tries the same match
        #: there first (a compiled call for nothing, a tenth of a broken one-vertex curve).
        self._missed: tuple[int, Layout | None] = (-1, None)

    def runs(self, spec: Layout) -> _Runs:
        found = self._runs.get(spec.label)
        if found is None:
            found = self._runs[spec.label] = _Runs(spec)
        return found

    def match(self, spec: Layout, pos: int) -> tuple[int, int]:
        """``(end, items)`` of the run of plain items at ``pos`` (no items: ``(pos, 0)``)."""
        missed_at, missed = self._missed
        if missed_at == pos and missed is spec:
            return pos, 0
        src = self._src
        if self._scanner is None:
            found = spec.fast.match(src, pos)
            end, count = (pos, 0) if found is None else (found.end(), spec.count(src, pos, found.end()))
        else:
            runs = self._room(spec)
            most = bulk.most(spec.kind, len(src) - pos)
            rows, kinds = runs.room(most)
            end, count, self._staged = self._scanner.run(
                self._bytes, pos, spec.kind, most, rows, kinds, self._handed, runs.used, 0
            )
        if not count:
            self._missed = pos, spec
        return end, count

    def curves(self, spec: Layout, pos: int) -> list[list[int]]:
        """Parameter curves written plainly one after another from ``pos`` (only blanks between
        them), matched and kept at once by the compiled loop: a row of ``bulk.CURVE_COLUMNS``
        each, with the index of its run of vertices (``spec``'s) appended; none without the loop."""
        if self._scanner is None:
            return []
        runs = self._room(spec)
        rows, kinds = runs.room(bulk.most(spec.kind, len(self._src) - pos))
        count, self._staged = self._scanner.curves(
            self._bytes, pos, rows, kinds, self._handed, runs.used, self._table
        )
        found: list[list[int]] = self._table[:count].tolist()
        self._hand_back(runs)
        for row in found:
            row.append(runs.add(row[6], row[7], row[8]))
            runs.used += row[8]
        return found

    def keep(self, spec: Layout, start: int, end: int, count: int) -> int:
        """Keep the run ``match`` just found: its index among the runs of its kind."""
        runs = self.runs(spec)
        index = runs.add(start, end, count)
        if self._scanner is not None:
            self._hand_back(runs)
            runs.used += count
        return index

    def _room(self, spec: Layout) -> _Runs:
        """The runs of ``spec``'s kind, the text's bytes and the tables the loop fills made."""
        if self._bytes is None:
            self._bytes = bulk.text_bytes(self._src)
            length = len(self._src)
            handed = max(width * bulk.most(kind, length) for kind, width in enumerate(bulk.WIDTHS))
            self._handed = np.empty((handed, 3), np.int64)
            self._table = np.empty((min(_CURVES, length // 40 + 1), bulk.CURVE_COLUMNS), np.int64)
        return self.runs(spec)

    def _hand_back(self, runs: _Runs) -> None:
        """The numbers of the runs just matched that the loop left to ``float``."""
        if self._staged:
            assert runs.rows is not None
            src = self._src
            for at, first, last in self._handed[: self._staged].tolist():
                runs.rows[at] = float(src[first:last])
            self._staged = 0

    def deliver(self, spec: Layout, parts: Part | list[Part], assign: Assign, target: object) -> None:
        """Have ``assign(target, numbers, words)`` called with a list's rows once the file is
        read: its parts in order (or its one part), at least one (an empty list is not
        delivered: its target keeps its kind's shared empty rows). The target is kept beside the
        function, not in a ``partial``: a file of small lists kept one a list until the end
        (136 bytes)."""
        self._lists.append((spec, parts, assign, target))

    def hold(self, spec: Layout, numbers: list[float], words: list[int]) -> Part:
        """Keep rows read precisely, converted with the others of their kind once the file is read."""
        return self.runs(spec).hold(numbers, words)

    def name_item(self, spec: Layout, item: Item, numbers: Iterable[float], words: Iterable[int]) -> None:
        """Keep the row of a named item a fast path read, with the others of its kind: each
        item's row becomes a row of one array (an array of its own was 144 bytes a named CV
        and a call to ``np.array``; the item holds the array and its row's index)."""
        named = self._named.get(spec.label)
        if named is None:
            named = self._named[spec.label] = _Named(spec)
        named.items.append(item)
        named.numbers.extend(numbers)
        named.words.extend(words)

    def finish(self) -> None:
        src = self._src
        for runs in self._runs.values():
            if runs.spans:
                runs.convert(src)
            if runs.held_numbers or runs.held_words:
                runs.convert_held()
        # Each list's entry is let go once assigned (taken from the end of the reversed list):
        # held to the end, the entries of a file of small lists and the arrays assigned from
        # them were both in memory at once.
        lists, self._lists = self._lists, []
        lists.reverse()
        while lists:
            spec, parts, assign, target = lists.pop()
            # A list delivered has a part at least (an empty one is not delivered), kept or
            # held among its kind's runs.
            kind = self._runs[spec.label]
            blocks = [kind.part(p) for p in parts] if isinstance(parts, list) else [kind.part(parts)]
            if len(blocks) == 1:
                assign(target, *blocks[0])
            else:
                assign(target, np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks]))
        for named in self._named.values():
            named.assign()
        self._named.clear()
