"""Syntax: declarations, blocks, actions, and recovery that reports each mistake once."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.documents import document_model, to_json
from animsdl.sdl.catalogue import Severity
from animsdl.sdl.diagnostics import DiagnosticSink
from animsdl.sdl.model import Curve, Extrapolation, MotionCurve, ParameterCurve, Tangent
from animsdl.sdl.reading import Limits, Result, read
from animsdl.sdl.syntax.parser import parse

from .conftest import FIXTURES, counted_scans

MINIMAL = (FIXTURES / "valid" / "minimal.sdl").read_text()


def codes(text: str) -> list[str]:
    return [d.code for d in read(text).diagnostics]


def vertex(t: float, v: float, kind: str = "TAN_FLAT") -> str:
    return f"parameter_vertex({t}, {v}, {kind}, (-1.0, 0.0), {kind}, (1.0, 0.0))"


def curve_text(vertices: list[str], name: str = "a") -> str:
    return f"parameter_curve {name} ( in = PRE_LINEAR, out = POST_CYCLE, cvs = ( {', '.join(vertices)} ) );\n"


def test_parameter_curve_arrays() -> None:
    doc = parse("DEFINITION\n" + curve_text([vertex(1, 2), vertex(3, 4, "TAN_STEP")]), DiagnosticSink())
    curve = doc.declarations["a"]
    assert isinstance(curve, ParameterCurve)
    assert (curve.pre, curve.post) == (Extrapolation.LINEAR, Extrapolation.CYCLE)
    assert curve.times.tolist() == [1, 3] and curve.values.tolist() == [2, 4]
    assert curve.in_types.tolist() == [Tangent.FLAT, Tangent.STEP]
    assert curve.out_tangents.tolist() == [[1, 0], [1, 0]]


def test_fast_and_precise_paths_read_the_same_numbers() -> None:
    rng = np.random.default_rng(7)
    plain, commented = [], []
    for i in range(300):
        t, v, a, b = i + rng.random(), rng.normal() * 1e3, rng.normal(), rng.normal()
        text = f"pv({t!r}, {v!r}, TAN_SMOOTH, ({a!r}, {b!r}), TAN_IN_OUT, ({b!r}, {a!r}))"
        plain.append(text)
        # A comment inside a vertex forces the precise reader for that vertex only.
        commented.append(text.replace("TAN_SMOOTH", "/* c */ TAN_SMOOTH") if i % 3 == 0 else text)
    fast = parse("DEFINITION\n" + curve_text(plain), DiagnosticSink()).declarations["a"]
    mixed = parse("DEFINITION\n" + curve_text(commented), DiagnosticSink()).declarations["a"]
    assert isinstance(fast, ParameterCurve) and isinstance(mixed, ParameterCurve)
    for field in ("times", "values", "in_tangents", "out_tangents", "in_types", "out_types"):
        assert np.array_equal(getattr(fast, field), getattr(mixed, field)), field
    assert fast.out_types[0] == Tangent.INOUT


#: Digits around the size of the largest double (about 1.8e308): 308 digits fit, 310 do not.
_LONG_NUMBERS = st.builds(
    lambda digits, fraction, exponent: digits + fraction + exponent,
    st.sampled_from(["0", "1", "12", "9" * 200, "9" * 201, "9" * 308, "1" + "0" * 309, "9" * 400]),
    st.sampled_from(["", ".", ".5", "." + "9" * 300]),
    st.sampled_from(["", "e2", "e99", "e-99", "e100", "e308", "e309", "e-400"]),
)


def _lists_with(number: str, slot: int) -> str:
    """Scalars, a parameter curve, a curve and a type statement, ``number`` at one of their slots."""
    numbers = ["1.0"] * 13
    numbers[slot] = number
    t0, v0, ix, iy, ox, oy, knot, x, y, z, w, index, value = numbers
    return (
        f"DEFINITION\nscalar k = {value};\nscalar m = -{value} ;\n"
        f"pc a ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( pv({t0}, {v0}, TAN_FIXED, ({ix}, {iy}), "
        f"TAN_FIXED, ({ox}, {oy})), pv(2e400, 1, TAN_FLAT, (1, 0), TAN_FLAT, (1, 0)) ) );\n"
        f"curve c ( degree = 1, knots = ({knot}, 2.0), cvs = ( cv(({x}, {y}, {z}), {w}), cv((1, 2, 3), 1) ) );\n"
        f'HIERARCHY\n{{ type "Polyset Vertex" ( {index} ); channel "X Position" ( a ); }}\n'
    )


@settings(max_examples=300)
@given(_LONG_NUMBERS, st.integers(0, 12))
def test_fast_and_precise_paths_agree_on_numbers_too_large_for_a_double(number: str, slot: int) -> None:
    """A fast-read number is never infinite: too large for a double, it is SDL104 on both paths."""
    text = _lists_with(number, slot)
    fast, precise = read(text), read(text, limits=Limits(fast_paths=False))
    assert [(d.code, d.start, d.end, d.message) for d in fast.diagnostics] == [
        (d.code, d.start, d.end, d.message) for d in precise.diagnostics
    ]
    assert fast.document is not None and precise.document is not None
    for name in ("k", "m"):
        assert repr(fast.document.declarations[name]) == repr(precise.document.declarations[name])
    for name in ("a", "c"):
        for field in ("times", "values", "in_tangents", "out_tangents", "knots", "cvs"):
            if hasattr(fast.document.declarations[name], field):
                one, other = (getattr(d.declarations[name], field) for d in (fast.document, precise.document))
                assert np.array_equal(one, other, equal_nan=True), (name, field)
                assert not np.isinf(one).any(), (name, field)
    if math.isinf(float(number)):
        at = text.index(number)
        assert any(d.code == "SDL104" and d.start <= at < d.end for d in fast.diagnostics)


@pytest.mark.parametrize("limit", [5, 10_000])
def test_stray_braces_in_a_run_are_each_reported_on_both_paths(limit: int) -> None:
    """A run of stray ``}`` and ``;`` is read in one match: each brace still one SDL202."""
    text = "DEFINITION\n" + "}} ;\n}\n" * 10 + "scalar x = 1;\n}"
    fast = read(text, limits=Limits(max_diagnostics=limit))
    precise = read(text, limits=Limits(max_diagnostics=limit, fast_paths=False))
    assert [(d.code, d.start, d.message) for d in fast.diagnostics] == [
        (d.code, d.start, d.message) for d in precise.diagnostics
    ]
    assert fast.counts() == precise.counts() and fast.counts()[Severity.ERROR] == 31


def _read_both(text: str, limit: int, scans: list[int] | None = None) -> tuple[Result, Result, int]:
    """The file read with the fast paths, then by the precise parser alone, holding them to the
    same diagnostics and counts; and the tokens the fast read scanned (with ``scans``)."""
    fast = read(text, limits=Limits(max_diagnostics=limit))
    scanned = len(scans) if scans is not None else 0
    precise = read(text, limits=Limits(max_diagnostics=limit, fast_paths=False))
    assert [(d.code, d.start, d.end, d.message, d.where) for d in fast.diagnostics] == [
        (d.code, d.start, d.end, d.message, d.where) for d in precise.diagnostics
    ]
    assert fast.counts() == precise.counts()
    return fast, precise, scanned


@pytest.mark.parametrize("limit", [2, 10_000])
def test_bad_runs_past_the_limit_are_counted_as_when_read_one_by_one(limit: int) -> None:
    """Past the diagnostic limit a run of characters that start no token, and those after it,
    are counted a match each: the same SDL101s, cursor and directives as token by token (a '#'
    that is no directive, a '.' before a digit, a comment, an unterminated one at the end)."""
    lines = ["@ $ ~", "@@/* a ; */ ` \\", ". .. ~.", "# x", "@ # $", '#include "m.sdl"', "é “” @"]
    text = "DEFINITION\n" + "\n".join(lines * 3) + "\nscalar s = 1;\n@ /* open"
    fast, precise, _ = _read_both(text, limit)
    assert fast.counts()[Severity.ERROR] == 56
    assert fast.document is not None and precise.document is not None
    assert fast.document.directives == precise.document.directives and len(fast.document.directives) == 6
    assert repr(fast.document.declarations) == repr(precise.document.declarations)


@pytest.mark.parametrize("limit", [2, 10_000])
def test_plain_triples_read_in_one_match_are_those_read_token_by_token(limit: int, scans: list[int]) -> None:
    """``triple t = (1, 2, 3);`` in one match: the same declarations, values, diagnostics and
    cursor as token by token, beside the shapes the match must leave to the precise path."""
    lines = [
        "triple a = (1, -2.5, 3e2);",
        "triple a = (4, 5, 6);",  # declared twice
        "triple b.c#d=(0,.5,1.);",
        "triple e = (1, 2);",
        "triple f = (1, 2, 3, 4);",
        "triple g = (1, 2, s);",
        "triple h = (1, 2, 1e999);",
        "triple i = (1, 2, 3)",
        "triple j = (1, /* c */ 2, 3);",
        "triple HIERARCHY = (1, 2, 3);",
        "triple k = (1, 2, 3) ;",
        "scalar s = 1;",
    ]
    text = (
        "DEFINITION\n" + "\n".join(lines) + "\n" + "".join(f"triple t{i} = (1, 2, 3);\n" for i in range(500))
    )
    fast, precise, fast_scans = _read_both(text, limit, scans)
    assert fast.document is not None and precise.document is not None
    assert repr(fast.document.declarations) == repr(precise.document.declarations)
    assert fast.document.find("b.c#d").value == (0.0, 0.5, 1.0)
    # A scan after each triple read in one match; eleven a triple token by token.
    assert fast_scans < 1_000 < len(scans) - fast_scans, (fast_scans, len(scans))


@pytest.mark.parametrize("limit", [2, 10_000])
def test_plain_motion_curves_read_in_one_match_are_those_read_token_by_token(
    limit: int, scans: list[int]
) -> None:
    """``motion_curve m ( c, in = ..., out = ... );`` and ``motion_curve m ( c );`` (both ends
    defaulted, SDL304 twice) in one match: the same declarations, diagnostics and cursor as
    token by token, beside the shapes the match must leave to the precise path."""
    lines = [
        "motion_curve a ( c, in = PRE_CONSTANT, out = POST_LINEAR );",
        "motion_curve b ( c );",
        "motion_curve b ( c );",  # declared twice
        "motion_curve d(c);",
        "motion_curve e ( c, in = PRE_CYCLE );",
        "motion_curve f ( c, out = POST_CYCLE, in = PRE_CYCLE );",
        "motion_curve g ( c, in = PRE_IDENTITY, out = POST_CONSTANT );",
        "motion_curve h ( c )",
        "motion_curve i ( /* c */ c );",
        "motion_curve HIERARCHY ( c );",
        "motion_curve j ( HIERARCHY );",
        "motion_curve k ( c ) ;",
        "scalar s = 1;",
    ]
    text = (
        "DEFINITION\n" + "\n".join(lines) + "\n" + "".join(f"motion_curve m{i} ( c );\n" for i in range(500))
    )
    fast, precise, fast_scans = _read_both(text, limit, scans)
    assert fast.document is not None and precise.document is not None
    assert repr(fast.document.declarations) == repr(precise.document.declarations)
    assert fast.counts()[Severity.WARNING] >= 1_000  # the defaulted ends, counted past the limit
    # A scan after each motion curve read in one match; seven one token by token.
    assert fast_scans < 1_000 < len(scans) - fast_scans, (fast_scans, len(scans))


@pytest.mark.parametrize("limit", [2, 10_000])
def test_plain_parameter_curves_without_ends_are_those_read_token_by_token(
    limit: int, scans: list[int]
) -> None:
    """A parameter curve whose head gives neither ``in`` nor ``out`` (both reported defaulted,
    SDL304) read in a few matches, whole or up to its ``cvs``: the same declarations, values,
    diagnostics and cursor as token by token, beside the shapes left to the precise path."""
    vertex = "pv(1, 0, TAN_SMOOTH, (1, 0), TAN_SMOOTH, (1, 0))"
    lines = [
        "pv k0 (2, 1, TAN_FLAT, (1, 0), TAN_FLAT, (1, 0));",
        f"parameter_curve a ( cvs = ( {vertex} ) );",
        "parameter_curve b ( cvs = ( pv(1, 0) ) );",
        f"parameter_curve c ( in = PRE_CYCLE, cvs = ( {vertex} ) );",
        "parameter_curve d ( cvs = ( ) );",
        f"parameter_curve e ( cvs = ( {vertex}, k0 ) );",
        f"pc f(cvs=({vertex}));",
        f"parameter_curve g ( cvs = ( {vertex} ), in = PRE_LINEAR );",
        f"parameter_curve a ( cvs = ( {vertex} ) );",  # declared twice
        f"parameter_curve HIERARCHY ( cvs = ( {vertex} ) );",
        f"parameter_curve h ( cvs = ( {vertex} ) )",
        f"parameter_curve i ( in = PRE_LINEAR, out = POST_CYCLE, cvs = ( {vertex} ) );",
    ]
    text = "DEFINITION\n" + "\n".join(lines) + "\n"
    text += "".join(f"parameter_curve p{i} ( cvs = ( {vertex} ) );\n" for i in range(300))
    fast, precise, fast_scans = _read_both(text, limit, scans)
    assert fast.document is not None and precise.document is not None
    assert repr(fast.document.declarations) == repr(precise.document.declarations)
    for name in ("a", "e", "f", "g", "p0"):
        curve, read_precisely = fast.document.find(name), precise.document.find(name)
        assert isinstance(curve, ParameterCurve) and isinstance(read_precisely, ParameterCurve)
        assert (curve.pre, curve.post) == (read_precisely.pre, read_precisely.post)
        assert curve.numbers.tobytes() == read_precisely.numbers.tobytes()
        assert curve.words.tobytes() == read_precisely.words.tobytes()
    assert fast.counts()[Severity.WARNING] >= 600  # the defaulted ends, counted past the limit
    # A scan after each curve read in a few matches; twenty-four one token by token.
    assert fast_scans < 1_000 < len(scans) - fast_scans, (fast_scans, len(scans))


@pytest.mark.parametrize("limit", [2, 10_000])
def test_plain_parameter_curves_with_an_empty_list_are_those_read_token_by_token(
    limit: int, scans: list[int]
) -> None:
    """``pc pN(cvs=());`` (no vertex, SDL320 from the checks) read in a few matches, with or
    without its ends: the same declarations, shared empty rows and diagnostics as token by
    token (seven scans a curve, and 54 µs, before)."""
    lines = [f"pc p{i}(cvs=());\n" for i in range(300)]
    lines += [f"pc q{i}(in=PRE_LINEAR, out=POST_CYCLE, cvs=( ));\n" for i in range(300)]
    fast, precise, fast_scans = _read_both("DEFINITION\n" + "".join(lines), limit, scans)
    assert fast.document is not None and precise.document is not None
    assert repr(fast.document.declarations) == repr(precise.document.declarations)
    assert fast.counts()[Severity.ERROR] == 600  # SDL320 each
    assert fast_scans < 1_000, fast_scans


@pytest.mark.parametrize("limit", [2, 10_000])
def test_plain_named_items_read_in_one_match_are_those_read_token_by_token(
    limit: int, scans: list[int]
) -> None:
    """``cv u ((1, 2, 3), 1);`` and ``pv k (...);`` in one match: the same items, diagnostics,
    curves that use them and cursor as token by token, beside the shapes left to the precise
    path (an expression, a comment, an unknown tangent, a number too large, a missing ``;``)."""
    vertex = "(1, 0, TAN_FLAT, (-1, 0), TAN_IN_OUT, (1, .5))"
    lines = [
        "cv u0 ((1, -2.5, 3e2), 1);",
        "cv u0 ((4, 5, 6), 1);",  # declared twice
        "cv u1((0,0,0),1.);",
        "cv u2 ((1, 2, 3 + 1), 1);",
        "cv u3 ((1, 2, /* c */ 3), 1);",
        "cv u4 ((1, 2, 1e999), 1);",
        "cv u5 ((1, 2, 3), 1)",
        f"pv k0 {vertex};",
        f"parameter_vertex k1 {vertex} ;",
        "pv k2 (2, 1, TAN_STEP, (-1, 0), TAN_SMOOTH, (1, 0));",
        "pv k3 (3, 1, TAN_WOBBLY, (-1, 0), TAN_FLAT, (1, 0));",
        "pv k4 (4, 1, TAN_FLAT, (-1, 0), TAN_FLAT);",
        "curve c ( degree = 1, knots = (0, 0, 1, 1), cvs = ( u0, u1 ) );",
        "parameter_curve p ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( k0, k2 ) );",
    ]
    many = "".join(f"cv w{i} ((1, 2, 3), 1);\npv v{i} {vertex};\n" for i in range(300))
    # A section title for a name starts that section (last, so the rest is read as DEFINITION).
    text = "DEFINITION\n" + "\n".join(lines) + "\n" + many + "cv HIERARCHY ((1, 2, 3), 1);\n"
    fast, precise, fast_scans = _read_both(text, limit, scans)
    assert to_json(document_model(fast)) == to_json(document_model(precise))
    assert fast.document is not None and precise.document is not None
    assert repr(fast.document.declarations) == repr(precise.document.declarations)
    # A scan after each item read in one match; a dozen or more an item token by token.
    assert fast_scans < 2_000 < len(scans) - fast_scans, (fast_scans, len(scans))


@pytest.mark.parametrize("limit", [2, 10_000])
def test_a_skipped_sections_plain_tokens_are_skipped_as_token_by_token(limit: int, scans: list[int]) -> None:
    """A rendering section's plain tokens are skipped a match at a time: the same diagnostics
    (numbers too large or glued, an unterminated string, braces that close nothing or are never
    closed), directives, sections (names that only look like titles) and document as token by
    token."""
    geometry = "".join(f'  cv(({i}.5, -{i}.25, 1e-3), 1), name{i} = "x }} {{ y";\n' for i in range(300))
    text = (
        "DEFINITION\nscalar s = 1;\nMODEL\n{ curve c ( cvs = (\n"
        + geometry
        + "  /* } */ x // {\n#define Q 1\n  1e999, 1.2.3, 5x, -.5, a/b, MODEL, [1]\n"
        + '  { nested { "open\n } } ) );\n}\n} }\nENVIRONMENT\n{ { { light l ( 1 ) ; } } }\n'
        + "MODEL\n"
        + "".join(f"x{i} = ( 1, 2 ) ; MODELS a.MODEL HIERARCHY# " for i in range(50))
        + "IK MODEL\ncurve 1.5x ;\nHIERARCHY\n{ }\nMODEL { { x"
    )
    fast, precise, fast_scans = _read_both(text, limit, scans)
    assert {"SDL104", "SDL103", "SDL202"} <= {d.code for d in precise.diagnostics} or limit == 2
    assert to_json(document_model(fast)) == to_json(document_model(precise))
    assert fast.document is not None and precise.document is not None
    assert fast.document.directives == precise.document.directives and len(fast.document.directives) == 1
    assert [title for title, _ in fast.document.sections] == [
        "DEFINITION",
        "MODEL",
        "ENVIRONMENT",
        "MODEL",
        "IK",
        "MODEL",
        "HIERARCHY",
        "MODEL",
    ]
    assert fast.document.sections == precise.document.sections
    assert fast_scans < 400 < len(scans) - fast_scans, (fast_scans, len(scans))


@pytest.fixture
def scans(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Where the lexer scans a token from here on (``counted_scans``)."""
    return counted_scans(monkeypatch)


