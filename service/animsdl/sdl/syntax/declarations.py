"""DEFINITION declarations: curves, parameter curves, motion curves, scalars, triples, named
vertices and CVs, and every other declaration kept as text (language reference §3).

Each reader starts at the declaration's keyword and leaves the cursor after its ``;``; a
declaration is registered in the one namespace even when it is broken (its errors mark it
unusable), so names using it are not reported undefined as well. Syntax errors are reported in
the sink and recovered from here; nothing raises past ``read_declaration``'s caller's resync.
"""

from __future__ import annotations

import array
import functools
import re
from collections.abc import Callable

import numpy as np

from ..codes import with_errors
from ..model import (
    TANGENT_WORDS,
    Curve,
    Declaration,
    Extrapolation,
    Item,
    MotionCurve,
    ParameterCurve,
    Reference,
    Scalar,
    Triple,
)
from ..offsets import make_span, make_spans, span_end, span_start
from ..skipped import Skipped, SkippedList
from ..suggest import did_you_mean
from .buffers import BLANK_PUNCTUATION, CV_ARGUMENTS, FINITE_NUMBER, VERTEX_ARGUMENTS
from .components import components, extrapolation_of, missing
from .lexer import BAD, EOF, NAME, PUNCT, SKIP, Token
from .lists import CVS, KNOTS, VERTICES, ListSpec, read_list, read_literal
from .plain import (
    HEAD,
    assign_cvs,
    assign_knots,
    assign_vertices,
    declare,
    declared,
    plain_curve,
    plain_motion_curve,
    plain_parameter_curves,
    report_defaults,
)
from .reader import SECTION_TITLES, Reader, Syntax

__all__ = ["KEYWORDS", "READERS", "read_skipped", "starts_declaration"]

KEYWORDS = ("curve", "motion_curve", "parameter_curve", "pc", "scalar", "triple")
_ITEM_KEYWORDS = ("parameter_vertex", "pv", "cv")


def starts_declaration(token: Token) -> bool:
    return token.kind == NAME and (token.value in KEYWORDS or token.value in _ITEM_KEYWORDS)


def _declaration(r: Reader, declaration: Declaration, body: Callable[[], None], keyword: str) -> None:
    """Read a declaration's body, then register it, broken or not, and read the ``;`` after it
    (the ``keyword`` that opened it named if it is missing).

    A broken declaration is registered too, so that names using it are not reported undefined
    as well: the errors found while reading it mark it unusable instead.
    """
    mark = r.sink.mark()
    r.where = declaration
    try:
        body()
    except Syntax:
        # Resynchronised here rather than by the caller: one frame to unwind, not three.
        _register(r, declaration, mark)
        r.resync(r.statement_depth, starts_declaration)
        return
    _register(r, declaration, mark)
    r.terminator("end_declaration", {"keyword": keyword})


def _register(r: Reader, declaration: Declaration, mark: int) -> None:
    if r.sink.mark() > mark:
        declaration.errors = with_errors(declaration.errors, r.sink.errors_since(mark))
    declaration.span = make_span(span_start(declaration.span), r.lex.prev_end)
    declare(r, declaration)
    r.where = None


def _head(r: Reader, kind: str) -> tuple[Token, Token]:
    lex = r.lex
    keyword = lex.advance()
    if lex.token.kind != NAME:
        r.fail("declaration_name", {"keyword": str(keyword.value)})
    return keyword, lex.advance()


