"""The plain-Python paths of small files (``checks.vertices``, ``evaluate.ranges``) find exactly
what the numpy paths find: the same diagnostics, in the same order, with the same fields, and
the same document (the errors each declaration and channel carries)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from animsdl.documents import document_model, to_json
from animsdl.sdl.checks import actions, vertices
from animsdl.sdl.evaluate import ranges
from animsdl.sdl.model import Extrapolation, ParameterCurve, Tangent
from animsdl.sdl.offsets import make_span
from animsdl.sdl.reading import DEFAULT_LIMITS, Limits, read
from animsdl.sdl.slopes import FEW_PAIRS, array_slopes, slope, slopes
from bench.sdlgen import generate

from .conftest import FIXTURES

FILES = sorted(p for folder in ("valid", "invalid", "fuzz") for p in (FIXTURES / folder).glob("*.sdl"))


def _both(monkeypatch: pytest.MonkeyPatch, data: bytes, limits: Limits = DEFAULT_LIMITS) -> tuple[str, str]:
    """The file's diagnostics and document read with numpy alone, then with Python alone."""
    outputs = []
    for small in (-1, 1 << 62):
        monkeypatch.setattr(vertices, "SMALL_VERTICES", small)
        monkeypatch.setattr(ranges, "SMALL_VERTICES", small)
        monkeypatch.setattr(actions, "SMALL_ITEMS", small)
        result = read(data, "f.sdl", limits)
        diagnostics = [(d.code, d.variant, d.message, d.start, d.end, d.where) for d in result.diagnostics]
        document = to_json(document_model(result)) if result.document is not None else ""
        outputs.append(f"{diagnostics}\n{document}")
    return outputs[0], outputs[1]