def test_bad_runs_past_the_limit_make_no_token(scans: list[int]) -> None:
    """Ten thousand lines of ``@`` past the limit: counted without a token each (a token a line
    was four times the cost), the cursor set after them once."""
    result = read("DEFINITION\n" + "@\n" * 10_000 + "scalar s = 1;\n", limits=Limits(max_diagnostics=5))
    assert result.counts()[Severity.ERROR] == 10_000 and result.document is not None
    assert "s" in result.document.declarations
    assert len(scans) < 100, len(scans)


def test_plain_skipped_declarations_one_after_another_make_no_token(scans: list[int]) -> None:
    """A thousand ``x;`` and ``light lN;`` lines are read a match each, the cursor set once after
    them (a scan and a dispatch a line were half their cost); the names still declared."""
    lines = "".join(f"x;\nlight l{i} /* a */ ;\n" for i in range(1000))
    result = read("DEFINITION\n" + lines + "light l0;\nscalar s = 1;\n", limits=Limits(max_diagnostics=3000))
    assert result.document is not None and len(result.document.skipped) == 2001
    assert "l999" in result.document.declarations and "s" in result.document.declarations
    assert [d.code for d in result.diagnostics].count("SDL301") == 1  # l0 declared twice
    assert len(scans) < 100, len(scans)


