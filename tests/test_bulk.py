"""The compiled loop of bulk lists against the regular expressions and numpy it replaces: the
same runs, the same numbers to the bit (``float``'s), the same documents and diagnostics."""

from __future__ import annotations

import struct
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.documents import document_model, to_json
from animsdl.sdl.model import TANGENT_WORDS, FloatArray, IntArray
from animsdl.sdl.reading import Result, read
from animsdl.sdl.syntax import bulk
from animsdl.sdl.syntax.buffers import Buffers
from animsdl.sdl.syntax.lists import CVS, KNOTS, VERTICES, ListSpec

from .fuzzing import compiled_lists as _compiled
from .test_corpus import INVALID, VALID
from .test_parser import _LONG_NUMBERS, _lists_with


@pytest.fixture(scope="module", autouse=True)
def _scanner() -> Iterator[None]:
    assert bulk.compiled() is not None, "numba is a dependency: the loop must compile"
    yield


_DIGITS = st.text("0123456789", max_size=24) | st.sampled_from(
    ["0" * 40, "0" * 199 + "1", "9" * 200, "1" * 201]
)


@st.composite
def _numbers(draw: st.DrawFn) -> str:
    """Numbers of every shape: any double as ``repr`` writes it (denormals, 17 digits, large
    exponents), and digits, points, exponents and signs put together, some glued to junk."""
    if draw(st.booleans()):
        return repr(draw(st.floats(allow_nan=False, allow_infinity=False)))
    text = draw(st.sampled_from(["", "-", "-", "+"])) + draw(_DIGITS)
    if draw(st.booleans()):
        text += "." + draw(_DIGITS)
    if draw(st.booleans()):
        text += draw(st.sampled_from("eE")) + draw(st.sampled_from(["", "-", "+"]))
        text += draw(st.text("0123456789", max_size=4) | st.sampled_from(["307", "308", "199", "324"]))
    return text + draw(st.sampled_from(["", "", "", "", "x", ".", "e", "#", "\u00e9", "1.2", "+1"]))


_BLANKS = st.sampled_from(["", "", " ", "  ", "\n", "\t ", "\r\n", "\f\v"])
_TANGENTS = st.sampled_from([*TANGENT_WORDS, "TAN_FLATX", "TAN_FLA", "TAN_STEPS", "TAN_inout"])


@st.composite
def _items(draw: st.DrawFn, spec: ListSpec) -> str:
    def tokens(*parts: str) -> str:
        return "".join(part + draw(_BLANKS) for part in parts)

    number = _numbers()
    if spec is KNOTS:
        return draw(number)
    if spec is CVS:
        word = draw(st.sampled_from(["cv", "cv", "cv", "cvs", "CV"]))
        return tokens(
            word, "(", "(", draw(number), ",", draw(number), ",", draw(number), ")", ",", draw(number), ")"
        )
    word = draw(st.sampled_from(["pv", "parameter_vertex", "pv", "pvv", "parameter_vertexx"]))
    n = [draw(number) for _ in range(6)]
    tangents = [draw(_TANGENTS), draw(_TANGENTS)]
    return tokens(
        word, "(", n[0], ",", n[1], ",", tangents[0], ",", "(", n[2], ",", n[3], ")", ",",
        tangents[1], ",", "(", n[4], ",", n[5], ")", ")",
    )  # fmt: skip


def _run(text: str, spec: ListSpec, compiled: bool) -> tuple[int, int, FloatArray, IntArray]:
    """The run at the start of ``text`` matched, kept and converted: ``(end, items, numbers,
    keywords)``."""
    got: list[tuple[FloatArray, IntArray]] = []
    with _compiled(compiled):
        buffers = Buffers(text)
        end, count = buffers.match(spec, 0)
        if not count:  # nothing to deliver: a list's target keeps its kind's empty rows
            return end, 0, np.zeros((0, spec.width)), np.zeros((0, spec.words), np.int8)
        part = buffers.keep(spec, 0, end, count)
        buffers.deliver(spec, part, lambda _, numbers, words: got.append((numbers, words)), None)
        buffers.finish()
    return end, count, *got[0]


def _bits(numbers: FloatArray) -> list[bytes]:
    """Each number's 8 bytes: -0.0 is not 0.0, and every bit counts."""
    return [struct.pack("<d", x) for x in np.asarray(numbers, dtype=np.float64).ravel()]


