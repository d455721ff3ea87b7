"""DEFINITION declarations written plainly, each read in a few matches (the fast paths).

Alias writes its curves one way: ``curve NAME ( degree = N, knots = ( ... ), cvs = ( ... ) );``,
``motion_curve NAME ( CURVE, in = PRE_KIND, out = POST_KIND );``, parameter curves with ``in``,
``out`` and ``cvs`` in that order. Read a token at a time such a declaration is dozens of tokens;
here its head, the text between its lists and its end are a match each, and its lists runs of
``buffers`` (or of the compiled loop, which reads a run of whole parameter curves in one call).
A fast path reads only what nothing can be reported about; anything else makes it give up
before it has moved the cursor or declared anything (False), and ``declarations`` reads the
declaration precisely from its keyword: the model and the diagnostics are the same either way.
"""

from __future__ import annotations

import re
from collections.abc import Collection

from ..catalogue import Severity
from ..diagnostics import Related
from ..model import (
    NO_CVS,
    NO_NUMBERS,
    Curve,
    Declaration,
    Extrapolation,
    FloatArray,
    IntArray,
    MotionCurve,
    ParameterCurve,
)
from ..offsets import make_span, span_end, span_start
from .lists import CVS, KNOTS, VERTICES
from .reader import SECTION_TITLES, Reader

__all__ = [
    "HEAD",
    "assign_cvs",
    "assign_knots",
    "assign_vertices",
    "declare",
    "declared",
    "plain_curve",
    "plain_motion_curve",
    "plain_parameter_curves",
    "report_defaults",
]

_WS = r"[ \t\n\r\f\v]*+"
_NAME = r"[A-Za-z_][A-Za-z0-9_#.]*"
_KIND = r"(?:CONSTANT|LINEAR|CYCLE|OSCILLATE|IDENTITY)(?![A-Za-z0-9_#.])"
#: The head of a parameter curve as Alias writes it, up to its vertex list: read in one match.
#: Its ``in`` and ``out`` may both be left out (groups 2 and 3 then None: each is reported
#: defaulted, SDL304, as the precise path does).
HEAD = (
    rf"(?:parameter_curve|pc)[ \t\n\r\f\v]+({_NAME}){_WS}\({_WS}"
    rf"(?:in{_WS}={_WS}PRE_({_KIND}){_WS},{_WS}out{_WS}={_WS}POST_({_KIND}){_WS},{_WS})?+"
)
#: A whole parameter curve written plainly is this head, a run of plain vertices, and its end.
_CURVE_HEAD = re.compile(HEAD + rf"cvs{_WS}={_WS}(\(){_WS}")
_CURVE_END = re.compile(rf"{_WS}(\)){_WS}(\)){_WS};")
#: A NURBS curve: its head up to its knots (a degree of one or two digits, checked after), the
#: text between its knots and its CVs, and its end after them.
_NURBS_HEAD = re.compile(
    rf"curve[ \t\n\r\f\v]+({_NAME}){_WS}\({_WS}degree{_WS}={_WS}([0-9]{{1,2}}+){_WS},{_WS}"
    rf"knots{_WS}={_WS}(\(){_WS}"
)
_NURBS_BETWEEN = re.compile(rf"{_WS}(\)){_WS},{_WS}cvs{_WS}={_WS}(\(){_WS}")
#: A motion curve, whole: IDENTITY is left to the precise path (SDL332 on a motion path).
_MOTION_KIND = r"(?:CONSTANT|LINEAR|CYCLE|OSCILLATE)(?![A-Za-z0-9_#.])"
#: Its ``in`` and ``out`` may both be left out (each reported defaulted, SDL304, as the precise
#: path does): a file of such motion curves was read token by token, 1.2 s a megabyte.
_MOTION = re.compile(
    rf"motion_curve[ \t\n\r\f\v]+({_NAME}){_WS}\({_WS}({_NAME})(?:{_WS},{_WS}"
    rf"in{_WS}={_WS}PRE_({_MOTION_KIND}){_WS},{_WS}out{_WS}={_WS}POST_({_MOTION_KIND}))?+{_WS}(\)){_WS};"
)
#: The degrees a curve may have (SDL310 outside).
_DEGREES = range(1, 34)
_EXTRAPOLATIONS = dict(Extrapolation.__members__)
_EXTRAPOLATION_KINDS = list(Extrapolation)