@pytest.mark.parametrize("limit", [3, 10_000])
def test_skipped_declarations_read_in_one_match_are_those_read_token_by_token(limit: int) -> None:
    """``x;`` and ``light l;`` are read in one match: the same declarations, diagnostics and
    cursor as token by token, near the shapes the match must leave alone."""
    lines = [
        "x;",
        "light l ;",
        "cv;",
        "pv p;",
        "shadr /* c */ s // c\n;",
        "k1// a ( 1 );\npv k2 ( 1, 2 );",
        "k3 /* ; */ k4 k5 /* ; */;",
        "x y z;",
        "x 1;",
        "x y",
        "light l;",
        "scalar s = 1;",
        "m n ( 1 );",
        "x;",
    ]
    text = "DEFINITION\n" + "\n".join(lines) + "\nx y;\n@;\nx HIERARCHY;"
    fast = read(text, limits=Limits(max_diagnostics=limit))
    precise = read(text, limits=Limits(max_diagnostics=limit, fast_paths=False))
    assert [(d.code, d.start, d.end, d.message, d.hint) for d in fast.diagnostics] == [
        (d.code, d.start, d.end, d.message, d.hint) for d in precise.diagnostics
    ]
    assert fast.counts() == precise.counts()
    assert fast.document is not None and precise.document is not None
    assert repr(fast.document.skipped) == repr(precise.document.skipped)
    assert repr(fast.document.declarations) == repr(precise.document.declarations)
    assert len(fast.document.skipped) >= 9