def _read_curve(r: Reader) -> None:
    if r.fast_paths and plain_curve(r):
        return
    keyword, name = _head(r, "curve")
    curve = Curve(str(name.value), make_span(keyword.start, name.end), make_span(name.start, name.end))

    def degree() -> None:
        start = r.lex.token.start
        value = r.number("degree")
        end = r.lex.prev_end
        if value is None:
            return
        if value != int(value):
            r.report("SDL310", start, end, variant="integer", degree=_num(value))
        elif not 1 <= value <= 33:
            r.report("SDL310", start, end, degree=_num(value))
        else:
            curve.degree = int(value)

    def knots() -> None:
        curve.knots_span = read_list(r, KNOTS, assign_knots, curve)

    def cvs() -> None:
        references: list[Reference] = []
        curve.cvs_span = read_list(r, CVS, assign_cvs, curve, references)
        curve.references = tuple(references)

    def body() -> None:
        r.open_paren("open_curve", {"name": curve.name})
        seen = components(r, "curve", curve.name, {"degree": degree, "knots": knots, "cvs": cvs})
        for component in ("degree", "knots", "cvs"):
            if component not in seen:
                missing(r, curve, component)

    _declaration(r, curve, body, "curve")


_WS = r"[ \t\n\r\f\v]*+"
#: A name, as the lexer reads one (matched once, never given back).
_NAME = r"[A-Za-z_][A-Za-z0-9_#.]*+"
#: A parameter curve whose head is plain, up to its ``cvs`` component (the rest read precisely).
_PLAIN_HEAD = re.compile(HEAD + rf"(?=cvs{_WS}=)")


def _read_parameter_curve(r: Reader) -> None:
    lex = r.lex
    if r.fast_paths and plain_parameter_curves(r):
        return
    plain = _PLAIN_HEAD.match(r.src, lex.token.start) if r.fast_paths else None
    opened = plain is not None and plain.group(1) not in SECTION_TITLES  # its '(' read with it
    if opened:
        assert plain is not None
        # The fast path: the head is well formed, so reading resumes at its 'cvs' component
        # (its ends, when it gives none, reported defaulted once the components are read).
        keyword_start = lex.token.start
        name_span = make_span(*plain.span(1))
        curve = ParameterCurve(plain.group(1), make_span(keyword_start, span_end(name_span)), name_span)
        given: tuple[str, ...] = ("in", "out") if plain.group(2) is not None else ()
        if given:
            curve.pre, curve.post = Extrapolation[plain.group(2)], Extrapolation[plain.group(3)]
        lex.depth += 1
        lex.prev_end = plain.end()
        lex.reset(plain.end())
    else:
        keyword, name = _head(r, "parameter_curve")
        curve = ParameterCurve(
            str(name.value), make_span(keyword.start, name.end), make_span(name.start, name.end)
        )
        given = ()

    def cvs() -> None:
        references: list[Reference] = []
        curve.cvs_span = read_list(r, VERTICES, assign_vertices, curve, references)
        curve.references = tuple(references)

    def body() -> None:
        if not opened:
            r.open_paren("open_parameter_curve", {"name": curve.name})
        handlers = {
            "in": extrapolation_of(r, curve, "in"),
            "out": extrapolation_of(r, curve, "out"),
            "cvs": cvs,
        }
        seen = components(r, "parameter_curve", curve.name, handlers, given=given)
        report_defaults(r, curve, seen)
        if "cvs" not in seen:
            missing(r, curve, "cvs")

    _declaration(r, curve, body, "parameter_curve")


def _read_motion_curve(r: Reader) -> None:
    if r.fast_paths and plain_motion_curve(r):
        return
    keyword, name = _head(r, "motion_curve")
    path = MotionCurve(str(name.value), make_span(keyword.start, name.end), make_span(name.start, name.end))

    def curve() -> None:
        token = r.name("path_curve")
        path.curve = str(token.value)
        path.curve_span = make_span(token.start, token.end)

    def body() -> None:
        r.open_paren("open_motion_curve", {"name": path.name})
        handlers = {"in": extrapolation_of(r, path, "in"), "out": extrapolation_of(r, path, "out")}
        seen = components(r, "motion_curve", path.name, handlers, positional=curve)
        report_defaults(r, path, seen)
        if path.curve is None and "curve" not in seen:
            missing(r, path, "curve")

    _declaration(r, path, body, "motion_curve")


