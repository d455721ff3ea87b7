"""Arc length and its inverse (reference §3.4) against the independent reference, and the work
a path costs to set up.

The reference (``tests/reference.py``) integrates the speed of scipy's ``BSpline``
(homogeneous coordinates, the quotient rule) span by span with ``scipy.integrate.quad`` to
1e-13, which also copes with the kinks where a curve stops and turns back (random curves have
them more often than one would think: hypothesis finds Bézier curves that rise and fall back
along one axis); a fixed composite rule does not.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.sdl.evaluate import nurbs as nurbs_module
from animsdl.sdl.evaluate import paths, series
from animsdl.sdl.evaluate.nurbs import Nurbs
from animsdl.sdl.evaluate.paths import ArcLength, PathEvaluator, curve_length
from animsdl.sdl.model import Curve, Extrapolation

from .reference import ReferencePath
from .test_nurbs import alias_curves, make_curve


def _path(degree: int, knots: list[float], cvs: np.ndarray) -> PathEvaluator:
    return PathEvaluator(
        Nurbs(make_curve(degree, knots, cvs)), Extrapolation.CONSTANT, Extrapolation.CONSTANT
    )


@settings(max_examples=60, deadline=None)
@given(
    alias_curves(max_degree=33, extra=6),
    st.lists(st.floats(0, 1, allow_nan=False), min_size=1, max_size=5),
)
def test_lengths_and_inverses_agree_with_a_fine_composite_rule(
    curve: tuple[int, list[float], np.ndarray], fractions: list[float]
) -> None:
    degree, knots, cvs = curve
    fine = ReferencePath(degree, knots, cvs)
    length = fine.length
    nurbs = Nurbs(make_curve(degree, knots, cvs))
    assert abs(curve_length(nurbs) - length) <= 1e-11 * length + 1e-12
    arc = ArcLength(nurbs)
    # The series' S(u) itself, anywhere in the domain.
    low, high = fine.low, fine.high
    u = low + np.array(fractions) * (high - low)
    expected = np.array([fine.arc(x) for x in u])
    np.testing.assert_allclose(arc.series.at(u) * nurbs.unit, expected, rtol=0, atol=1e-11 * length + 1e-12)
    # The inverse, both ways: a small batch by Newton, a large one through the table; the
    # parameter each lands on has the arc length asked, by the reference, within 1e-9.
    s = np.array(fractions) * arc.unit_length
    few = arc.parameters(s)
    many = arc.parameters(np.resize(s, paths._FEW_SAMPLES + 1))[: len(s)]
    for landed in (few, many):
        reached = np.array([fine.arc(x) for x in landed])
        np.testing.assert_allclose(reached, s * nurbs.unit, rtol=0, atol=1e-9 * length)
    np.testing.assert_allclose(
        nurbs.points_at(few), nurbs.points_at(many), rtol=0, atol=2 * paths.TOLERANCE * length
    )


def test_a_small_and_a_large_batch_agree_within_the_tolerance() -> None:
    rng = np.random.default_rng(7)
    cvs = np.column_stack([np.cumsum(rng.normal(size=(30, 3)), axis=0), rng.uniform(0.5, 2, 30)])
    knots, _ = _hardening_curve(3, 30)
    path = _path(3, knots, cvs)
    percents = np.linspace(0, 100, paths._FEW_SAMPLES + 1)
    large = path(percents)
    small = np.concatenate([path(part) for part in np.array_split(percents, 8)])
    np.testing.assert_allclose(small, large, rtol=0, atol=paths.TOLERANCE * path.length)
    # The same batch twice gives the same values (the table is built once, the same way).
    assert np.array_equal(path(percents), large)


class Counter:
    """Speed evaluations and calls while it is active."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.values = self.calls = 0
        real = Nurbs.unit_speed

        def counted(nurbs: Nurbs, u: np.ndarray) -> np.ndarray:
            self.values += len(u)
            self.calls += 1
            return real(nurbs, u)

        monkeypatch.setattr(Nurbs, "unit_speed", counted)