@pytest.mark.parametrize("limit", [3, 10_000])
def test_runs_of_nameless_skipped_declarations_are_those_read_token_by_token(limit: int) -> None:
    """Past the limit a run of ``x;`` is kept in one match and a ``finditer`` in it: the same
    declarations, counts and cursor as token by token, up to what stops a run (a keyword, a
    word that starts like one, a section title, a name, a comment or line in between)."""
    units = [
        "x;", "x /* ; */ ;", "x // ;\n;", "a.b#c;", "curvex;", "pcx;", "cv2;", "cv;", "pv;", "pc;",
        "scalar;", "x\r\n;", "x y;", "x;", "@;", "x;",
    ]  # fmt: skip
    text = "DEFINITION\n" + "\n".join(units * 40) + "\nx;x;x;\nHIERARCHY;\nx;"
    fast, precise, _ = _read_both(text, limit)
    assert fast.document is not None and precise.document is not None
    assert repr(fast.document.skipped) == repr(precise.document.skipped)
    assert repr(fast.document.declarations) == repr(precise.document.declarations)
    assert len(fast.document.skipped) >= 400


def test_expressions_follow_precedence() -> None:
    doc = parse(
        "DEFINITION\nscalar a = 2 + 3 * 4 - -2 / (1 + 1);\nscalar b = -a * 2;\nscalar c = ((((1))));\n",
        DiagnosticSink(),
    )
    values = {n: d.value for n, d in doc.declarations.items()}
    assert values == {"a": 15.0, "b": -30.0, "c": 1.0}


