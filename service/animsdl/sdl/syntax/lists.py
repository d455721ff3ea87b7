"""Bulk lists: parameter vertices, CVs and knots, read fast when they are well formed.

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

import itertools
import re
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .reader import Reader, Syntax
from .lexer import NAME, PUNCT, Token
from ..model import TANGENT_WORDS, FloatArray, IntArray, Span
from ..suggest import did_you_mean

__all__ = ["CVS", "KNOTS", "VERTICES", "Buffers", "ListSpec", "read_list"]

#: Items per fast match, and characters per conversion batch: bound the transient memory.
_CHUNK = 4096
_BATCH = 1 << 22

# Possessive quantifiers (``*+``): these patterns never need to backtrack, and telling the
# regular-expression engine so makes the fast path almost twice as fast. Integer parts of at most
# 200 digits and exponents of at most 2 digits cannot overflow a double, so a fast-read number is
# always finite (a larger one is read precisely and reported, SDL104).
_WS = r"[ \t\n\r\f\v]*+"
# Every number and keyword is followed by a ',' or ')' in these patterns, which rejects "1.2.3" or
# "TAN_FLATTER" without a look-ahead of their own.
_NUM = r"-?+(?:[0-9]{1,200}+\.?+[0-9]*+|\.[0-9]++)(?:[eE][-+]?+[0-9]{1,2}+)?+"
_TAN = r"TAN_(?:SMOOTH|LINEAR|FLAT|STEP|SLOW|INOUT|IN_OUT|FAST|FIXED)"
#: A fast-matched run is split into its words and numbers by blanking its punctuation.
_BLANK_PUNCTUATION = str.maketrans("(),", "   ")


def _tokens(*parts: str) -> str:
    return _WS.join(parts)


_VERTEX = _tokens(
    r"(?:parameter_vertex|pv)", r"\(", _NUM, ",", _NUM, ",", _TAN, ",", r"\(", _NUM, ",", _NUM,
    r"\)", ",", _TAN, ",", r"\(", _NUM, ",", _NUM, r"\)", r"\)",
)
#: A bare knot must be followed by its separator: ``1+2`` is an expression, read precisely.
_KNOT = _NUM + f"(?={_WS}[,)])"
_CV = _tokens(r"cv", r"\(", r"\(", _NUM, ",", _NUM, ",", _NUM, r"\)", ",", _NUM, r"\)")


def _run(item: str) -> re.Pattern[str]:
    return re.compile(f"{item}(?:{_WS},{_WS}{item}){{0,{_CHUNK - 1}}}")


@dataclass(frozen=True, slots=True)
class ListSpec:
    """How to read one kind of list."""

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
    read_item: Callable[[Reader], tuple[list[float | None], list[int]]]
    starts_item: Callable[[Token], bool]

    @property
    def width(self) -> int:
        return len(self.number_columns)

    @property
    def words(self) -> int:
        return len(self.word_columns)


Assign = Callable[[FloatArray, IntArray], None]


@dataclass(slots=True)
class _Runs:
    """The fast-matched runs of one kind of list, converted together."""

    spec: ListSpec
    spans: list[tuple[int, int]] = field(default_factory=list)
    counts: list[int] = field(default_factory=list)
    numbers: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    words: IntArray = field(default_factory=lambda: np.zeros((0, 0), np.int8))
    offsets: list[int] = field(default_factory=list)

    def add(self, start: int, end: int, count: int) -> int:
        self.spans.append((start, end))
        self.counts.append(count)
        return len(self.spans) - 1

    def convert(self, src: str) -> None:
        """Numbers as ``(width, items)`` and keywords as ``(words, items)``, column-major."""
        spec = self.spec
        number_blocks: list[FloatArray] = []
        word_blocks: list[IntArray] = []
        batch: list[str] = []
        size = 0
        for index, (start, end) in enumerate(self.spans):
            batch.append(src[start:end])
            size += end - start
            if size >= _BATCH or index == len(self.spans) - 1:
                parts = " ".join(batch).translate(_BLANK_PUNCTUATION).split()
                stride = spec.stride
                items = len(parts) // stride
                number_blocks.append(np.array([parts[c::stride] for c in spec.number_columns], dtype=np.float64))
                kinds = [[TANGENT_WORDS[w] for w in parts[c::stride]] for c in spec.word_columns]
                word_blocks.append(np.array(kinds, dtype=np.int8).reshape(spec.words, items))
                batch.clear()
                size = 0
        self.numbers = number_blocks[0] if len(number_blocks) == 1 else np.concatenate(number_blocks, axis=1)
        self.words = word_blocks[0] if len(word_blocks) == 1 else np.concatenate(word_blocks, axis=1)
        self.offsets = [0, *itertools.accumulate(self.counts)]

    def block(self, index: int) -> tuple[FloatArray, IntArray]:
        start, end = self.offsets[index], self.offsets[index + 1]
        return self.numbers[:, start:end].T, self.words[:, start:end].T


#: A list's content in file order: fast runs (by index) and precisely read blocks.
_Part = int | tuple[FloatArray, IntArray]


class Buffers:
    """Everything the fast path located in one parse; ``finish`` converts and assigns it."""

    __slots__ = ("_lists", "_runs")

    def __init__(self) -> None:
        self._runs: dict[str, _Runs] = {}
        self._lists: list[tuple[ListSpec, list[_Part], Assign]] = []

    def runs(self, spec: ListSpec) -> _Runs:
        found = self._runs.get(spec.label)
        if found is None:
            found = self._runs[spec.label] = _Runs(spec)
        return found

    def deliver(self, spec: ListSpec, parts: list[_Part], assign: Assign) -> None:
        self._lists.append((spec, parts, assign))

    def finish(self, src: str) -> None:
        for runs in self._runs.values():
            runs.convert(src)
        for spec, parts, assign in self._lists:
            blocks = [self._runs[spec.label].block(p) if isinstance(p, int) else p for p in parts]
            if not blocks:
                blocks = [(np.zeros((0, spec.width)), np.zeros((0, spec.words), np.int8))]
            if len(blocks) == 1:
                assign(*blocks[0])
            else:
                assign(np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks]))
        self._lists.clear()


def read_list(r: Reader, spec: ListSpec, assign: Assign) -> Span:
    """Read ``( item, item, ... )``; ``assign`` receives the rows once the file is read.

    Returns the list's span. Raises ``Syntax`` only when the list itself is malformed.
    """
    lex = r.lex
    start = lex.token.start
    r.open_paren(f"'(' to open the {spec.label} list")
    list_depth = lex.depth
    parts: list[_Part] = []
    numbers: list[float] = []
    words: list[int] = []
    r.buffers.deliver(spec, parts, assign)
    if lex.is_punct(")"):
        lex.advance()
        return Span(start, lex.prev_end)
    try:
        return _items(r, spec, parts, numbers, words, start, list_depth)
    finally:
        _flush(parts, numbers, words, spec)


def _items(
    r: Reader, spec: ListSpec, parts: list[_Part], numbers: list[float], words: list[int], start: int, list_depth: int
) -> Span:
    lex = r.lex
    while True:
        if not (r.fast_paths and _fast(r, spec, parts, numbers, words)):
            try:
                item_numbers, item_words = spec.read_item(r)
            except Syntax:
                r.skip_item(list_depth, spec.starts_item)
                item_numbers, item_words = [None] * spec.width, [-1] * spec.words
            numbers.extend(float("nan") if n is None else n for n in item_numbers)
            words.extend(item_words)
        if lex.is_punct(","):
            lex.advance()
        elif lex.is_punct(")"):
            lex.advance()
            return Span(start, lex.prev_end)
        else:
            r.fail(f"',' or ')' after the {spec.label}")


def _fast(r: Reader, spec: ListSpec, parts: list[_Part], numbers: list[float], words: list[int]) -> bool:
    """Locate a run of plainly written items at the cursor, if there is one."""
    src = r.src
    pos = r.lex.token.start
    match = spec.fast.match(src, pos)
    if match is None:
        return False
    end = match.end()
    _flush(parts, numbers, words, spec)
    parts.append(r.buffers.runs(spec).add(pos, end, spec.count(src, pos, end)))
    r.lex.prev_end = end
    r.lex.reset(end)
    return True


def _flush(parts: list[_Part], numbers: list[float], words: list[int], spec: ListSpec) -> None:
    """Move precisely read items into the list's parts, keeping file order."""
    if numbers or words:
        rows = len(numbers) // spec.width
        parts.append(
            (
                np.array(numbers, dtype=np.float64).reshape(rows, spec.width),
                np.array(words, dtype=np.int8).reshape(rows, spec.words),
            )
        )
        numbers.clear()
        words.clear()