#: A scalar as Alias writes it, ``scalar NAME = NUMBER;``, read in one match (the fast path).
#: Group 3 is empty when no operator follows the number but no ``;`` either (a ``#`` may start
#: a preprocessor line, which the lexer skips: what follows it may be an operator), group 4 when
#: the value is missing before a ``;``: both are then read precisely from there on.
_PLAIN_SCALAR = re.compile(
    rf"scalar[ \t\n\r\f\v]+([A-Za-z_][A-Za-z0-9_#.]*){_WS}={_WS}"
    rf"(?:({FINITE_NUMBER})(?:{_WS};|()(?![A-Za-z0-9_#.]|{_WS}[-+*/(#]))|()(?=;))"
)


def _plain_scalar(r: Reader) -> bool:
    """The fast path of a scalar: its value is a plain number, so nothing can be wrong but its
    name and its end, or it is missing before the ``;``. A file of a million lines with a
    missing ``;`` or value each costs a match and the precise reading of one token a line."""
    lex = r.lex
    match = _PLAIN_SCALAR.match(r.src, lex.token.start)
    if match is None or match.group(1) in SECTION_TITLES:
        return False
    end = match.end(2) if match.group(2) is not None else match.end()
    scalar = Scalar(match.group(1), make_span(match.start(), end), make_span(*match.span(1)))
    r.where = scalar
    lex.prev_problem = False
    if match.group(4) is not None:
        # As the precise path reads it: no number where one belongs, at the ';' after '='.
        mark = r.sink.mark()
        lex.prev_end = r.src.rindex("=", 0, match.end()) + 1
        lex.reset(match.end())
        r.unexpected("number_scalar", {"name": scalar.name})
        _register(r, scalar, mark)
        r.resync(r.statement_depth, starts_declaration)
        return True
    scalar.value = float(match.group(2))
    declare(r, scalar)
    r.where = None
    lex.prev_end = match.end()
    lex.reset(match.end())
    if match.group(3) is not None:
        r.terminator("end_declaration", {"keyword": "scalar"})
    return True


#: ``scalar = ;``, the name missing: the precise path reports SDL201 at the ``=`` and skips to
#: past the ``;``, declaring nothing. Past the listing limit that is one count (``_nameless``).
_NAMELESS_SCALAR = re.compile(rf"scalar{_WS}={_WS};")


def _nameless(r: Reader) -> bool:
    """Past the listing limit, a scalar with neither name nor value in one match: counted as the
    precise path would (a file of a million such lines costs a match each, not three tokens)."""
    match = _NAMELESS_SCALAR.match(r.src, r.lex.token.start)
    if match is None:
        return False
    r.sink.count("SDL201")
    r.lex.jump(match.end())
    return True


def _read_scalar(r: Reader) -> None:
    if r.fast_paths and (_plain_scalar(r) or (r.sink.full and _nameless(r))):
        return
    keyword, name = _head(r, "scalar")
    scalar = Scalar(str(name.value), make_span(keyword.start, name.end), make_span(name.start, name.end))

    def body() -> None:
        if not r.lex.is_punct("="):
            r.fail("scalar_equals", {"name": scalar.name})
        r.lex.advance()
        scalar.value = r.number("scalar", {"name": scalar.name})

    _declaration(r, scalar, body, "scalar")


#: A triple as Alias writes it, ``triple NAME = ( NUMBER, NUMBER, NUMBER );``, in one match.
_PLAIN_TRIPLE = re.compile(
    rf"triple[ \t\n\r\f\v]+({_NAME}){_WS}={_WS}\({_WS}"
    rf"({FINITE_NUMBER}){_WS},{_WS}({FINITE_NUMBER}){_WS},{_WS}({FINITE_NUMBER}){_WS}(\)){_WS};"
)