def test_numbers_in_lists_may_be_expressions() -> None:
    doc = parse(
        "DEFINITION\nscalar s = 2;\n"
        + curve_text(["pv(s * 2, 1 + 1, TAN_FLAT, (-1, 0), TAN_FLAT, (1, -0))"]),
        DiagnosticSink(),
    )
    curve = doc.declarations["a"]
    assert (
        isinstance(curve, ParameterCurve) and curve.times.tolist() == [4.0] and curve.values.tolist() == [2.0]
    )


def test_motion_curve_and_components_in_any_order() -> None:
    doc = parse("DEFINITION\nmotion_curve m ( c, out = POST_LINEAR, in = PRE_CYCLE );\n", DiagnosticSink())
    path = doc.declarations["m"]
    assert isinstance(path, MotionCurve)
    assert (path.curve, path.pre, path.post) == ("c", Extrapolation.CYCLE, Extrapolation.LINEAR)


def test_nested_and_listed_warps_flatten_to_one_chain() -> None:
    text = 'DEFINITION\nHIERARCHY\n{ type "Dag Node" (); channel "X Rotate" ( a ( w1 ( w2 ), w3 ) ); channel "Y Rotate" ( a ( w1, w2, w3 ) ); }'
    doc = parse(text, DiagnosticSink())
    nested, listed = doc.hierarchy[0].channels
    assert [r.name for r in nested.action.chain()] == ["a", "w1", "w2", "w3"]
    assert [r.name for r in listed.action.chain()] == ["a", "w1", "w2", "w3"]
    assert [w.name for w in nested.action.warps] == ["w1", "w3"]


