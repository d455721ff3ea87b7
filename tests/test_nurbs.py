"""NURBS curves and motion paths against scipy's BSpline and quadrature (reference §3.2, §3.4)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from animsdl.sdl.evaluate.nurbs import Nurbs
from animsdl.sdl.evaluate.paths import PathEvaluator
from animsdl.sdl.model import Curve, Extrapolation
from animsdl.sdl.offsets import make_span

from .reference import ReferencePath

_finite = dict(allow_nan=False, allow_infinity=False)


def make_curve(degree: int, knots: list[float], cvs: np.ndarray) -> Curve:
    return Curve(
        "c",
        make_span(0, 0),
        make_span(0, 0),
        degree=degree,
        knots=np.array(knots, dtype=float),
        cvs=np.asarray(cvs, dtype=float),
    )


def _grid(draw: st.DrawFn, count: int, degree: int, start: float) -> list[float]:
    """``count`` non-decreasing knots on a quarter grid after ``start``, each value repeated at
    most ``degree`` times (repeats are likely; absurdly short spans are not)."""
    values: list[float] = []
    value = start
    while len(values) < count:
        value += draw(st.integers(1, 8)) / 4
        values.extend([value] * min(draw(st.integers(1, degree)), count - len(values)))
    return values


@st.composite
def alias_curves(draw: st.DrawFn, max_degree: int = 8, extra: int = 8) -> tuple[int, list[float], np.ndarray]:
    """Degree, Alias knots (clamped or not) and ``(x, y, z, w)`` CVs with weights other than 1."""
    degree = draw(st.integers(1, max_degree))
    n = draw(st.integers(degree + 1, degree + extra))
    count = n + degree - 1
    if draw(st.booleans()):
        interior = _grid(draw, count - 2 * degree, degree, 0.0)
        end = (interior[-1] if interior else 0.0) + draw(st.integers(1, 8)) / 4
        knots = [0.0] * degree + interior + [end] * degree
    else:
        knots = _grid(draw, count, degree, draw(st.integers(-8, 8)) / 4)
    assume(knots[degree - 1] < knots[n - 1])
    coordinates = draw(st.lists(st.floats(-10, 10, **_finite), min_size=3 * n, max_size=3 * n))
    weights = draw(st.lists(st.floats(0.2, 5.0, **_finite), min_size=n, max_size=n))
    cvs = np.column_stack([np.array(coordinates).reshape(n, 3), weights])
    return degree, knots, cvs


@settings(max_examples=300)
@given(alias_curves(), st.lists(st.floats(0, 1, **_finite), min_size=1, max_size=30))
def test_points_and_tangents_agree_with_scipy(
    curve: tuple[int, list[float], np.ndarray], fractions: list[float]
) -> None:
    degree, knots, cvs = curve
    reference = ReferencePath(degree, knots, cvs)
    nurbs = Nurbs(make_curve(degree, knots, cvs))
    assert (nurbs.low, nurbs.high) == (reference.low, reference.high)
    u = reference.low + np.array(fractions) * (reference.high - reference.low)
    u = np.concatenate((u, [k for k in reference.breaks]))
    size = max(1.0, float(np.abs(cvs[:, :3]).max())) * max(1.0, float(cvs[:, 3].max() / cvs[:, 3].min()))
    expected = reference.points(u)
    np.testing.assert_allclose(nurbs.points_at(u), expected, rtol=0, atol=1e-9 * size)
    # Spans are evaluated as polynomials or Bézier curves; the recurrence must agree too (the
    # homogeneous points are in multiples of the curve's unit).
    homogeneous = nurbs.de_boor(u)
    recurrence = homogeneous[:, :3] / homogeneous[:, 3:4] * nurbs.unit
    np.testing.assert_allclose(recurrence, expected, rtol=0, atol=1e-9 * size)
    inner = u[(u > reference.low) & (u < reference.high) & ~np.isin(u, knots)]
    if len(inner):
        _, tangents = nurbs.tangents(inner)
        expected = np.array([reference.tangent(x) for x in inner])
        scale = max(1.0, float(np.abs(expected).max()))
        np.testing.assert_allclose(tangents, expected, rtol=0, atol=1e-8 * scale)


def test_textbook_knots_give_the_same_curve() -> None:
    cvs = np.array([[0, 0, 0, 1], [3, 3, 3, 1], [-4, 2, -6, 1], [-3, 2, 3, 1.0]])
    alias = Nurbs(make_curve(3, [0, 0, 0, 1, 1, 1], cvs))
    textbook = Nurbs(make_curve(3, [0, 0, 0, 0, 1, 1, 1, 1], cvs))
    u = np.linspace(0, 1, 101)
    assert np.array_equal(alias.points_at(u), textbook.points_at(u))


def test_unclamped_domain_is_not_the_whole_knot_range() -> None:
    nurbs = Nurbs(make_curve(2, [0, 1, 2, 3, 4, 5], np.column_stack([np.eye(5, 3), np.ones(5)])))
    assert (nurbs.low, nurbs.high) == (1.0, 4.0)


@pytest.mark.parametrize("degree", [9, 17, 33])
def test_high_degrees(degree: int) -> None:
    rng = np.random.default_rng(degree)
    n = degree + 6
    knots = sorted(rng.uniform(0, 10, n + degree - 1).tolist())
    cvs = np.column_stack([rng.normal(size=(n, 3)), rng.uniform(0.5, 2, n)])
    reference = ReferencePath(degree, knots, cvs)
    nurbs = Nurbs(make_curve(degree, knots, cvs))
    u = np.linspace(reference.low, reference.high, 200)
    expected = np.array([reference.point(x) for x in u])
    np.testing.assert_allclose(
        nurbs.points_at(u), expected, rtol=0, atol=1e-9 * max(1.0, float(np.abs(expected).max()))
    )


@settings(max_examples=40)
@given(alias_curves(max_degree=5, extra=5), st.lists(st.floats(0, 100, **_finite), min_size=1, max_size=6))
def test_percentages_of_arc_length_agree_with_quadrature(
    curve: tuple[int, list[float], np.ndarray], percents: list[float]
) -> None:
    degree, knots, cvs = curve
    reference = ReferencePath(degree, knots, cvs)
    path = PathEvaluator(
        Nurbs(make_curve(degree, knots, cvs)), Extrapolation.CONSTANT, Extrapolation.CONSTANT
    )
    length = reference.length
    assert abs(path.length - length) <= 1e-9 * length + 1e-12
    got = path(np.array([*percents, 0.0, 100.0]))
    expected = np.array([reference.at_length(p / 100 * length) for p in [*percents, 0.0, 100.0]])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * length + 1e-12)


CYLINDER = np.array([[0, 0, 0, 1], [3, 3, 3, 1], [-4, 2, -6, 1], [-3, 2, 3, 1.0]])


def cylinder_path(pre: Extrapolation, post: Extrapolation) -> tuple[PathEvaluator, ReferencePath]:
    return PathEvaluator(Nurbs(make_curve(3, [0, 0, 0, 1, 1, 1], CYLINDER)), pre, post), ReferencePath(
        3, [0, 0, 0, 1, 1, 1], CYLINDER
    )


def test_constant_clamps_and_identity_behaves_as_constant() -> None:
    for kind in (Extrapolation.CONSTANT, Extrapolation.IDENTITY):
        path, _ = cylinder_path(kind, kind)
        points = path(np.array([-50.0, 0.0, 100.0, 150.0]))
        assert np.array_equal(points[0], points[1]) and np.array_equal(points[2], points[3])
        assert np.allclose(points[1], [0, 0, 0]) and np.allclose(points[2], [-3, 2, 3])


def test_cycle_and_oscillate_wrap_the_percentage() -> None:
    cycle, reference = cylinder_path(Extrapolation.CYCLE, Extrapolation.CYCLE)
    length = reference.length
    np.testing.assert_allclose(
        cycle(np.array([130.0, -70.0, 200.0])),
        [reference.at_length(0.3 * length)] * 2 + [reference.point(0.0)],
        atol=1e-9 * length,
    )
    swing, _ = cylinder_path(Extrapolation.OSCILLATE, Extrapolation.OSCILLATE)
    np.testing.assert_allclose(
        swing(np.array([130.0, -30.0, 230.0])),
        [
            reference.at_length(0.7 * length),
            reference.at_length(0.3 * length),
            reference.at_length(0.3 * length),
        ],
        atol=1e-9 * length,
    )


def test_linear_continues_along_the_end_tangent_at_the_same_speed() -> None:
    path, reference = cylinder_path(Extrapolation.LINEAR, Extrapolation.LINEAR)
    length = reference.length
    end, start = reference.point(1.0), reference.point(0.0)
    t_end = reference.tangent(1.0) / np.linalg.norm(reference.tangent(1.0))
    t_start = reference.tangent(0.0) / np.linalg.norm(reference.tangent(0.0))
    got = path(np.array([150.0, -20.0]))
    np.testing.assert_allclose(got[0], end + 0.5 * length * t_end, atol=1e-9 * length)
    np.testing.assert_allclose(got[1], start - 0.2 * length * t_start, atol=1e-9 * length)


def test_a_curve_that_stops_mid_way_keeps_its_accuracy() -> None:
    cvs = np.array([[0, 0, 0, 1], [1, 0, 0, 1], [1, 0, 0, 1], [1, 0, 0, 1], [2, 1, 0, 1.0]])
    knots = [0, 0, 0, 1, 2, 2, 2]
    reference = ReferencePath(3, knots, cvs)
    path = PathEvaluator(Nurbs(make_curve(3, knots, cvs)), Extrapolation.CONSTANT, Extrapolation.CONSTANT)
    percents = np.linspace(0, 100, 21)
    expected = np.array([reference.at_length(p / 100 * reference.length) for p in percents])
    np.testing.assert_allclose(path(percents), expected, atol=1e-9 * reference.length)


def test_a_curve_of_zero_length() -> None:
    cvs = np.array([[1, 2, 3, 1.0]] * 4)
    path = PathEvaluator(
        Nurbs(make_curve(3, [0, 0, 0, 1, 1, 1], cvs)), Extrapolation.LINEAR, Extrapolation.LINEAR
    )
    assert path.length == 0
    assert np.array_equal(path(np.array([-10.0, 0.0, 50.0, 200.0])), np.tile([1.0, 2.0, 3.0], (4, 1)))


@pytest.mark.parametrize("magnitude", [1e300, 1e-300, 1e150])
@pytest.mark.parametrize("weight", [1.0, 1e300])
def test_a_path_is_measured_alike_at_any_magnitude(magnitude: float, weight: float) -> None:
    """CVs near the ends of the double range (or weights there) are measured in the curve's own
    unit: the same table as at unit scale, the same work, results scaled back (no overflow to
    inf, no quadrature splitting to its cap)."""
    cvs = CYLINDER.copy()
    evaluations: list[int] = []
    real = Nurbs.unit_speed

    def counted(self: Nurbs, u: np.ndarray) -> np.ndarray:
        evaluations[-1] += len(u)
        return real(self, u)

    def path(cvs: np.ndarray) -> PathEvaluator:
        evaluations.append(0)
        Nurbs.unit_speed = counted  # type: ignore[method-assign]
        try:
            curve = make_curve(3, [0, 0, 0, 1, 1, 1], cvs)
            return PathEvaluator(Nurbs(curve), Extrapolation.CONSTANT, Extrapolation.LINEAR)
        finally:
            Nurbs.unit_speed = real  # type: ignore[method-assign]

    unit = path(cvs)
    cvs[:, :3] *= magnitude
    cvs[:, 3] *= weight
    scaled = path(cvs)
    assert np.isfinite(scaled.length) and scaled.length == pytest.approx(unit.length * magnitude, rel=1e-12)
    assert evaluations[1] == evaluations[0]
    percents = np.array([0.0, 12.5, 50.0, 99.0, 100.0, 130.0])
    np.testing.assert_allclose(scaled(percents), unit(percents) * magnitude, rtol=1e-9, atol=0)


def test_a_degree_33_path_agrees_with_the_recurrence_and_quadrature() -> None:
    """One Bézier curve of degree 33 (34 CVs): evaluated in its Bernstein form, measured and
    inverted to the reference tolerance."""
    rng = np.random.default_rng(33)
    cvs = np.column_stack([rng.uniform(-5, 5, (34, 3)), rng.uniform(0.5, 2, 34)])
    knots = [0.0] * 33 + [1.0] * 33
    nurbs = Nurbs(make_curve(33, knots, cvs))
    reference = ReferencePath(33, knots, cvs)
    u = np.linspace(0, 1, 257)
    homogeneous = nurbs.de_boor(u)
    np.testing.assert_allclose(
        nurbs.points_at(u), homogeneous[:, :3] / homogeneous[:, 3:4] * nurbs.unit, atol=1e-10
    )
    np.testing.assert_allclose(nurbs.points_at(u), reference.points(u), atol=1e-9)
    path = PathEvaluator(nurbs, Extrapolation.CONSTANT, Extrapolation.CONSTANT)
    assert abs(path.length - reference.length) <= 1e-9 * reference.length
    for percent in (10.0, 50.0, 90.0):
        expected = reference.at_length(percent / 100 * reference.length)
        np.testing.assert_allclose(path(np.array([percent]))[0], expected, atol=1e-9 * reference.length)
