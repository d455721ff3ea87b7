"""Parameter curves against the scalar reference (language reference §3.3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.sdl.evaluate.hermite import CurveEvaluator
from animsdl.sdl.model import EXTRAPOLATION_WORDS, TANGENT_WORDS, Extrapolation, ParameterCurve
from animsdl.sdl.offsets import make_span

from . import reference
from .reference import Vertex

KINDS = ["CONSTANT", "LINEAR", "CYCLE", "OSCILLATE", "IDENTITY"]
TANGENTS = [
    "TAN_SMOOTH",
    "TAN_LINEAR",
    "TAN_FLAT",
    "TAN_STEP",
    "TAN_SLOW",
    "TAN_INOUT",
    "TAN_FAST",
    "TAN_FIXED",
]


def build(vertices: list[Vertex], pre: str, post: str) -> ParameterCurve:
    rows = np.array([[v.time, v.value, v.in_x, v.in_y, v.out_x, v.out_y] for v in vertices], dtype=float)
    return ParameterCurve.from_columns(
        "c",
        make_span(0, 0),
        make_span(0, 0),
        EXTRAPOLATION_WORDS[f"PRE_{pre}"][1],
        EXTRAPOLATION_WORDS[f"POST_{post}"][1],
        rows[:, 0].copy(),
        rows[:, 1].copy(),
        np.array([TANGENT_WORDS[v.in_type] for v in vertices], np.int8),
        np.array([TANGENT_WORDS[v.out_type] for v in vertices], np.int8),
        rows[:, 2:4].copy(),
        rows[:, 4:6].copy(),
    )


def scale(vertices: list[Vertex], times: np.ndarray) -> float:
    """The size of the terms a value is made of, for a relative tolerance."""
    slopes = [abs(reference.slope(v.in_x, v.in_y)) for v in vertices] + [
        abs(reference.slope(v.out_x, v.out_y)) for v in vertices
    ]
    span = max(v.time for v in vertices) - min(v.time for v in vertices)
    reach = float(np.max(np.abs(times))) + span
    return max(1.0, max(abs(v.value) for v in vertices) + max(slopes) * max(span, reach))


def check(vertices: list[Vertex], pre: str, post: str, times: np.ndarray, *, ordered: bool = False) -> None:
    got = CurveEvaluator(build(vertices, pre, post))(times, ordered=ordered)
    expected = np.array([reference.parameter_curve(vertices, pre, post, float(t)) for t in times])
    tolerance = 1e-9 * scale(vertices, times)
    np.testing.assert_allclose(got, expected, rtol=0, atol=tolerance)


_finite = dict(allow_nan=False, allow_infinity=False)


@st.composite
def curves(draw: st.DrawFn) -> tuple[list[Vertex], str, str]:
    count = draw(st.integers(1, 10))
    time = draw(st.floats(-50, 50, **_finite))
    vertices = []
    for i in range(count):
        if i:
            repeat = draw(st.integers(0, 9)) == 0
            time += 0.0 if repeat else draw(st.floats(0.01, 20, **_finite))
        pair = []
        for _ in range(2):
            x = draw(st.sampled_from([0.0, 1.0, -1.0]) | st.floats(-3, 3, **_finite))
            y = draw(st.floats(-5, 5, **_finite))
            if x == 0 and y == 0:
                y = 1.0
            pair.append((x, y))
        vertices.append(
            Vertex(
                time,
                draw(st.floats(-100, 100, **_finite)),
                draw(st.sampled_from(TANGENTS)),
                *pair[0],
                draw(st.sampled_from(TANGENTS)),
                *pair[1],
            )
        )
    return vertices, draw(st.sampled_from(KINDS)), draw(st.sampled_from(KINDS))


@settings(max_examples=400)
@given(curves(), st.data())
def test_random_curves_agree_with_the_reference(
    curve: tuple[list[Vertex], str, str], data: st.DataObject
) -> None:
    vertices, pre, post = curve
    first, last = vertices[0].time, vertices[-1].time
    period = max(last - first, 1.0)
    lows, highs = first - 3.5 * period, last + 3.5 * period
    random = data.draw(st.lists(st.floats(lows, highs, **_finite), min_size=1, max_size=40))
    exact = (
        [v.time for v in vertices]
        + [last + k * period for k in (1, 2)]
        + [first - k * period for k in (1, 2)]
    )
    times = np.array(random + exact)
    check(vertices, pre, post, times)
    check(vertices, pre, post, np.sort(times), ordered=True)


def _flat(points: list[tuple[float, float]], kind: str = "TAN_FLAT") -> list[Vertex]:
    return [Vertex(t, v, kind, -1.0, 0.0, kind, 1.0, 0.0) for t, v in points]


BOUNDARY = _flat([(0, 0), (4, 8), (10, 2)])


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(
    "offset", [0.0, 1e-9, -1e-9, 10.0, 20.0, -10.0, -20.0, 10 + 1e-9, -10 - 1e-9, 3.0, -3.0]
)
def test_every_extrapolation_at_its_boundaries(kind: str, offset: float) -> None:
    """``tl``, ``tl + k·R``, ``tf - k·R`` and ``tl ± 1e-9`` for every type, both sides."""
    for base in (10.0, 0.0):
        check(BOUNDARY, kind, kind, np.array([base + offset]))


def test_cycle_boundary_takes_the_first_value_and_tl_the_last() -> None:
    curve = CurveEvaluator(build(BOUNDARY, "CYCLE", "CYCLE"))
    assert curve(np.array([10.0, 20.0, 30.0, -10.0, 0.0])).tolist() == [2.0, 0.0, 0.0, 0.0, 0.0]


def test_oscillate_runs_back_on_odd_cycles() -> None:
    line = [Vertex(t, t, "TAN_LINEAR", 1, 1, "TAN_LINEAR", 1, 1) for t in (0.0, 10.0)]
    curve = CurveEvaluator(build(line, "OSCILLATE", "OSCILLATE"))
    assert curve(np.array([12.0, 18.0, 22.0, -2.0, -12.0])).tolist() == pytest.approx(
        [8.0, 2.0, 2.0, 2.0, 8.0]
    )


def test_step_out_tangent_holds_until_the_next_vertex() -> None:
    vertices = [
        Vertex(0, 1, "TAN_STEP", 1, 0, "TAN_STEP", 1, 0),
        Vertex(5, 3, "TAN_SMOOTH", 1, 0, "TAN_SMOOTH", 1, 0),
    ]
    curve = CurveEvaluator(build(vertices, "CONSTANT", "CONSTANT"))
    assert curve(np.array([0.0, 2.5, 5 - 1e-12, 5.0])).tolist() == [1.0, 1.0, 1.0, 3.0]


def test_step_in_tangent_alone_changes_nothing() -> None:
    smooth = _flat([(0, 0), (10, 10)], "TAN_SMOOTH")
    stepped_in = [smooth[0], Vertex(10, 10, "TAN_STEP", -1, 0, "TAN_SMOOTH", 1, 0)]
    times = np.linspace(0, 10, 11)
    a = CurveEvaluator(build(smooth, "CONSTANT", "CONSTANT"))(times)
    b = CurveEvaluator(build(stepped_in, "CONSTANT", "CONSTANT"))(times)
    assert a.tolist() == b.tolist()


def test_vertical_tangent_uses_the_clamped_slope() -> None:
    vertices = [
        Vertex(0, 0, "TAN_FIXED", 1, 0, "TAN_FIXED", 0, 1),
        Vertex(1, 0, "TAN_FIXED", 1, 0, "TAN_FIXED", 1, 0),
    ]
    check(vertices, "CONSTANT", "LINEAR", np.linspace(-1, 2, 31))
    value = CurveEvaluator(build(vertices, "CONSTANT", "CONSTANT"))(np.array([0.5]))[0]
    assert value == pytest.approx(0.125 * 5729577.95)


@pytest.mark.parametrize("kind", KINDS)
def test_a_single_vertex_curve(kind: str) -> None:
    vertices = [Vertex(3, 7, "TAN_FIXED", 1, 2, "TAN_FIXED", 2, 1)]
    times = np.array([-10.0, 0.0, 3.0, 5.0, 100.0])
    check(vertices, kind, kind, times)
    values = CurveEvaluator(build(vertices, kind, kind))(times)
    expected = {
        "CONSTANT": [7, 7, 7, 7, 7],
        "CYCLE": [7, 7, 7, 7, 7],
        "OSCILLATE": [7, 7, 7, 7, 7],
        "LINEAR": [7 - 26, 7 - 6, 7, 7 + 1, 7 + 48.5],
        "IDENTITY": [-6, 4, 7, 9, 104],
    }[kind]
    assert values.tolist() == pytest.approx(expected)


def test_equal_times_keep_the_later_vertex() -> None:
    """As in Alias, where a key set at a time that has one replaces it (reference §3.3)."""
    vertices = _flat([(0, 0), (5, 1), (5, 9), (10, 2)])
    curve = CurveEvaluator(build(vertices, "CONSTANT", "CONSTANT"))
    assert curve(np.array([5.0]))[0] == 9.0
    without_earlier = CurveEvaluator(build(_flat([(0, 0), (5, 9), (10, 2)]), "CONSTANT", "CONSTANT"))
    grid = np.linspace(-1, 11, 49)
    assert curve(grid).tolist() == without_earlier(grid).tolist()
    check(vertices, "CONSTANT", "CONSTANT", grid)
    three = _flat([(0, 0), (5, 1), (5, 4), (5, 9), (10, 2)])
    assert (
        CurveEvaluator(build(three, "CONSTANT", "CONSTANT"))(grid).tolist() == without_earlier(grid).tolist()
    )


def test_sorted_grid_path_equals_the_general_one() -> None:
    rng = np.random.default_rng(5)
    times = np.cumsum(rng.uniform(0.1, 2, 200))
    vertices = [
        Vertex(
            float(t),
            float(rng.normal()),
            "TAN_SMOOTH",
            1,
            float(rng.normal()),
            "TAN_SMOOTH",
            1,
            float(rng.normal()),
        )
        for t in times
    ]
    curve = CurveEvaluator(build(vertices, "LINEAR", "CYCLE"))
    grid = np.linspace(times[0], times[-1], 100_000)
    assert np.array_equal(curve(grid, ordered=True), curve(grid, ordered=False))


def test_the_extrapolation_enum_covers_the_reference_kinds() -> None:
    assert [e.name for e in Extrapolation] == KINDS