def test_node_ids_are_paths_of_child_indices() -> None:
    doc = parse("HIERARCHY\n{ { } { { } { } } }\n{ }\n", DiagnosticSink())
    assert [n.id for n in doc.nodes()] == ["0", "0.0", "0.1", "0.1.0", "0.1.1", "1"]


def test_type_statement_arguments() -> None:
    doc = parse(
        'HIERARCHY\n{ type "Curve CV" ( 1 + 1, 3 ); }\n{ type "Dag Node" ( "quoted name" ); }\n',
        DiagnosticSink(),
    )
    first, second = doc.hierarchy
    assert first.arguments == [2.0, 3.0] and second.arguments == ["quoted name"]


@pytest.mark.parametrize(
    ("broken", "expected"),
    [
        ('channel "X Translate" ( a ;', ["SDL201"]),
        ('channel "X Translate" ( a ) ) ;', ["SDL202"]),
        ('channel "X Translate" a );', ["SDL201"]),
        ('channel "X Translate" ( a [X );', ["SDL201"]),
        ("channel X Translate ( a );", ["SDL201"]),
        ('type "Dag Node" ( n ) channel "Y Translate" ( a );', ["SDL201"]),
    ],
)
def test_one_mistake_in_a_block_gives_one_diagnostic(broken: str, expected: list[str]) -> None:
    text = MINIMAL.replace('channel "X Translate" ( a );', broken + '\nchannel "Z Translate" ( a );')
    result = read(text)
    assert [d.code for d in result.diagnostics] == expected
    doc = result.document
    assert doc is not None and "Z Translate" in [c.name for c in doc.hierarchy[0].channels]


