"""The compiled loops against the numpy path they replace: the same values, any times."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.app import create_app
from animsdl.sdl.evaluate import kernels
from animsdl.sdl.evaluate.hermite import CurveEvaluator
from animsdl.sdl.evaluate.nurbs import Nurbs
from animsdl.sdl.evaluate.paths import PathEvaluator, curve_length
from animsdl.sdl.model import Extrapolation
from animsdl.sdl.syntax import bulk
from animsdl.settings import Settings

from .reference import Vertex
from .test_curves import KINDS, build, curves
from .test_nurbs import alias_curves, make_curve

_finite = dict(allow_nan=False, allow_infinity=False)


@pytest.fixture(scope="module")
def loops() -> kernels.Kernels:
    loops = kernels.compiled()
    assert loops is not None, "numba is a dependency: the loops must compile"
    return loops


@pytest.fixture(autouse=True)
def _active(loops: kernels.Kernels, monkeypatch: pytest.MonkeyPatch) -> None:
    """The loops in use for one test only: the rest of the suite keeps whichever path it had."""
    monkeypatch.setattr(kernels, "_ACTIVE", loops)


def _same(got: np.ndarray, expected: np.ndarray) -> None:
    """Equal to 1e-12 relative (in practice to the bit: the arithmetic is the same)."""
    assert got.shape == expected.shape
    assert np.array_equal(np.isnan(got), np.isnan(expected))
    finite = ~np.isnan(expected)
    np.testing.assert_allclose(got[finite], expected[finite], rtol=1e-12, atol=0)


@settings(max_examples=300)
@given(curves(), st.data())
def test_a_curve_gives_the_numpy_values_at_any_times(
    curve: tuple[list[Vertex], str, str], data: st.DataObject
) -> None:
    vertices, pre, post = curve
    evaluator = CurveEvaluator(build(vertices, pre, post))
    first, last = vertices[0].time, vertices[-1].time
    period = max(last - first, 1.0)
    random = data.draw(
        st.lists(st.floats(first - 40 * period, last + 40 * period, **_finite), min_size=1, max_size=60)
    )
    odd = [np.nan, np.inf, -np.inf, first, last, first - period, last + period]
    times = np.array(random + [v.time for v in vertices] + odd)
    for ordered, batch in ((False, times), (True, np.sort(times))):
        with np.errstate(invalid="ignore"):  # numpy's divmod of an infinite time
            expected = evaluator.numpy_values(batch, ordered=ordered)
        _same(evaluator(batch, ordered=ordered), expected)


@pytest.mark.parametrize("pre", KINDS)
@pytest.mark.parametrize("post", KINDS)
def test_a_cycled_grid_and_random_times_give_the_numpy_values(pre: str, post: str) -> None:
    """Ten periods either side of a 40-vertex curve: sorted runs per period, and scattered."""
    rng = np.random.default_rng(16)
    times = np.cumsum(rng.uniform(0.1, 3.0, 40))
    vertices = [
        Vertex(float(t), float(rng.normal()), "TAN_SMOOTH", 1.0, 0.5, "TAN_FIXED", 1.0, float(rng.normal()))
        for t in times
    ]
    evaluator = CurveEvaluator(build(vertices, pre, post))
    span = times[-1] - times[0]
    grid = np.linspace(times[0] - 10 * span, times[-1] + 10 * span, 50_001)
    scattered = rng.permutation(grid)
    _same(evaluator(grid, ordered=True), evaluator.numpy_values(grid, ordered=True))
    _same(evaluator(scattered), evaluator.numpy_values(scattered))


def test_vertices_crowded_in_one_bucket_are_found_by_bisection() -> None:
    """A thousand vertices within 1e-6 and one far away: the bucket holds them all, and a
    sample there walks a few steps, then bisects, to the same segment numpy finds."""
    times = np.concatenate((np.linspace(0.0, 1e-6, 1000), [1000.0]))
    vertices = [
        Vertex(float(t), float(i % 7), "TAN_LINEAR", 1.0, 0.0, "TAN_LINEAR", 1.0, 0.0)
        for i, t in enumerate(times)
    ]
    evaluator = CurveEvaluator(build(vertices, "CONSTANT", "CONSTANT"))
    samples = np.random.default_rng(1).uniform(-1e-7, 1.1e-6, 20_000)
    _same(evaluator(samples), evaluator.numpy_values(samples))


@settings(max_examples=60, deadline=None)
@given(
    alias_curves(max_degree=7),
    st.sampled_from(list(Extrapolation)),
    st.sampled_from(list(Extrapolation)),
    st.integers(0, 2**32 - 1),
)
def test_a_path_gives_the_numpy_points_through_its_table(
    curve: tuple[int, list[float], np.ndarray], pre: Extrapolation, post: Extrapolation, seed: int
) -> None:
    """Batches above the direct (Newton) size go through the inverse table: the loop and numpy
    agree there, beyond both ends and on NaN."""
    degree, knots, cvs = curve
    path = PathEvaluator(Nurbs(make_curve(degree, knots, cvs)), pre, post)
    rng = np.random.default_rng(seed)
    percents = np.concatenate((rng.uniform(-350, 450, 4000), [np.nan, 0.0, 100.0, -100.0, 200.0]))
    _same(path(percents), path.numpy_points(percents))


def _adversarial_table(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An inverse table and knot spans made to trip a bucketed search: pieces of widths over
    six decades, runs of equal breaks, breaks on the buckets' own edges; parameters that end a
    piece on the next span's start, and pieces that cover many spans."""
    pieces = 300
    widths = 10.0 ** rng.uniform(-6, 0, pieces)
    widths[rng.integers(0, pieces, 30)] = 0.0
    # Not from 0 (as a path's table is): x - origin then rounds, and a bucket's edges with it.
    breaks = -rng.uniform(0.5, 2) + np.concatenate(([0.0], np.cumsum(widths)))
    _, origin, inverse = kernels._piece_buckets(breaks)
    # Breaks within a few ulps of buckets' edges (the same number of pieces, the same ends:
    # the same buckets).
    edges = origin + rng.integers(1, 4 * pieces, 60) / inverse
    ulps = np.spacing(edges) * rng.integers(-6, 7, 60)
    breaks[rng.choice(np.arange(1, pieces), 60, replace=False)] = edges + ulps
    breaks = np.sort(breaks)
    starts = np.sort(rng.uniform(0, 10, 60))
    starts[0] = 0.0
    u = np.sort(np.concatenate((rng.uniform(0, 10, pieces - 1 - 20), rng.choice(starts[1:], 20))))
    u = np.concatenate(([0.0], u, [10.0]))
    ds = np.diff(breaks)
    rows = np.column_stack(
        (
            np.divide(1.0, ds, out=np.zeros(pieces), where=ds > 0),
            u[:-1],
            np.diff(u) * rng.uniform(0.5, 1.5, pieces),  # overshoots and undershoots: clipped
            np.zeros(pieces),
            np.zeros(pieces),
            u[:-1],
            u[1:],
        )
    )
    rows[rng.integers(0, pieces, 10), 6] = 10.0  # a piece over many spans (walked, then bisected)
    rows[:, 6] = np.maximum(rows[:, 6], rows[:, 5])
    return breaks, rows, starts


