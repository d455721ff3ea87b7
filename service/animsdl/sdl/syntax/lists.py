"""Bulk lists: parameter vertices, CVs and knots, each item read fast or precisely.

The fast path (``buffers``) locates runs of plainly written items; anything else is read here by
the precise parser, one item, and the fast path is tried again on the next item: the result and
the diagnostics are the same either way, only the speed differs.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import TANGENT_WORDS, Span
from ..suggest import did_you_mean
from .buffers import CV_ITEM, KNOT_ITEM, VERTEX_ITEM, Assign, Layout, Part, run_pattern
from .lexer import NAME, PUNCT, Token
from .reader import Reader, Syntax

__all__ = ["CVS", "KNOTS", "VERTICES", "ListSpec", "read_list"]


@dataclass(frozen=True, slots=True)
class ListSpec(Layout):
    """How to read one kind of list: its layout, and how one item is read precisely."""

    read_item: Callable[[Reader], tuple[list[float | None], list[int]]]
    starts_item: Callable[[Token], bool]


def read_list(r: Reader, spec: ListSpec, assign: Assign) -> Span:
    """Read ``( item, item, ... )``; ``assign`` receives the rows once the file is read.

    Returns the list's span. Raises ``Syntax`` only when the list itself is malformed.
    """
    lex = r.lex
    start = lex.token.start
    r.open_paren(f"'(' to open the {spec.label} list")
    list_depth = lex.depth
    parts: list[Part] = []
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
    r: Reader,
    spec: ListSpec,
    parts: list[Part],
    numbers: list[float],
    words: list[int],
    start: int,
    list_depth: int,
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


def _fast(r: Reader, spec: ListSpec, parts: list[Part], numbers: list[float], words: list[int]) -> bool:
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


def _flush(parts: list[Part], numbers: list[float], words: list[int], spec: ListSpec) -> None:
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
        hint = functools.partial(did_you_mean, word, TANGENT_WORDS)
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
    "vertex",
    9,
    (1, 2, 4, 5, 7, 8),
    (3, 6),
    run_pattern(VERTEX_ITEM),
    lambda src, start, end: src.count("(", start, end) // 3,
    _vertex,
    _starts_vertex,
)
CVS = ListSpec(
    "CV",
    5,
    (1, 2, 3, 4),
    (),
    run_pattern(CV_ITEM),
    lambda src, start, end: src.count("(", start, end) // 2,
    _cv,
    _starts_cv,
)
KNOTS = ListSpec(
    "knot",
    1,
    (0,),
    (),
    run_pattern(KNOT_ITEM),
    lambda src, start, end: src.count(",", start, end) + 1,
    _knot,
    _starts_number,
)