def _hardening_curve(degree: int, count: int) -> tuple[list[float], np.ndarray]:
    """The curves of bench/hardening.py's paths cases: a zigzag of ``count`` CVs, clamped."""
    knots = [0.0] * (degree - 1) + [float(k) for k in range(count - degree + 1)]
    knots += [float(count - degree)] * (degree - 1)
    cvs = np.array([[i, (i * 7) % 5, (i * 3) % 4, 1.0] for i in range(count)], dtype=float)
    return knots, cvs


@pytest.mark.parametrize(("degree", "count", "calls", "values"), [(33, 34, 2, 65 * 12), (3, 40, 1, 65 * 37)])
def test_the_work_to_measure_and_evaluate_a_path_is_bounded(
    monkeypatch: pytest.MonkeyPatch, degree: int, count: int, calls: int, values: int
) -> None:
    """A degree-33 Bézier path (34 CVs) and a 40-CV cubic: a few batches of speed evaluations
    for the length (adaptive Gauss–Legendre took 13 and 4 batches, 736 and 9,472 values, then
    26 and 14 batches, 19,432 and 126,456 values for its inverse table); a default range of
    samples asks for no more (Newton works on the series, not the curve)."""
    knots, cvs = _hardening_curve(degree, count)
    counter = Counter(monkeypatch)
    curve_length(Nurbs(make_curve(degree, knots, cvs)))
    assert counter.calls <= calls and counter.values <= values
    measured = counter.calls, counter.values
    path = _path(degree, knots, cvs)
    path(np.linspace(-10.0, 110.0, 121))
    assert (counter.calls, counter.values) == (2 * measured[0], 2 * measured[1])


def test_a_curve_that_turns_back_inside_a_span(monkeypatch: pytest.MonkeyPatch) -> None:
    """A quadratic along x from 0 out to 0.8 (at u = 0.4, where it stops) and back to -1: its
    speed ``|4 - 10u|`` has a kink where it is zero, which the series resolves only on small
    pieces, so the piece holding it is cut round after round, and only that piece (one batch
    of at most four pieces per round, the rounds bounded). Its length is 2.6, and the point at
    arc length ``s`` is ``s`` out, then ``1.6 - s``."""
    cvs = np.array([[0, 0, 0, 1], [2, 0, 0, 1], [-1, 0, 0, 1.0]])
    knots = [0.0, 0.0, 1.0, 1.0]
    counter = Counter(monkeypatch)
    length = curve_length(Nurbs(make_curve(2, knots, cvs)))
    assert length == pytest.approx(2.6, rel=1e-12)
    assert 10 <= counter.calls <= series.MAX_ROUNDS and counter.values <= 65 * 4 * counter.calls
    path = _path(2, knots, cvs)
    for percents in (np.linspace(0, 100, 27), np.linspace(0, 100, paths._FEW_SAMPLES + 1)):
        s = percents / 100 * 2.6
        x = np.where(s <= 0.8, s, 1.6 - s)
        np.testing.assert_allclose(path(percents)[:, 0], x, rtol=0, atol=1e-9 * 2.6)


def _assorted_curves() -> list[Nurbs]:
    return [Nurbs(curve) for curve in _assorted()]


def _assorted() -> list[Curve]:
    """Bézier curves of high degree (one span), cubics and quadratics of many spans, a degree-8
    curve of several spans (evaluated alone), CVs near 1e300, a curve that stops and turns back."""
    rng = np.random.default_rng(11)
    curves = []
    for degree, count, scale in (
        (33, 34, 1.0),
        (12, 13, 1e300),
        (3, 40, 1.0),
        (3, 9, 1e-300),
        (2, 5, 1.0),
        (8, 14, 1.0),
    ):
        for _ in range(3):
            knots, cvs = _hardening_curve(degree, count)
            cvs = cvs + np.column_stack([rng.normal(size=(count, 3)), np.zeros(count)])
            cvs[:, :3] *= scale
            cvs[:, 3] = rng.choice([1.0, 0.5, 2.0], count)
            curves.append(make_curve(degree, knots, cvs))
    curves.append(
        make_curve(2, [0.0, 0.0, 1.0, 1.0], np.array([[0, 0, 0, 1], [2, 0, 0, 1], [-1, 0, 0, 1.0]]))
    )
    return curves