@pytest.mark.parametrize("seed", range(8))
def test_the_path_loop_finds_the_piece_and_span_numpy_finds_on_any_table(
    loops: kernels.Kernels, seed: int
) -> None:
    """The loop's one-load piece search and its span from the piece's, against numpy's two
    ``searchsorted`` on tables made to trip them: each span's points carry its index, so any
    wrong piece or span shows."""
    rng = np.random.default_rng(seed)
    breaks, rows, starts = _adversarial_table(rng)
    scale = 1.0 / np.diff(np.append(starts, 10.0))
    coefficients = np.zeros((len(starts), 2, 4))
    coefficients[:, 0, 0] = np.arange(len(starts))  # x: the span, y: t, w: 1
    coefficients[:, 1, 1] = 1.0
    coefficients[:, 0, 3] = 1.0
    unit_length = float(breaks[-1])
    near = breaks[:, None] + np.spacing(breaks)[:, None] * np.arange(-6, 7)
    s = np.concatenate((near.ravel(), rng.uniform(0, unit_length, 20_000)))
    percents = s / unit_length * 100.0
    arcs = np.clip(percents, 0, 100) / 100.0 * unit_length  # what the loop computes
    piece = np.clip(np.searchsorted(breaks, arcs, side="right") - 1, 0, len(rows) - 1)
    tau = (arcs - breaks[piece]) * rows[piece, 0]
    u = np.clip(
        rows[piece, 1] + tau * (rows[piece, 2] + tau * (rows[piece, 3] + tau * rows[piece, 4])),
        rows[piece, 5],
        rows[piece, 6],
    )
    span = np.clip(np.searchsorted(starts, u, side="right") - 1, 0, len(starts) - 1)
    out = np.empty((len(percents), 3))
    tables = kernels.path_tables(breaks, rows, starts, scale, coefficients)
    loops.path(
        percents,
        out,
        0,
        0,
        np.array([unit_length, unit_length, 1.0]),
        np.zeros((2, 3)),
        np.zeros((2, 3)),
        *tables,
    )
    buckets = tables[2]
    assert isinstance(buckets, np.ndarray) and (buckets == kernels._CROWDED).any()
    np.testing.assert_array_equal(out[:, 0], span)
    np.testing.assert_array_equal(out[:, 1], (u - starts[span]) * scale[span])