@settings(max_examples=400, deadline=None)
@given(st.data())
def test_the_loop_matches_the_runs_and_converts_them_as_the_expressions_and_numpy(
    data: st.DataObject,
) -> None:
    spec = data.draw(st.sampled_from([VERTICES, CVS, KNOTS]))
    items = data.draw(st.lists(_items(spec), min_size=1, max_size=6))
    separators = [data.draw(st.sampled_from([",", ", ", " ,\n", ";", ",,", ""])) for _ in items]
    text = "".join(item + separator for item, separator in zip(items, separators, strict=True))
    text += data.draw(st.sampled_from(["", ")", " )", ",", "\u00e9"]))
    end, count, numbers, words = _run(text, spec, compiled=True)
    expected_end, expected_count, expected_numbers, expected_words = _run(text, spec, compiled=False)
    assert (end, count) == (expected_end, expected_count)
    assert _bits(numbers) == _bits(expected_numbers)
    assert words.tolist() == expected_words.tolist()


@pytest.mark.parametrize(
    "number",
    [
        "0", "-0", "-0.0e5", "0.1", "1e22", "1e23", "9007199254740992", "9007199254740993",
        "123456789012345678", "1.7976931348623157e308", "2.2250738585072014e-308", "4.9e-324",
        "5e-324", "1e-400", "0.30000000000000004", "1." + "0" * 30, "." + "9" * 30, "1e+99", "9.9e307",
        "1" + "0" * 199, "-" + "9" * 200 + ".5",
    ],
)  # fmt: skip
def test_every_number_is_floats_to_the_bit(number: str) -> None:
    """Exact by one operation, or handed back to ``float``: the same bits as ``float`` either way."""
    text = f"{number}, {number})"
    end, count, numbers, _ = _run(text, KNOTS, compiled=True)
    assert (end, count) == _run(text, KNOTS, compiled=False)[:2]
    if number == "1.7976931348623157e308":  # an exponent of 308: read precisely (it may overflow)
        assert count == 0
    else:
        assert (end, count) == (text.index(")"), 2)
        assert _bits(numbers) == _bits(np.array([float(number)] * 2))


def _documents(text: str | bytes) -> tuple[list[tuple[str, int, int, str]], str]:
    """Diagnostics and document model of ``text``, the same with the loop and without.

    numpy's warnings are silenced: a CV weight such as 1.8e16 makes the arc length divide by
    zero (on main too, with or without the loop); only the equality is this test's concern."""
    results = []
    for on in (True, False):
        with _compiled(on):
            result: Result = read(text, "t.sdl")
        with np.errstate(all="ignore"):
            model = to_json(document_model(result))
        results.append(([(d.code, d.start, d.end, d.message) for d in result.diagnostics], model))
    assert results[0] == results[1]
    return results[0]