def test_curves_measured_together_have_the_series_they_have_alone() -> None:
    """``measure_series`` measures many curves in the same rounds: each curve's arrays are the
    ones it has measured alone, to the bit (a matrix product's rounding depends on its shape,
    so each curve's rows are multiplied on their own), and so are the paths' points."""
    curves = _assorted_curves()
    together = series.measure_series(curves)
    for nurbs, joint in zip(curves, together, strict=True):
        alone = series.measure_series([nurbs])[0]
        for name in ("starts", "widths", "speed_series", "slope", "integral", "cumulative"):
            assert getattr(joint, name).tobytes() == getattr(alone, name).tobytes(), name
    percents = np.linspace(-10.0, 110.0, 97)
    specs = [(nurbs, Extrapolation.LINEAR, Extrapolation.CYCLE) for nurbs in curves]
    for path, (nurbs, pre, post) in zip(paths.build_paths(specs), specs, strict=True):
        assert path(percents).tobytes() == PathEvaluator(nurbs, pre, post)(percents).tobytes()
    assert paths.curve_lengths(curves) == [paths.curve_length(nurbs) for nurbs in curves]


def test_paths_sampled_together_give_the_points_they_give_alone() -> None:
    """``path_points`` works the Newton steps and the NURBS evaluations of many paths at the
    same percentages in the same array operations (and ``build_paths`` their power forms): each
    path's points are those it gives built and sampled alone, to the bit, whatever its kind,
    its extrapolations and the percentages (past both ends, NaN)."""
    kinds = list(Extrapolation)
    curves = _assorted()
    specs = [(c, kinds[i % len(kinds)], kinds[(i + 2) % len(kinds)]) for i, c in enumerate(curves)]
    for percents in (
        np.concatenate([np.linspace(-130.0, 230.0, 61), [np.nan, 0.0, 100.0]]),
        np.linspace(0.0, 100.0, paths._FEW_SAMPLES),
    ):
        built = paths.build_paths([(Nurbs(c), pre, post) for c, pre, post in specs])
        together = paths.path_points(built, percents)
        for points, (curve, pre, post) in zip(together, specs, strict=True):
            alone = PathEvaluator(Nurbs(curve), pre, post)(percents)
            assert points.tobytes() == alone.tobytes()


def test_power_forms_made_together_are_those_made_alone() -> None:
    """Curves of one degree get their power forms together (``_PowerForm.many``): a Bézier
    curve among them keeps its control points as its Bernstein coefficients, as alone, to the
    sign of a zero."""
    rng = np.random.default_rng(5)
    curves = [c for c in _assorted() if c.degree == 3]
    cvs = np.column_stack([rng.normal(size=(4, 3)), np.ones(4)])
    cvs[0, 0] = -0.0  # de Boor's steps, exact on a Bézier span, would make it +0.0
    curves.insert(1, make_curve(3, [0.0, 0.0, 0.0, 2.0, 2.0, 2.0], cvs))
    together = nurbs_module._PowerForm.many([Nurbs(c) for c in curves])
    for form, curve in zip(together, curves, strict=True):
        alone = nurbs_module._PowerForm(Nurbs(curve))
        for name in ("starts", "scale", "coefficients", "_columns"):
            assert getattr(form, name).tobytes() == getattr(alone, name).tobytes(), name


_FRESH = """
import sys
import numpy as np
from animsdl.sdl.evaluate import paths
from animsdl.sdl.evaluate.nurbs import Nurbs
from animsdl.sdl.model import (Curve, Extrapolation,)
from animsdl.sdl.offsets import make_span

knots = np.array([0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 3.0])
curves = [
    Curve("c", make_span(0, 0), make_span(0, 0), degree=3, knots=knots,
          cvs=np.column_stack([np.arange(5.0) + k, np.arange(5.0) % 3, np.zeros(5), np.ones(5)]))
    for k in range(3)
]
built = paths.build_paths([(Nurbs(c), Extrapolation.CONSTANT, Extrapolation.CONSTANT) for c in curves])
paths.path_points(built, np.linspace(0.0, 100.0, 30))
print("numpy.ma" in sys.modules)
"""


def test_paths_measured_and_sampled_together_import_nothing() -> None:
    """A fresh process's first paths pay for their arithmetic, not for an import: measuring
    curves together does not call ``np.unique``, whose first call imports ``numpy.ma`` (most of
    what a request of a few paths cost the CLI)."""
    done = subprocess.run([sys.executable, "-c", _FRESH], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"