def declare(r: Reader, declaration: Declaration) -> None:
    """Enter a name in the one namespace; a second declaration is reported and ignored."""
    assert declaration.name is not None
    if declaration.name in r.doc.included:
        r.report(
            "SDL301",
            span_start(declaration.name_span),
            span_end(declaration.name_span),
            name=declaration.name,
        )
        return
    first = r.doc.declarations.get(declaration.name)
    if first is not None and r.sink.full:  # only counted: no related location to make
        r.sink.count("SDL301")
    elif first is not None:
        r.report(
            "SDL301",
            span_start(declaration.name_span),
            span_end(declaration.name_span),
            name=declaration.name,
            related=[Related("first declared here", span_start(first.name_span), span_end(first.name_span))],
        )
    else:
        r.doc.declarations[declaration.name] = declaration


def declared(r: Reader, declaration: Declaration, end: int) -> None:
    """Declare what a fast path read (in its name, as the precise path does), the cursor after
    it: nothing was reported while it was read."""
    r.where = declaration
    declare(r, declaration)
    r.where = None
    r.lex.jump(end)


def assign_vertices(curve: ParameterCurve, numbers: FloatArray, words: IntArray) -> None:
    curve.numbers, curve.words = numbers, words


def plain_parameter_curves(r: Reader) -> bool:
    """Plain parameter curves one after another, matched in one call of the compiled loop (or
    one curve in three matches without it). Only once the first one's head is plain: a file
    of curves that are not (no ``in``, say) tried the loop for nothing on every curve."""
    lex = r.lex
    head = _CURVE_HEAD.match(r.src, lex.token.start)
    if head is None or head.group(1) in SECTION_TITLES:
        return False
    # The compiled loop reads only curves with both ends given.
    found = r.buffers.curves(VERTICES, lex.token.start) if head.group(2) is not None else []
    if not found:
        return _plain_parameter_curve(r, head)
    src = r.src
    kinds = _EXTRAPOLATION_KINDS
    for start, name_start, name_end, pre, post, opened, _, _, _, closed, close, _, run in found:
        curve = ParameterCurve(
            src[name_start:name_end],
            make_span(start, close),
            make_span(name_start, name_end),
            kinds[pre],
            kinds[post],
            cvs_span=make_span(opened, closed),
        )
        r.buffers.deliver(VERTICES, run, assign_vertices, curve)
        r.where = curve
        declare(r, curve)
    r.where = None
    end = found[-1][11]
    lex.prev_end = end
    lex.reset(end)
    return True


def _plain_parameter_curve(r: Reader, head: re.Match[str]) -> bool:
    """A whole plain parameter curve whose head is ``head``: its vertices and its end are a
    match each, nothing to report but its ends defaulted. An empty list (``cvs = ( )``) too:
    that it has no vertex is the checks' to say (SDL320), as after the precise path."""
    src, lex = r.src, r.lex
    start = head.end()
    end, count = r.buffers.match(VERTICES, start)
    tail = _CURVE_END.match(src, end)
    if tail is None:
        return False
    curve = ParameterCurve(
        head.group(1),
        make_span(head.start(), tail.end(2)),
        make_span(*head.span(1)),
        cvs_span=make_span(head.start(4), tail.end(1)),
    )
    if count:  # an empty list is not delivered (its curve keeps the shared empty rows)
        r.buffers.deliver(VERTICES, r.buffers.keep(VERTICES, start, end, count), assign_vertices, curve)
    r.where = curve
    _plain_ends(r, curve, head)
    declare(r, curve)
    r.where = None
    lex.prev_end = tail.end()
    lex.reset(tail.end())
    return True