# -- the items, read precisely ---------------------------------------------------------------


def _tangent(r: Reader) -> int:
    token = r.name("a tangent type such as TAN_SMOOTH")
    word = str(token.value)
    kind = TANGENT_WORDS.get(word)
    if kind is None:
        if r.at_end(token):
            return -1
        hint = did_you_mean(word, TANGENT_WORDS)
        r.report("SDL322", token.start, token.end, word=word, hint=hint)
        return -1
    return int(kind)


def _vertex(r: Reader) -> tuple[list[float | None], list[int]]:
    token = r.lex.token
    if not _starts_vertex(token):
        r.fail("'parameter_vertex' (or 'pv')")
    r.lex.advance()
    r.open_paren("'(' after parameter_vertex")
    time = r.number("the vertex time")
    r.expect(",", "',' after the vertex time")
    value = r.number("the vertex value")
    r.expect(",", "',' after the vertex value")
    in_type = _tangent(r)
    r.expect(",", "',' after the in-tangent type")
    in_pair = r.components("the in-tangent", "xy")
    r.expect(",", "',' after the in-tangent")
    out_type = _tangent(r)
    r.expect(",", "',' after the out-tangent type")
    out_pair = r.components("the out-tangent", "xy")
    r.expect(")", "')' to close the parameter_vertex")
    return [time, value, *in_pair, *out_pair], [in_type, out_type]


