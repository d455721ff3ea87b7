"""Bulk lists: parameter vertices, CVs and knots, each item read fast or precisely.

The fast path (``buffers``) locates runs of plainly written items; anything else is read here by
the precise parser, one item, and the fast path is tried again on the next item: the result and
the diagnostics are the same either way, only the speed differs. A vertex or CV may also be
written as the name of one declared on its own (reference §3.5): the list keeps a row of NaN for
it and a ``Reference``, which ``checks.items`` resolves once every file is read.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

from ..model import TANGENT_WORDS, Reference
from ..offsets import Span, make_span
from ..suggest import did_you_mean
from . import bulk
from .buffers import CV_ITEM, KNOT_ITEM, VERTEX_ITEM, Assign, Layout, Part, run_pattern
from .lexer import NAME, PUNCT, Token
from .reader import SECTION_TITLES, Reader, Syntax

__all__ = ["CVS", "KNOTS", "VERTICES", "ListSpec", "read_list", "read_literal"]

_NAN = float("nan")


@dataclass(frozen=True, slots=True)
class ListSpec(Layout):
    """How to read one kind of list: its layout, and how one item is read precisely."""

    read_item: Callable[[Reader], tuple[list[float | None], list[int]]]
    starts_item: Callable[[Token], bool]
    #: What follows an item's keyword, ``( ... )``: a named declaration reads the same (§3.5).
    read_arguments: Callable[[Reader], tuple[list[float | None], list[int]]] | None = None


def read_literal(r: Reader, spec: ListSpec) -> tuple[list[float | None], list[int]]:
    """The parenthesised arguments of a named vertex or CV declaration, read as in a list."""
    assert spec.read_arguments is not None
    return spec.read_arguments(r)


def read_list(
    r: Reader, spec: ListSpec, assign: Assign, target: object, references: list[Reference] | None = None
) -> Span:
    """Read ``( item, item, ... )``; ``assign(target, numbers, words)`` receives the rows once
    the file is read.

    With ``references``, an item may be a name (of a vertex or CV declared on its own): it gets a
    row of NaN and a ``Reference`` there. Returns the list's span. Raises ``Syntax`` only when the
    list itself is malformed.
    """
    lex = r.lex
    start = lex.token.start
    r.open_paren(f"open_{spec.label.lower()}_list")
    list_depth = lex.depth
    parts: list[Part] = []
    numbers: list[float] = []
    words: list[int] = []
    if lex.is_punct(")"):
        # Nothing to deliver: the target's rows are already its kind's shared empty array (an
        # array of its own was two objects and 258 traced bytes a ``cvs = ()``).
        lex.advance()
        return make_span(start, lex.prev_end)
    try:
        return _items(r, spec, parts, numbers, words, start, list_depth, references)
    finally:
        _flush(r, parts, numbers, words, spec)
        if parts:  # none when the first item was cut off (the list is as if empty)
            r.buffers.deliver(spec, parts[0] if len(parts) == 1 else parts, assign, target)


def _items(
    r: Reader,
    spec: ListSpec,
    parts: list[Part],
    numbers: list[float],
    words: list[int],
    start: int,
    list_depth: int,
    references: list[Reference] | None,
) -> Span:
    lex = r.lex
    rows = 0
    while True:
        token = lex.token
        if references is not None and _is_reference(r, spec, token):
            references.append(Reference(rows, str(token.value), make_span(token.start, token.end)))
            numbers.extend([_NAN] * spec.width)
            words.extend([-1] * spec.words)
            rows += 1
            lex.advance()
        elif r.fast_paths and (run := _fast(r, spec, parts, numbers, words)):
            rows += run
        else:
            rows += 1
            try:
                item_numbers, item_words = spec.read_item(r)
            except Syntax:
                r.skip_item(list_depth, spec.starts_item)
                item_numbers, item_words = [None] * spec.width, [-1] * spec.words
            numbers.extend([_NAN if n is None else n for n in item_numbers])
            words.extend(item_words)
        if lex.is_punct(","):
            lex.advance()
        elif lex.is_punct(")"):
            lex.advance()
            return make_span(start, lex.prev_end)
        else:
            r.fail(f"after_{spec.label.lower()}_item")


def _is_reference(r: Reader, spec: ListSpec, token: Token) -> bool:
    """A name standing for an item: not the item's keyword, a section title (a list cut short)
    or a misspelled keyword with its ``(`` (``pvv(1, ...)``, read precisely and reported)."""
    if token.kind != NAME or spec.starts_item(token) or token.value in SECTION_TITLES:
        return False
    after = r.lex.peek()
    return not (after.kind == PUNCT and after.value == "(")


def _fast(r: Reader, spec: ListSpec, parts: list[Part], numbers: list[float], words: list[int]) -> int:
    """Locate a run of plainly written items at the cursor, if there is one: how many it holds."""
    pos = r.lex.token.start
    end, count = r.buffers.match(spec, pos)
    if not count:
        return 0
    _flush(r, parts, numbers, words, spec)
    parts.append(r.buffers.keep(spec, pos, end, count))
    r.lex.prev_end = end
    r.lex.reset(end)
    return count


def _flush(r: Reader, parts: list[Part], numbers: list[float], words: list[int], spec: ListSpec) -> None:
    """Move precisely read items into the list's parts (held with the others of their kind),
    keeping file order."""
    if numbers or words:
        parts.append(r.buffers.hold(spec, numbers, words))
        numbers.clear()
        words.clear()


# -- the items, read precisely ---------------------------------------------------------------


def _tangent(r: Reader) -> int:
    token = r.name("tangent_type")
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
        r.fail("vertex_item")
    r.lex.advance()
    return _vertex_arguments(r)


def _vertex_arguments(r: Reader) -> tuple[list[float | None], list[int]]:
    r.open_paren("open_vertex")
    time = r.number("vertex_time")
    r.expect(",", "after_vertex_time")
    value = r.number("vertex_value")
    r.expect(",", "after_vertex_value")
    in_type = _tangent(r)
    r.expect(",", "after_in_tangent_type")
    in_pair = r.components("in_tangent", "xy")
    r.expect(",", "after_in_tangent")
    out_type = _tangent(r)
    r.expect(",", "after_out_tangent_type")
    out_pair = r.components("out_tangent", "xy")
    r.expect(")", "close_vertex")
    return [time, value, *in_pair, *out_pair], [in_type, out_type]


def _cv(r: Reader) -> tuple[list[float | None], list[int]]:
    if not _starts_cv(r.lex.token):
        r.fail("cv_item")
    r.lex.advance()
    return _cv_arguments(r)


def _cv_arguments(r: Reader) -> tuple[list[float | None], list[int]]:
    r.open_paren("open_cv")
    x, y, z = r.components("coordinates")
    r.expect(",", "before_cv_weight")
    w = r.number("cv_weight")
    r.expect(")", "close_cv")
    return [x, y, z, w], []


def _knot(r: Reader) -> tuple[list[float | None], list[int]]:
    return [r.number("knot")], []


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
    bulk.VERTEX,
    _vertex,
    _starts_vertex,
    _vertex_arguments,
)
CVS = ListSpec(
    "CV",
    5,
    (1, 2, 3, 4),
    (),
    run_pattern(CV_ITEM),
    lambda src, start, end: src.count("(", start, end) // 2,
    bulk.CV,
    _cv,
    _starts_cv,
    _cv_arguments,
)
KNOTS = ListSpec(
    "knot",
    1,
    (0,),
    (),
    run_pattern(KNOT_ITEM),
    lambda src, start, end: src.count(",", start, end) + 1,
    bulk.KNOT,
    _knot,
    _starts_number,
)