@pytest.mark.parametrize("path", FILES, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_the_corpus_reads_the_same_on_both_paths(monkeypatch: pytest.MonkeyPatch, path: Path) -> None:
    options = path.with_suffix(".options.json")
    limits = Limits(**json.loads(options.read_text())) if options.exists() else Limits()
    arrays, plain = _both(monkeypatch, path.read_bytes(), limits)
    assert plain == arrays


def test_a_generated_file_reads_the_same_on_both_paths(monkeypatch: pytest.MonkeyPatch) -> None:
    arrays, plain = _both(monkeypatch, generate(400_000, depth=20).encode())
    assert plain == arrays


def test_curves_checked_in_runs_find_what_all_at_once_finds(monkeypatch: pytest.MonkeyPatch) -> None:
    """The array checks take a file's curves a run of whole curves at a time (``CHUNK_VERTICES``):
    runs of a few vertices find every diagnostic that one run of them all finds (every one
    listed, so the order they are found in cannot change which are)."""
    findings = "".join(
        f"parameter_curve c{i} ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( "
        f"pv(1, 0, TAN_FLAT, (1, {i % 3}), TAN_LINEAR, (0, 0)), pv({1 - i % 2}, 1, TAN_SMOOTH, (1, 2), "
        f"TAN_SMOOTH, (1, -2)), pv(3, 2, TAN_STEP, (0, 1), TAN_FIXED, (1, 1e9)) ) );\n"
        for i in range(200)
    )
    data = (generate(400_000, depth=5) + "\nDEFINITION\n" + findings).encode()
    limits = Limits(max_diagnostics=1_000_000)
    monkeypatch.setattr(vertices, "SMALL_VERTICES", -1)
    outputs = []
    for chunk in (1 << 62, 7, 1):
        monkeypatch.setattr(vertices, "CHUNK_VERTICES", chunk)
        result = read(data, "f.sdl", limits)
        outputs.append([(d.code, d.variant, d.message, d.start, d.end, d.where) for d in result.diagnostics])
    assert len(outputs[0]) > 1_000
    assert outputs[1] == outputs[0] and outputs[2] == outputs[0]


#: Numbers where the two paths could part: zeros of both signs, the vertical clamp, overflows,
#: underflows, equal times, and the ends of the doubles.
_NUMBERS = st.sampled_from(
    ["0", "-0.0", "1", "-1", "2", "0.5", "1e-300", "-1e-300", "1e308", "-1e308", "5729577.95", "3", "1e400"]
) | st.floats(-1e6, 1e6, allow_nan=False).map(repr)
_TANGENTS = st.sampled_from(["TAN_SMOOTH", "TAN_LINEAR", "TAN_FLAT", "TAN_STEP", "TAN_FIXED", "TAN_SLOW"])


@st.composite
def _vertex(draw: st.DrawFn) -> str:
    if draw(st.integers(0, 12)) == 0:
        return draw(st.sampled_from(["k1", "missing"]))  # named: found, or a row left undefined
    time, value, a, b, c, d = (draw(_NUMBERS) for _ in range(6))
    return f"parameter_vertex({time}, {value}, {draw(_TANGENTS)}, ({a}, {b}), {draw(_TANGENTS)}, ({c}, {d}))"


_KNOTS = st.sampled_from(["0", "-0.0", "0.0", "1", "1", "2", "0.5", "3", "-1", "1e400"])


@st.composite
def _nurbs(draw: st.DrawFn, name: str) -> str:
    """A NURBS curve whose knots may be out of order, repeated or of the wrong count."""
    degree = draw(st.integers(1, 3))
    count = draw(st.integers(1, 6))
    knots = draw(st.lists(_KNOTS, min_size=max(0, count + degree - 3), max_size=count + degree + 1))
    if draw(st.booleans()):  # in order, inner knots often repeated (SDL316, SDL317)
        pool = st.sampled_from(["-0.0", "0", "0.0", "1", "1", "1", "2", "2"])
        knots = sorted(
            draw(st.lists(pool, min_size=count + degree - 1, max_size=count + degree - 1)), key=float
        )
    weights = st.sampled_from(["1", "1.0", "0", "-0.0", "-2", "0.5"])
    cvs = ", ".join(f"cv(({i}, {2 * i}, 0), {draw(weights)})" for i in range(count))
    return f"curve {name} ( degree = {degree}, knots = ( {', '.join(knots)} ), cvs = ( {cvs} ) );"


_EXTRAPOLATIONS = ["CONSTANT", "LINEAR", "CYCLE", "OSCILLATE", "IDENTITY"]


@st.composite
def _file(draw: st.DrawFn) -> str:
    count = draw(st.integers(1, 4))
    lines = ["DEFINITION", "parameter_vertex k1 ( 1, 0, TAN_FIXED, (-1, -1), TAN_LINEAR, (1, 1) );"]
    for i in range(count):
        pre, post = draw(st.sampled_from(_EXTRAPOLATIONS)), draw(st.sampled_from(_EXTRAPOLATIONS))
        cvs = ", ".join(draw(st.lists(_vertex(), min_size=0, max_size=6)))
        lines.append(f"parameter_curve c{i} ( in = PRE_{pre}, out = POST_{post}, cvs = ( {cvs} ) );")
    for i in range(draw(st.integers(0, 2))):
        lines.append(draw(_nurbs(f"p{i}")))
        lines.append(f"motion_curve m{i} ( p{i}, in = PRE_CONSTANT, out = POST_CONSTANT );")
    lines += ["HIERARCHY", "{", 'type "Dag Node" ( n );']
    for i in range(count):
        warps = " ( ".join(f"c{j}" for j in range(i + 1, count))
        chain = f"c{i} ( {warps}{' )' * (count - i - 2)} )" if warps else f"c{i}"
        lines.append(f'channel "X Translate" ( {chain} );' if i == 0 else f'channel "Y Scale" ( c{i} );')
    lines.append("}")
    return "\n".join(lines) + "\n"


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=_file())
def test_generated_curves_read_the_same_on_both_paths(monkeypatch: pytest.MonkeyPatch, text: str) -> None:
    arrays, plain = _both(monkeypatch, text.encode())
    assert plain == arrays


_VALUES = st.sampled_from([0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, 1e300, -1e300, 5729577.95]) | st.floats(
    -1e3, 1e3, allow_nan=False
)