@pytest.mark.parametrize(
    "broken",
    [
        "pv(1, 0, TAN_FLAT, (-1, 0) TAN_FLAT, (1, 0))",
        "pv(1, 0, TAN_FLAT, (-1, 0), TAN_FLAT, (1, 0)",
        "pv(1, 0, TAN_FLAT, (-1, 0), TAN_FLAT, 1, 0))",
        "pv 1, 0, TAN_FLAT, (-1, 0), TAN_FLAT, (1, 0))",
    ],
)
def test_a_broken_vertex_loses_only_itself(broken: str) -> None:
    text = "DEFINITION\n" + curve_text([vertex(0, 0), broken, vertex(5, 1)]) + "scalar after = 1;\n"
    result = read(text)
    assert [d.code for d in result.diagnostics if d.severity.value == "error"] == ["SDL201"]
    doc = result.document
    assert doc is not None and "after" in doc.declarations
    curve = doc.declarations["a"]
    assert isinstance(curve, ParameterCurve) and len(curve.times) == 3 and curve.errors == {"SDL201"}


def test_every_independent_mistake_is_reported_in_one_run() -> None:
    text = (FIXTURES / "invalid" / "several-independent-mistakes.sdl").read_text()
    assert [c for c in codes(text) if c != "SDL420"] == [
        "SDL322",
        "SDL341",
        "SDL201",
        "SDL201",
        "SDL410",
        "SDL407",
    ]