def plain_curve(r: Reader) -> bool:
    """A NURBS curve written plainly: its head, a run of knots, the text between, a run of CVs
    and its end, a match each. Gives up on anything else (an expression, a name for a CV, a
    degree outside 1 to 33, another order of the components): the precise path reads those.

    The knots' run is kept before the CVs are matched (the run's numbers the compiled loop
    hands back are the last run's), so a curve given up on after its knots leaves that run kept
    and never assigned: work lost, not a value changed (rare: a CV list read precisely)."""
    src, buffers = r.src, r.buffers
    head = _NURBS_HEAD.match(src, r.lex.token.start)
    if head is None or head.group(1) in SECTION_TITLES or int(head.group(2)) not in _DEGREES:
        return False
    knots_start = head.end()
    knots_end, knots = buffers.match(KNOTS, knots_start)
    between = _NURBS_BETWEEN.match(src, knots_end) if knots else None
    if between is None:
        return False
    knots_run = buffers.keep(KNOTS, knots_start, knots_end, knots)
    cvs_start = between.end()
    cvs_end, cvs = buffers.match(CVS, cvs_start)
    tail = _CURVE_END.match(src, cvs_end) if cvs else None
    if tail is None:
        return False
    cvs_run = buffers.keep(CVS, cvs_start, cvs_end, cvs)
    curve = Curve(
        head.group(1),
        make_span(head.start(), tail.end(2)),
        make_span(*head.span(1)),
        int(head.group(2)),
        NO_NUMBERS,
        NO_CVS,
        make_span(head.start(3), between.end(1)),
        make_span(between.start(2), tail.end(1)),
    )
    buffers.deliver(KNOTS, knots_run, assign_knots, curve)
    buffers.deliver(CVS, cvs_run, assign_cvs, curve)
    declared(r, curve, tail.end())
    return True


def assign_knots(curve: Curve, numbers: FloatArray, words: IntArray) -> None:
    curve.knots = numbers[:, 0]


def assign_cvs(curve: Curve, numbers: FloatArray, words: IntArray) -> None:
    curve.cvs = numbers


def plain_motion_curve(r: Reader) -> bool:
    """A motion curve written plainly (its curve, then ``in`` and ``out`` or neither), in one
    match."""
    match = _MOTION.match(r.src, r.lex.token.start)
    if match is None:
        return False
    name, curve, pre, post = match.group(1, 2, 3, 4)
    if name in SECTION_TITLES or curve in SECTION_TITLES:
        return False
    span = make_span(match.start(), match.end(5))
    path = MotionCurve(name, span, make_span(*match.span(1)), curve, make_span(*match.span(2)))
    if pre is None:
        r.where = path
        report_defaults(r, path, ())
    else:
        path.pre, path.post = _EXTRAPOLATIONS[pre], _EXTRAPOLATIONS[post]
    declared(r, path, match.end())
    return True


def _plain_ends(r: Reader, curve: ParameterCurve, head: re.Match[str]) -> None:
    """The extrapolations a plain head (``HEAD``'s groups) gives, or both reported defaulted."""
    if head.group(2) is None:
        report_defaults(r, curve, ())
    else:
        curve.pre, curve.post = _EXTRAPOLATIONS[head.group(2)], _EXTRAPOLATIONS[head.group(3)]


def report_defaults(r: Reader, declaration: ParameterCurve | MotionCurve, seen: Collection[str]) -> None:
    """SDL304 (a warning) for ``in`` or ``out`` not among the components ``seen``; past the
    listing limit only counted, without its fields (most broken curves in a file of them miss
    both)."""
    for component, prefix in (("in", "PRE"), ("out", "POST")):
        if component in seen:
            continue
        if r.sink.full:
            r.sink.count("SDL304", Severity.WARNING)
        else:
            span = declaration.name_span
            r.report(
                "SDL304",
                span_start(span),
                span_end(span),
                variant="defaulted",
                severity=Severity.WARNING,
                kind=declaration.kind,
                name=declaration.name,
                component=component,
                value=f"{prefix}_CONSTANT",
            )
