"""Bulk lists: parameter vertices, CVs and knots, read fast when they are well formed.

Files are mostly long lists of numbers. For each list a regular expression recognises a run of
items written the plain way Alias writes them (numbers, known keywords, no comments or
expressions); a run is converted in one go with numpy. Anything the expression does not match is
read by the precise parser, one item, and the fast path is tried again on the next item, so the
result and the diagnostics are the same either way, only the speed differs.

Every list yields one row per item, in file order: an item with a syntax error becomes a row of
NaN, so row ``i`` is always the ``i``-th item of the text and a check can point at it.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._reader import Reader, Syntax
from .lexer import NAME, PUNCT, Token
from .model import TANGENT_WORDS, FloatArray, IntArray, Span
from .suggest import did_you_mean

__all__ = ["CVS", "KNOTS", "VERTICES", "ListResult", "ListSpec", "read_list"]

#: Items per fast match; bounds the transient memory of one conversion.
_CHUNK = 4096

_WS = r"[ \t\n\r\f\v]*"
_NUM = r"-?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?(?![A-Za-z0-9_.#])"
_TAN = r"TAN_(?:SMOOTH|LINEAR|FLAT|STEP|SLOW|INOUT|IN_OUT|FAST|FIXED)(?![A-Za-z0-9_.#])"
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


def _run(item: str, count: int) -> re.Pattern[str]:
    return re.compile(f"{item}(?:{_WS},{_WS}{item}){{0,{count - 1}}}")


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
    fast: Callable[[int], re.Pattern[str]]
    read_item: Callable[[Reader], tuple[list[float | None], list[int]]]
    starts_item: Callable[[Token], bool]
    expected_item: str

    @property
    def width(self) -> int:
        return len(self.number_columns)

    @property
    def words(self) -> int:
        return len(self.word_columns)


@dataclass(slots=True)
class ListResult:
    numbers: FloatArray
    words: IntArray
    span: Span


def read_list(r: Reader, spec: ListSpec) -> ListResult:
    """Read ``( item, item, ... )``; raises ``Syntax`` only when the list itself is malformed."""
    lex = r.lex
    start = lex.token.start
    r.open_paren(f"'(' to open the {spec.label} list")
    list_depth = lex.depth
    blocks: list[tuple[FloatArray, IntArray]] = []
    numbers: list[float] = []
    words: list[int] = []
    if lex.is_punct(")"):
        lex.advance()
        return _result(blocks, numbers, words, spec, Span(start, lex.prev_end))
    while True:
        if not (r.fast_paths and _fast(r, spec, blocks, numbers, words)):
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
            return _result(blocks, numbers, words, spec, Span(start, lex.prev_end))
        else:
            r.fail(f"',' or ')' after the {spec.label}")


def _fast(
    r: Reader,
    spec: ListSpec,
    blocks: list[tuple[FloatArray, IntArray]],
    numbers: list[float],
    words: list[int],
) -> bool:
    """Read a run of plainly written items at the cursor, if there is one."""
    src = r.src
    pos = r.lex.token.start
    match = spec.fast(_CHUNK).match(src, pos)
    if match is None:
        return False
    parts = match.group().translate(_BLANK_PUNCTUATION).split()
    stride = spec.stride
    columns = [parts[c::stride] for c in spec.number_columns]
    values = np.array(columns, dtype=np.float64).T.copy()
    finite = np.isfinite(values).all(axis=1)
    count = len(values)
    if not finite.all():
        # An overflowing number: keep the items before it; the precise reader reports it.
        count = int(np.argmin(finite))
        if count == 0:
            return False
        match = spec.fast(count).match(src, pos)
        assert match is not None
        values = values[:count]
    kinds = np.array(
        [[TANGENT_WORDS[w] for w in parts[c::stride][:count]] for c in spec.word_columns], dtype=np.int8
    ).T.reshape(count, spec.words)
    if numbers or words:
        blocks.append(_block(numbers, words, spec))
        numbers.clear()
        words.clear()
    blocks.append((values, kinds))
    r.lex.prev_end = match.end()
    r.lex.reset(match.end())
    return True


def _block(numbers: list[float], words: list[int], spec: ListSpec) -> tuple[FloatArray, IntArray]:
    rows = len(numbers) // spec.width
    return (
        np.array(numbers, dtype=np.float64).reshape(rows, spec.width),
        np.array(words, dtype=np.int8).reshape(rows, spec.words),
    )


def _result(
    blocks: list[tuple[FloatArray, IntArray]],
    numbers: list[float],
    words: list[int],
    spec: ListSpec,
    span: Span,
) -> ListResult:
    if numbers or words or not blocks:
        blocks.append(_block(numbers, words, spec))
    if len(blocks) == 1:
        return ListResult(blocks[0][0], blocks[0][1], span)
    return ListResult(
        np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks]), span
    )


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


def _pair(r: Reader, what: str) -> list[float | None]:
    r.open_paren(f"'(' to open the {what} tangent")
    x = r.number(f"the {what} tangent's x")
    r.expect(",", f"',' between the {what} tangent's x and y")
    y = r.number(f"the {what} tangent's y")
    r.expect(")", f"')' to close the {what} tangent")
    return [x, y]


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
    in_pair = _pair(r, "in")
    r.expect(",", "',' after the in-tangent")
    out_type = _tangent(r)
    r.expect(",", "',' after the out-tangent type")
    out_pair = _pair(r, "out")
    r.expect(")", "')' to close the parameter_vertex")
    return [time, value, *in_pair, *out_pair], [in_type, out_type]


def _cv(r: Reader) -> tuple[list[float | None], list[int]]:
    if not _starts_cv(r.lex.token):
        r.fail("'cv'")
    r.lex.advance()
    r.open_paren("'(' after cv")
    r.open_paren("'(' to open the CV's coordinates")
    x = r.number("the CV's x")
    r.expect(",", "',' after the CV's x")
    y = r.number("the CV's y")
    r.expect(",", "',' after the CV's y")
    z = r.number("the CV's z")
    r.expect(")", "')' to close the CV's coordinates")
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


_VERTEX_RUNS = {_CHUNK: _run(_VERTEX, _CHUNK)}
_CV_RUNS = {_CHUNK: _run(_CV, _CHUNK)}
_KNOT_RUNS = {_CHUNK: _run(_KNOT, _CHUNK)}


def _cached(item: str, cache: dict[int, re.Pattern[str]]) -> Callable[[int], re.Pattern[str]]:
    def pattern(count: int) -> re.Pattern[str]:
        found = cache.get(count)
        if found is None:
            found = _run(item, count)
            if len(cache) < 64:
                cache[count] = found
        return found

    return pattern


VERTICES = ListSpec(
    "vertex", 9, (1, 2, 4, 5, 7, 8), (3, 6), _cached(_VERTEX, _VERTEX_RUNS), _vertex,
    _starts_vertex, "'parameter_vertex'",
)
CVS = ListSpec("CV", 5, (1, 2, 3, 4), (), _cached(_CV, _CV_RUNS), _cv, _starts_cv, "'cv'")
KNOTS = ListSpec("knot", 1, (0,), (), _cached(_KNOT, _KNOT_RUNS), _knot, _starts_number, "a knot")