def test_without_warm_up_the_numpy_path_is_used(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(kernels, "_ACTIVE", None)
    vertices = [Vertex(0.0, 1.0, "TAN_LINEAR", 1.0, 0.0, "TAN_LINEAR", 1.0, 0.0)]
    evaluator = CurveEvaluator(build(vertices, "CONSTANT", "CONSTANT"))
    assert evaluator(np.array([0.0, 5.0])).tolist() == [1.0, 1.0]
    assert evaluator._compiled is None


@pytest.mark.anyio
@pytest.mark.parametrize(("setting", "warmed"), [("compiled", True), ("numpy", False)])
async def test_the_server_warms_the_loops_up_at_start_unless_told_numpy(
    monkeypatch: pytest.MonkeyPatch, setting: str, warmed: bool
) -> None:
    """``ANIMSDL_KERNELS``: the lifespan compiles (or loads) the loops before the first request."""
    monkeypatch.setattr(kernels, "_ACTIVE", None)
    monkeypatch.setattr(bulk, "_ACTIVE", None)
    app = create_app(Settings(kernels=setting))
    async with app.router.lifespan_context(app):
        assert (kernels.active() is not None) is warmed
        assert (bulk.active() is not None) is warmed


@settings(max_examples=100, deadline=None)
@given(alias_curves(max_degree=7), st.lists(st.floats(0, 1, **_finite), min_size=1, max_size=300))
def test_a_curve_gives_the_numpy_speed_and_arc_length(
    curve: tuple[int, list[float], np.ndarray], fractions: list[float]
) -> None:
    """The speed is what an arc length integrates: the loop's is numpy's to the bit, so the
    server and the command line report the same ``length``."""
    degree, knots, cvs = curve
    nurbs = Nurbs(make_curve(degree, knots, cvs))
    u = nurbs.low + np.array(fractions) * (nurbs.high - nurbs.low)
    u = np.concatenate((u, [nurbs.low, nurbs.high, np.nan]))
    assert np.array_equal(nurbs.unit_speed(u), nurbs.numpy_unit_speed(u), equal_nan=True)
    compiled = curve_length(nurbs)
    kernels._ACTIVE = None
    assert curve_length(Nurbs(make_curve(degree, knots, cvs))) == compiled


def test_a_weight_that_divides_by_zero_gives_the_numpy_length_not_an_exception() -> None:
    """``cv((1, 1, 1), 1.8e16)`` next to a weight of 1: the speed divides by a zero weight
    somewhere. The loops divide as numpy does (an infinity or a NaN), never raising."""
    curve = make_curve(1, [1.0, 2.0], np.array([[1.0, 1.0, 1.0, 1.8014398509481984e16], [1, 2, 3, 1]]))
    with np.errstate(all="ignore"):
        compiled = curve_length(Nurbs(curve))
        kernels._ACTIVE = None
        numpy_only = curve_length(Nurbs(curve))
    assert compiled == numpy_only or (math.isnan(compiled) and math.isnan(numpy_only))