@st.composite
def _warp(draw: st.DrawFn) -> ParameterCurve:
    """A curve in time order (equal times too), as a time warp that SDL413 judges."""
    times = sorted(draw(st.lists(st.sampled_from([0.0, 1.0, 2.5, 3.0, 7.0, 1e300]) | _VALUES, max_size=7)))
    n = len(times)

    def column(size: int) -> np.ndarray:
        return np.array(draw(st.lists(_VALUES, min_size=size, max_size=size)), dtype=np.float64)

    types = st.lists(st.sampled_from(list(Tangent)), min_size=n, max_size=n)
    return ParameterCurve.from_columns(
        "w",
        make_span(0, 1),
        make_span(0, 1),
        pre=draw(st.sampled_from(list(Extrapolation))),
        post=draw(st.sampled_from(list(Extrapolation))),
        times=np.array(times, dtype=np.float64),
        values=column(n),
        in_types=np.array(draw(types), dtype=np.int8),
        out_types=np.array(draw(types), dtype=np.int8),
        in_tangents=column(2 * n).reshape(n, 2),
        out_tangents=column(2 * n).reshape(n, 2),
    )


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(warp=_warp(), low=_VALUES, length=st.sampled_from([0.0, 1.0, 5.0, 1e300]))
def test_a_warp_runs_backwards_alike_on_both_paths(
    monkeypatch: pytest.MonkeyPatch, warp: ParameterCurve, low: float, length: float
) -> None:
    found = []
    for small in (-1, 1 << 62):
        monkeypatch.setattr(ranges, "SMALL_VERTICES", small)
        monkeypatch.setattr(actions, "SMALL_ITEMS", small)
        found.append(ranges.backwards_interval(warp, low, low + length))
    assert found[0] == found[1]


@pytest.mark.parametrize(
    "x", [0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e308, -1e308, 5e-324, math.inf, -math.inf, math.nan]
)
def test_one_slope_is_the_slope_of_the_arrays(x: float) -> None:
    ys = [0.0, -0.0, 1.0, -2.0, 5729577.95, 1e308, -1e308, 5e-324, math.inf, -math.inf, math.nan]
    pairs = np.array([(x, y) for y in ys])
    expected = array_slopes(pairs).tolist()
    got = [slope(x, y) for y in ys]
    assert [repr(v) for v in got] == [repr(v) for v in expected]
    for first in range(0, len(ys), FEW_PAIRS):  # a few pairs at once go one at a time
        few = pairs[first : first + FEW_PAIRS]
        assert [repr(v) for v in slopes(few).tolist()] == [repr(v) for v in array_slopes(few).tolist()]


_SLOPES = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1.00001,
    1.0001,
    2e4,
    2.00001e4,
    1e308,
    -1e308,
    math.inf,
    -math.inf,
    math.nan,
]


@pytest.mark.parametrize("a", _SLOPES)
def test_two_slopes_agree_as_the_arrays_do(a: float) -> None:
    got = [vertices._agrees(a, b) for b in _SLOPES]
    expected = vertices._agree(np.full(len(_SLOPES), a), np.array(_SLOPES)).tolist()
    assert got == expected


def test_a_warp_between_the_largest_doubles_varies_on_both_paths(monkeypatch: pytest.MonkeyPatch) -> None:
    """Values 1e308 and -1e308: their range overflows, so whether they vary is max > min (the
    arrays' ``ptp`` warned of the overflow, an error in the suite, as hypothesis found)."""
    text = (
        "DEFINITION\nparameter_curve w ( in = PRE_CONSTANT, out = POST_OSCILLATE, cvs = (\n"
        "  pv(0, 1e308, TAN_LINEAR, (1, 0), TAN_LINEAR, (1, 0)), pv(1, -1e308, TAN_STEP, (1, 0), TAN_STEP, (1, 0)) ) );\n"
        "parameter_curve c ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (\n"
        "  pv(0, 0, TAN_LINEAR, (1, 1), TAN_LINEAR, (1, 1)), pv(5, 5, TAN_LINEAR, (1, 1), TAN_LINEAR, (1, 1)) ) );\n"
        'HIERARCHY\n{ type "Dag Node" ( n ); channel "X Translate" ( c ( w ) ); }\n'
    )
    arrays, plain = _both(monkeypatch, text.encode())
    assert arrays == plain and "SDL413" in arrays