def test_broken_declaration_is_still_declared() -> None:
    result = read(
        'DEFINITION\nscalar k = 1 +;\nHIERARCHY\n{ type "Dag Node" (); channel "X Translate" ( k ); }\n'
    )
    assert [d.code for d in result.diagnostics] == ["SDL201"]


def test_unknown_keyword_is_skipped_with_a_hint() -> None:
    (diagnostic,) = [
        d for d in read("DEFINITION\nparamter_curve a ( cvs = () );\n").diagnostics if d.code == "SDL340"
    ]
    assert diagnostic.hint == "did you mean 'parameter_curve'?"


def test_statements_before_any_section_assume_one() -> None:
    assert codes('{ type "Dag Node" (); }\n') == ["SDL203"]


def test_deep_parentheses_do_not_recurse() -> None:
    result = read("DEFINITION\nscalar k = " + "(" * 100_000 + "1" + ")" * 100_000 + ";\nscalar j = 2;\n")
    assert [d.code for d in result.diagnostics] == ["SDL401", "SDL208"]
    assert result.document is not None and "j" in result.document.declarations


def test_deep_warp_chains_do_not_recurse() -> None:
    action = "w(" * 5000 + "w" + ")" * 5000
    result = read(f'DEFINITION\nHIERARCHY\n{{ type "Dag Node" (); channel "X Translate" ( {action} ); }}\n')
    assert "SDL208" in [d.code for d in result.diagnostics]


@pytest.mark.parametrize(
    "number",
    [
        "1e300",
        "1.5e+300",
        "9.999999999999999999e307",
        "1e-300",
        "1e-999",
        "-2.5e-310",
        "1e308",
        "12e300",
        "1.7976931348623157e308",
        "1.8e308",
        "9e309",
        "99e307",
        "1e1000",
        "5e-324",
    ],
)
def test_fast_lists_read_large_exponents_as_the_precise_parser_does(number: str) -> None:
    """The fast path takes exponents up to 307 after one digit (as ``repr`` writes them) and any
    three-digit negative one: never infinity; the rest is read precisely (SDL104 if it overflows)."""
    text = (
        f"DEFINITION\ncurve c ( degree = 1, knots = (0, {number}), "
        f"cvs = ( cv(({number}, 0, 0), 1), cv((1, {number}, 0), 1) ) );\nscalar s = {number};\n"
    )
    fast, precise = read(text), read(text, limits=Limits(fast_paths=False))
    assert [(d.code, d.start) for d in fast.diagnostics] == [(d.code, d.start) for d in precise.diagnostics]
    assert fast.document is not None and precise.document is not None
    curve_fast, curve_precise = fast.document.declarations["c"], precise.document.declarations["c"]
    assert isinstance(curve_fast, Curve) and isinstance(curve_precise, Curve)
    assert curve_fast.cvs.tobytes() == curve_precise.cvs.tobytes()
    assert not np.isinf(curve_fast.cvs).any()