def _plain_triple(r: Reader) -> bool:
    """The fast path of a triple: three plain numbers (always finite), so nothing can be wrong
    but its name (declared twice). The same declaration, diagnostics and cursor as the precise
    path: a file of triples read token by token took 1.7 s a megabyte."""
    match = _PLAIN_TRIPLE.match(r.src, r.lex.token.start)
    if match is None or match.group(1) in SECTION_TITLES:
        return False
    triple = Triple(match.group(1), make_span(match.start(), match.end(5)), make_span(*match.span(1)))
    triple.value = (float(match.group(2)), float(match.group(3)), float(match.group(4)))
    declared(r, triple, match.end())
    return True


def _read_triple(r: Reader) -> None:
    if r.fast_paths and _plain_triple(r):
        return
    keyword, name = _head(r, "triple")
    triple = Triple(str(name.value), make_span(keyword.start, name.end), make_span(name.start, name.end))

    def body() -> None:
        r.expect("=", "triple_equals", {"name": triple.name})
        x, y, z = r.components("triple", fields={"name": triple.name})
        if x is not None and y is not None and z is not None:
            triple.value = (x, y, z)

    _declaration(r, triple, body, "triple")


#: A named vertex or CV written as Alias writes list items, and its ``;``, in one match.
_PLAIN_CV = re.compile(rf"cv[ \t\n\r\f\v]+({_NAME}){_WS}({CV_ARGUMENTS}){_WS};")
_PLAIN_VERTEX = re.compile(rf"(?:parameter_vertex|pv)[ \t\n\r\f\v]+({_NAME}){_WS}({VERTEX_ARGUMENTS}){_WS};")


def _plain_item(r: Reader) -> bool:
    """The fast path of ``_read_item``: the arguments written as a list's fast path reads them
    (plain numbers, always finite, and tangent words), so nothing can be wrong but the name. The
    same item, diagnostics and cursor as the precise path (token by token a file of named CVs
    took 3 s a megabyte)."""
    src, start = r.src, r.lex.token.start
    cv = src.startswith("cv", start)
    match = (_PLAIN_CV if cv else _PLAIN_VERTEX).match(src, start)
    if match is None or match.group(1) in SECTION_TITLES:
        return False
    span = make_span(start, match.end(2))  # the literal's too: one int for both
    item = Item("cv" if cv else "parameter_vertex", match.group(1), span, make_span(*match.span(1)), span)
    fields = match.group(2).translate(BLANK_PUNCTUATION).split()
    if cv:
        r.buffers.name_item(CVS, item, map(float, fields), ())
    else:
        t, v, in_type, a, b, out_type, c, d = fields
        numbers = (float(t), float(v), float(a), float(b), float(c), float(d))
        r.buffers.name_item(VERTICES, item, numbers, (TANGENT_WORDS[in_type], TANGENT_WORDS[out_type]))
    declared(r, item, match.end())
    return True


def _read_item(r: Reader) -> None:
    """``parameter_vertex k1 ( ... );`` or ``cv u0 ( ... );``: one vertex or CV declared with a
    name for ``cvs`` lists (reference §3.5). A literal standing alone declares nothing (SDL340)."""
    if r.fast_paths and _plain_item(r):
        return
    lex = r.lex
    after = lex.peek()
    if after.kind != NAME or after.value in SECTION_TITLES:
        read_skipped(r)
        return
    keyword, name = lex.advance(), lex.advance()
    spec: ListSpec = CVS if keyword.value == "cv" else VERTICES
    item = Item(
        "cv" if spec is CVS else "parameter_vertex",
        str(name.value),
        make_span(keyword.start, name.end),
        make_span(name.start, name.end),
        make_span(keyword.start, name.end),
    )

    def body() -> None:
        numbers, words = read_literal(r, spec)
        item.hold(
            np.array([float("nan") if n is None else n for n in numbers]), np.array(words, dtype=np.int8)
        )
        item.literal_span = make_span(keyword.start, lex.prev_end)

    _declaration(r, item, body, str(keyword.value))


#: A declaration of one or two words and its ``;`` (``light l;``, ``x;``), read in one match.
#: Names and skipped text are matched once, never given back: a ``;`` inside a comment
#: (``x // a;`` then a line) must not end the match as the fuzzer found it could.
_PLAIN_SKIPPED = re.compile(rf"(?>{SKIP})({_NAME})(?:(?>{SKIP})({_NAME}))?(?>{SKIP});")