def _cv(r: Reader) -> tuple[list[float | None], list[int]]:
    if not _starts_cv(r.lex.token):
        r.fail("'cv'")
    r.lex.advance()
    r.open_paren("'(' after cv")
    x, y, z = r.components("the CV's coordinates")
    r.expect(",", "',' before the CV's weight")
    w = r.number("the CV's weight")
    r.expect(")", "')' to close the cv")
    return [x, y, z, w], []


def _knot(r: Reader) -> tuple[list[float | None], list[int]]:
    return [r.number("a knot")], []


def _starts_vertex(token: Token) -> bool:
    return token.kind == NAME and token.value in ("parameter_vertex", "pv")


def _starts_cv(token: Token) -> bool:
    return token.kind == NAME and token.value == "cv"


def _starts_number(token: Token) -> bool:
    return token.kind != PUNCT or token.punct_in("-+(")


VERTICES = ListSpec(
    "vertex", 9, (1, 2, 4, 5, 7, 8), (3, 6), _run(_VERTEX),
    lambda src, start, end: src.count("(", start, end) // 3, _vertex, _starts_vertex,
)
CVS = ListSpec(
    "CV", 5, (1, 2, 3, 4), (), _run(_CV), lambda src, start, end: src.count("(", start, end) // 2, _cv, _starts_cv,
)
KNOTS = ListSpec(
    "knot", 1, (0,), (), _run(_KNOT), lambda src, start, end: src.count(",", start, end) + 1, _knot, _starts_number,
)