@pytest.mark.parametrize("path", VALID + INVALID, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_the_fixtures_read_the_same_with_the_loop_and_without(path: Path) -> None:
    _documents(path.read_bytes())


@settings(max_examples=200, deadline=None)
@given(_LONG_NUMBERS | _numbers(), st.integers(0, 12))
def test_numbers_too_large_for_a_double_are_sdl104_with_the_loop_too(number: str, slot: int) -> None:
    diagnostics, _ = _documents(_lists_with(number, slot))
    if (
        "e" not in number.lower()
        and "." not in number
        and len(number.lstrip("-")) > 309
        and number.lstrip("-").isdigit()
    ):
        assert any(code == "SDL104" for code, *_ in diagnostics)


def test_positions_after_text_that_is_not_ascii_are_the_same() -> None:
    """A character outside ASCII is one byte for the loop: what follows it keeps its offsets."""
    text = (
        "DEFINITION // caf\u00e9 \u201cquoted\u201d \U0001f600\n"
        "curve c ( degree = 1, knots = (0, 1, 2 3), cvs = ( cv((1, 2, 3), 1), cv((1, 2, 3)) ) );\n"
        "parameter_curve p ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( "
        "pv(0, 1, TAN_FLAT, (1, 0), TAN_FLAT, (1, 0)), pv(1, 2, TAN_FLAT, (1, 0), TAN_FLOT, (1, 0)) ) );\n"
    )
    diagnostics, _ = _documents(text)
    assert {code for code, *_ in diagnostics} >= {"SDL201", "SDL322"}


@st.composite
def _parameter_curve(draw: st.DrawFn) -> str:
    """A parameter curve written plainly, or nearly: each part as Alias writes it or not."""

    def one(*choices: str) -> str:
        return draw(st.sampled_from(choices))

    keyword = one("parameter_curve", "pc", "pc", "pcs", "parameter_curvex")
    name = one("a", "b", "node#1.X_Translate", "_n", "DEFINITION", "IK", "HIERARCHY", "MODEL", "1a", "a(")
    pre = one(
        "PRE_CONSTANT",
        "PRE_LINEAR",
        "PRE_CYCLE",
        "PRE_OSCILLATE",
        "PRE_IDENTITY",
        "PRE_CYCLEX",
        "POST_LINEAR",
    )
    post = one(
        "POST_CONSTANT", "POST_LINEAR", "POST_OSCILLATE", "POST_CYCLE", "POST_IDENTITY", "POST_LINEAR1"
    )
    heads = [
        f"in = {pre}, out = {post}, ",
        f"in={pre},out={post},",
        f"out = {post}, in = {pre}, ",
        f"in = {pre}, ",
    ]
    head = one(*heads) if draw(st.integers(0, 3)) == 0 else heads[0]
    vertices = draw(st.lists(_items(VERTICES), min_size=0, max_size=3))
    if draw(st.integers(0, 2)):
        vertices = [
            "pv(1, 2, TAN_FLAT, (1, 0), TAN_SMOOTH, (1, -0.5))",
            "pv(2.5, 3e-5, TAN_FIXED, (1, 1), TAN_STEP, (1, 0))",
        ]
    tail = one(") );", ") );", "));", ")\n)\n;", ") )", ") ) );", ")", ") ); ;")
    blank = one(" ", " ", "\n", "\t", "")
    return f"{keyword}{blank}{name} ( {head}cvs = ( {', '.join(vertices)} {tail}"


@settings(max_examples=300, deadline=None)
@given(st.lists(_parameter_curve(), min_size=1, max_size=6), st.data())
def test_parameter_curves_read_in_one_call_as_one_by_one(curves: list[str], data: st.DataObject) -> None:
    """The loop reads plain curves one after another in one call: every other curve, and what
    stands between them (comments, directives, stray characters), is read as without it."""
    between = [
        data.draw(
            st.sampled_from(["\n", "\n", " ", "", "// c\n", "/* c */", '\n#include "x"\n', "\n;\n", "}"])
        )
        for _ in curves
    ]
    text = "DEFINITION\n" + "".join(curve + gap for curve, gap in zip(curves, between, strict=True))
    text += data.draw(st.sampled_from(["", '\nHIERARCHY\n{ channel "X Translate" ( a ); }\n']))
    _documents(text)


def test_a_long_file_of_plain_curves_is_read_as_without_the_loop() -> None:
    """Many curves and long lists: the loop's calls stop and resume where its tables fill up."""
    from bench.sdlgen import generate

    _documents(generate(3_000_000).encode())


@pytest.mark.parametrize(("kind", "tail"), [(bulk.CV, "cv((0.0,"), (bulk.VERTEX, "pv(1, 2,")])
def test_the_loop_writes_nothing_when_no_item_fits(kind: int, tail: str) -> None:
    """Rows are sized by the text left (``bulk.most``): at the end of a truncated file that is
    none, and the first item, written as it was read, went past the rows (heap corruption in
    the server; the fuzzer found it with NUMBA_BOUNDSCHECK=1). Rows of one item, limit 0: none
    of it may be touched."""
    scanner = bulk.compiled()
    if scanner is None:
        pytest.skip("numba is not installed")
    numbers, words = np.full(8, -7.0), np.full(4, -1, np.int8)
    fallback = np.full((8, 3), -1, np.int64)
    assert bulk.most(kind, len(tail)) == 0
    end, count, handed = scanner.run(bulk.text_bytes(tail), 0, kind, 0, numbers, words, fallback, 0, 0)
    assert (end, count, handed) == (0, 0, 0)
    assert (numbers == -7.0).all() and (words == -1).all() and (fallback == -1).all()


def test_a_run_found_nowhere_is_not_looked_for_again_at_the_same_place(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A fast path that gives up at a list's first item (``pv(1, 0)``, broken) leaves the list
    to the precise path, which first tries the same run there: that second try is answered
    from the first, with no call of the loop, and a list elsewhere is still looked for."""
    scanner = bulk.compiled()
    assert scanner is not None, "numba is a dependency: the loop must compile"
    calls: list[int] = []

    class Counting:
        def run(self, *arguments: object) -> tuple[int, int, int]:
            calls.append(int(arguments[1]))  # type: ignore[call-overload]
            return scanner.run(*arguments)

    monkeypatch.setattr(bulk, "active", Counting)
    text = (
        "DEFINITION\nparameter_curve b ( cvs = ( pv(1, 0) ) );\nparameter_curve c ( cvs = ( pv(2, 0) ) );\n"
    )
    result = read(text, "b.sdl")
    assert [d.code for d in result.diagnostics].count("SDL201") == 2
    assert calls == [text.index("pv(1"), text.index("pv(2")]