def _plain_skipped(r: Reader) -> bool:
    """The fast path of ``read_skipped``: a declaration with nothing between its words and its
    ``;`` but white space and comments (a file of ``x;`` lines read token by token cost four
    scans a line), and the plain skipped declarations that follow it, without a token between
    (a scan and a dispatch a line were half the cost of a file of them). The same declarations,
    diagnostics and cursor as the precise path."""
    src, step = r.src, _PLAIN_SKIPPED.match
    match = step(src, r.lex.token.start)
    if match is None:
        return False
    word, name = match.group(1, 2)
    if name in SECTION_TITLES:
        return False
    sink = r.sink
    counted = 0
    while True:
        if name is None and sink.full:
            # Only counted and never declared: kept as columns, no declaration made (counted
            # at once after the run: nothing between reads the sink).
            end, following, run = _nameless_run(r, match)
            counted += run
        else:
            last = 2 if name is not None else 1
            skipped = Skipped(
                word, name, make_span(match.start(1), match.end(last)), make_span(*match.span(last))
            )
            _skipped(r, skipped, match.start(1), match.end(1))
            end = match.end()
            following = step(src, end)
        if following is None:
            break
        word, name = following.group(1, 2)
        if word in READERS or word in SECTION_TITLES or name in SECTION_TITLES:
            break
        match = following
    if counted:
        sink.count("SDL340", times=counted)
    r.lex.jump(end)
    return True


def _nameless_run(r: Reader, match: re.Match[str]) -> tuple[int, re.Match[str] | None, int]:
    """``match`` and the plain skipped declarations without a name after it, past the listing
    limit: kept as columns, a piece of the run at a time (a call, a match and three appends
    each were half the cost of a file of ``x;`` lines). The run after ``match`` is one match
    (``_NAMELESS_RUN``); its declarations are found by splitting it at its ``;`` where no
    comment is in it (``_split``), by a ``finditer`` within it otherwise. Where the last one
    kept ends, the match after it (None at the end, or another declaration), how many."""
    src, kept = r.src, r.doc.skipped
    span = make_span(*match.span(1))
    kept.add(match.group(1), span, span)  # its span and its name's: the keyword's own
    count, end = 1, match.end()
    run = _NAMELESS_RUN.match(src, end)
    if run is None:
        return end, _PLAIN_SKIPPED.match(src, end), count
    start, end = run.span()
    if src.find("/", start, end) < 0:
        while start < end:
            # A piece of about _RUN_CHARACTERS, cut after a ';' (or after the one ';' of a
            # declaration longer than that), so that what is made of it stays small.
            cut = (
                src.rfind(";", start, min(end, start + _RUN_CHARACTERS)) + 1 or src.index(";", start, end) + 1
            )
            count += _split(src, start, cut, kept)
            start = cut
    else:
        words: list[str] = []
        spans = array.array("Q")
        for unit in _PLAIN_NAMELESS.finditer(src, start, end):
            words.append(unit.group(1))
            span = make_span(*unit.span(1))
            spans.extend((span, span))
            if len(words) == _RUN_ITEMS:
                kept.add_run(words, spans)
                count += len(words)
                words, spans = [], array.array("Q")
        kept.add_run(words, spans)
        count += len(words)
    return end, _PLAIN_SKIPPED.match(src, end), count


#: What a piece of a run of nameless declarations is kept at once: at most this many
#: declarations, or about this many characters of them.
_RUN_ITEMS, _RUN_CHARACTERS = 16_384, 1 << 16
_BLANKS = " \t\n\r\f\v"


def _split(src: str, start: int, end: int, kept: SkippedList) -> int:
    """Keep the nameless declarations of ``src[start:end]``, which holds no comment: only
    blanks, names and a ``;`` after each name, so the text split at its ``;`` gives each one's
    blanks and name, and their spans follow from the lengths (numpy, no call a declaration).
    How many."""
    pieces = src[start:end].split(";")
    pieces.pop()  # after the last ';'
    names = [piece.lstrip(_BLANKS) for piece in pieces]
    count = len(pieces)
    sizes = np.fromiter(map(len, pieces), np.int64, count)
    leads = sizes - np.fromiter(map(len, names), np.int64, count)
    names = [name.rstrip(_BLANKS) for name in names]
    firsts = start + np.cumsum(sizes + 1) - (sizes + 1) + leads
    lasts = firsts + np.fromiter(map(len, names), np.int64, count)
    spans = array.array("Q")
    spans.frombytes(np.repeat(make_spans(firsts, lasts), 2).tobytes())
    kept.add_run(names, spans)
    return count


def read_skipped(r: Reader) -> None:
    """Keep any other declaration as balanced text up to its ``;`` (SDL340)."""
    lex = r.lex
    if r.fast_paths and _plain_skipped(r):
        return
    keyword = lex.advance()
    name = lex.advance() if lex.kind == NAME and lex.token.value not in SECTION_TITLES else None
    depth = 0
    too_deep = False
    while True:
        token = lex.token
        if token.kind == EOF or (depth == 0 and r.at_boundary(token)):
            break
        if token.kind == PUNCT and token.value == ";" and depth == 0:
            break
        if token.punct_in("([{"):
            depth += 1
            if depth > r.max_depth and not too_deep:
                too_deep = True
                r.report("SDL208", token.start, token.end, limit=r.max_depth)
        elif token.punct_in(")]}"):
            if depth == 0:
                break
            depth -= 1
        elif token.kind == BAD:
            r.bad(token)
        lex.advance()
    lex.depth = 0
    word = str(keyword.value)
    name_span = make_span(name.start, name.end) if name else make_span(keyword.start, keyword.end)
    skipped = Skipped(
        word,
        str(name.value) if name else None,
        make_span(keyword.start, lex.prev_end),
        name_span,
    )
    _skipped(r, skipped, keyword.start, keyword.end)
    r.terminator("end_declaration", {"keyword": word})


def _skipped(r: Reader, skipped: Skipped, start: int, end: int) -> None:
    """Report and keep a skipped declaration whose keyword is at ``[start, end)``."""
    word = skipped.keyword
    # A literal vertex or CV on its own is no misspelled animation keyword.
    if r.sink.full:
        r.sink.count("SDL340")
    elif word in _ITEM_KEYWORDS:
        r.report("SDL340", start, end, variant="literal", keyword=word)
    else:
        hint = functools.partial(did_you_mean, word, KEYWORDS, key=str)
        r.report("SDL340", start, end, keyword=word, hint=hint)
    r.doc.skipped.append(skipped)
    if skipped.name is not None:
        declare(r, skipped)


READERS: dict[str, Callable[[Reader], None]] = {
    "curve": _read_curve,
    "parameter_curve": _read_parameter_curve,
    "pc": _read_parameter_curve,
    "motion_curve": _read_motion_curve,
    "scalar": _read_scalar,
    "triple": _read_triple,
    "parameter_vertex": _read_item,
    "pv": _read_item,
    "cv": _read_item,
}

#: A plain skipped declaration without a name, ``x;``, and a run of them one after another but
#: for a keyword or a section title (each read as such, not skipped): what ``_nameless_run``
#: keeps at once. Possessive, so the run holds no state to give back however long it is.
_PLAIN_NAMELESS = re.compile(rf"(?>{SKIP})({_NAME})(?>{SKIP});")
_STOP_WORDS = "|".join(sorted({*READERS, *SECTION_TITLES}, key=len, reverse=True))
_NAMELESS_RUN = re.compile(rf"(?:(?>{SKIP})(?!(?:{_STOP_WORDS})(?![A-Za-z0-9_#.])){_NAME}(?>{SKIP});)++")


def _num(value: float) -> str:
    return f"{value:g}"
