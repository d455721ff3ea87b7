"""NURBS curves evaluated at many parameters at once (language reference §3.2).

Alias writes ``n + degree - 1`` knots for ``n`` CVs; the textbook vector repeats the first and
the last knot once more (their value has no effect). The domain is ``[k[d-1], k[n-1]]`` of the
Alias list, ``[K[d], K[n]]`` of the textbook one, which is not ``[K[0], K[-1]]`` when the knots
are not clamped. A CV ``cv((x, y, z), w)`` holds Cartesian coordinates and its weight: the curve
is the B-spline of ``(w·x, w·y, w·z, w)`` divided by its last coordinate.

Coordinates and weights are scaled once so that the largest of each is 1 (``unit`` holds the
coordinates' scale): a curve whose CVs lie near 1e300 or 1e-300 is then evaluated, measured and
inverted like any other, and only the results are scaled back.

Every span is first a Bézier curve: its Bernstein coefficients are blossoms, two de Boor
triangles per span for all spans at once (``_blossoms``). Low degrees are then evaluated as each
span's polynomial (``_PowerForm``, Horner), high ones in the Bernstein basis (``_BezierForm``: the
powers of ``t`` and ``1 - t`` by doubling and one matrix product, a handful of array operations
whatever the degree); both give the homogeneous derivative from the same coefficients in the same
pass, and the tangent is the quotient rule. The Cox–de Boor recurrence (The NURBS Book, A2.2)
remains as the reference the tests compare with.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from ..model import Curve, FloatArray
from . import kernels
from .blossoms import blossoms, power_coefficients

__all__ = ["Nurbs", "NurbsBatch", "points_of"]

_IntArray = np.ndarray
#: Basis values computed at once (parameters x (degree + 1)).
_CHUNK_VALUES = 1 << 18
#: Up to this degree spans are evaluated as polynomials in their local parameter; above it, as
#: Bézier curves (monomial coefficients of high degree cancel too much for 1e-9).
_POWER_FORM_DEGREE = 7
#: Parameters per batch in power form: the gathered coefficients stay in the processor's cache.
_POWER_CHUNK = 2048
#: Parameters per batch in Bernstein form: the products stay small enough for BLAS to run them
#: on one thread (threads spun up for a 4-row product cost more than they save, most of all on
#: a busy machine), and the gathered coefficients of many spans stay within a few megabytes.
_BEZIER_CHUNK = 2048
#: Parameters of several Bézier curves evaluated at once (``NurbsBatch``): their temporaries
#: (``degree + 1`` rows each) stay those of one curve of a few spans.
_STACKED_CHUNK = 1024


class Nurbs:
    """A sound NURBS curve compiled for evaluation."""

    __slots__ = (
        "_bezier",
        "_compiled",
        "_last_span",
        "_power",
        "degree",
        "high",
        "knots",
        "low",
        "points",
        "unit",
    )

    def __init__(self, curve: Curve) -> None:
        assert curve.degree is not None
        degree = curve.degree
        alias = curve.alias_knots()
        coordinates, weights = curve.cvs[:, :3], curve.cvs[:, 3:4]
        unit = float(np.abs(coordinates).max()) if len(coordinates) else 0.0
        unit = unit if 0.0 < unit < np.inf else 1.0
        heaviest = float(weights.max()) if len(weights) else 0.0
        weights = weights / heaviest if 0.0 < heaviest < np.inf else weights
        self._setup(
            degree,
            np.concatenate(([alias[0]], alias, [alias[-1]])),
            np.column_stack([coordinates / unit * weights, weights[:, 0]]),
            unit,
        )

    def _setup(self, degree: int, knots: FloatArray, points: FloatArray, unit: float) -> None:
        self.unit = unit
        self.degree = degree
        self.knots = np.ascontiguousarray(knots, dtype=np.float64)
        self.points = np.ascontiguousarray(points, dtype=np.float64)
        n = len(points)
        self.low, self.high = float(self.knots[degree]), float(self.knots[n])
        spans = _spans(self)[0]
        self._last_span = int(spans[-1]) if len(spans) else degree
        self._power: _PowerForm | None = None
        self._bezier: _BezierForm | None = None
        self._compiled: tuple[object, ...] | None = None

    def spans(self) -> list[tuple[float, float]]:
        """The knot intervals of positive length within the domain."""
        k, n = self.knots, len(self.points)
        return [(float(k[i]), float(k[i + 1])) for i in range(self.degree, n) if k[i] < k[i + 1]]

    def _span(self, u: FloatArray) -> _IntArray:
        span = np.searchsorted(self.knots, u, side="right") - 1
        return np.clip(span, self.degree, self._last_span)

    def basis(self, u: FloatArray) -> tuple[_IntArray, FloatArray]:
        """For each parameter, its knot span ``i`` and the ``degree + 1`` basis functions that
        are not zero there, ``N[i-degree] ... N[i]``."""
        d, k = self.degree, self.knots
        span = self._span(u)
        values = np.zeros((len(u), d + 1))
        values[:, 0] = 1.0
        left = np.empty((len(u), d + 1))
        right = np.empty((len(u), d + 1))
        for j in range(1, d + 1):
            left[:, j] = u - k[span + 1 - j]
            right[:, j] = k[span + j] - u
            saved = np.zeros(len(u))
            for r in range(j):
                denominator = right[:, r + 1] + left[:, j - r]
                with np.errstate(divide="ignore", invalid="ignore"):
                    temp = np.where(denominator != 0, values[:, r] / denominator, 0.0)
                values[:, r] = saved + right[:, r + 1] * temp
                saved = left[:, j - r] * temp
            values[:, j] = saved
        return span, values

    def homogeneous(self, u: FloatArray) -> FloatArray:
        """The B-spline of the homogeneous control points: ``(N, 4)``, in ``unit``s.

        Low degrees use each span's polynomial (``_PowerForm``), high ones each span's Bézier
        curve (``_BezierForm``), which stays accurate where monomials would not. Either way the
        parameters are worked through in chunks, so the intermediate arrays stay within a few
        megabytes.
        """
        return self._form()(u)

    def _form(self) -> _PowerForm | _BezierForm:
        if self.degree <= _POWER_FORM_DEGREE:
            if self._power is None:
                self._power = _PowerForm(self)
            return self._power
        if self._bezier is None:
            self._bezier = _BezierForm(self)
        return self._bezier

    def power_form(self) -> tuple[FloatArray, FloatArray, FloatArray] | None:
        """What ``homogeneous`` evaluates up to degree 7, for a compiled loop doing the same:
        the spans' start knots, their ``1 / (b - a)`` and the coefficients ``(spans, degree +
        1, 4)`` of ``t^k``; None for higher degrees (the Bézier form)."""
        form = self._form()
        if not isinstance(form, _PowerForm):
            return None
        return form.starts, form.scale, form.coefficients

    def de_boor(self, u: FloatArray) -> FloatArray:
        """``homogeneous`` by the Cox–de Boor recurrence, for any degree."""
        result = np.empty((len(u), 4))
        chunk = max(1, _CHUNK_VALUES // (self.degree + 1))
        for start in range(0, len(u), chunk):
            part = u[start : start + chunk]
            span, values = self.basis(part)
            out = result[start : start + chunk]
            out[:] = 0.0
            for r in range(self.degree + 1):
                out += values[:, r : r + 1] * self.points[span - self.degree + r]
        return result

    def points_at(self, u: FloatArray) -> FloatArray:
        """Cartesian points ``(N, 3)`` at parameters within the domain."""
        h = self.homogeneous(np.asarray(u, dtype=np.float64))
        points: FloatArray = h[:, :3] / h[:, 3:4] * self.unit
        return points

    def unit_tangents(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``tangents`` in ``unit``s: finite for any curve whose CVs are."""
        return _quotient(*self._form().with_derivative(np.asarray(u, dtype=np.float64)))

    def tangents(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Points and first derivatives ``dC/du``, both ``(N, 3)``."""
        point, tangent = self.unit_tangents(u)
        return point * self.unit, tangent * self.unit

    def unit_speed(self, u: FloatArray) -> FloatArray:
        """``|dC/du|`` in ``unit``s: finite for any curve whose CVs are, however large they are.
        Up to degree 7 one compiled loop once they are warmed up (``kernels``: what measuring
        an arc length costs), else ``numpy_unit_speed``; both give the same values."""
        compiled = kernels.active()
        u = np.asarray(u, dtype=np.float64)
        if compiled is None or u.ndim != 1 or self.degree > _POWER_FORM_DEGREE:
            return self.numpy_unit_speed(u)
        if self._compiled is None:
            form = self.power_form()
            assert form is not None
            starts, scale, coefficients = form
            spans = np.ascontiguousarray(np.column_stack((starts, scale)))
            self._compiled = (spans, *kernels.bucket_table(starts), np.ascontiguousarray(coefficients))
        return kernels.evaluate_with(compiled.speed, u, *self._compiled)

    def numpy_unit_speed(self, u: FloatArray) -> FloatArray:
        """``unit_speed`` by whole-array operations."""
        return _norm(self.unit_tangents(u)[1])

    def speed(self, u: FloatArray) -> FloatArray:
        """``|dC/du|``."""
        speed: FloatArray = self.unit_speed(u) * self.unit
        return speed


class NurbsBatch:
    """The unit speeds of several curves at once: what measuring their arc lengths together
    asks (``series``), where numpy's cost per call, not the arithmetic, is what a curve of a
    few spans costs.

    Curves of one kind (power form of one degree, or Bézier curves of one span and one
    degree) are stacked into one table and evaluated in one pass, each value by the operations
    it has alone (a span search in its own curve, the same Horner steps, the same matrix
    product per Bézier curve), so the speeds are those of ``Nurbs.unit_speed``, to the bit.
    Any other curve, a kind with one curve, and every curve once the compiled loops are warm,
    is evaluated alone.
    """

    __slots__ = ("_groups", "curves")

    def __init__(self, curves: Sequence[Nurbs]) -> None:
        self.curves = list(curves)
        _power_forms(self.curves)
        #: Per kind of two curves or more: its curves, their stacked table, each one's first span.
        self._groups = _stacks(self.curves) if kernels.active() is None else []

    def unit_speed(self, u: FloatArray, owners: _IntArray, counts: _IntArray) -> FloatArray:
        """``Nurbs.unit_speed`` of the curves at their own parameters: ``u`` is runs of
        ``counts[k]`` values of curve ``owners[k]``, each run what that curve alone would be
        asked in one call."""
        ends = np.cumsum(counts)
        starts = ends - counts
        speed = np.empty(len(u))
        alone = np.ones(len(owners), dtype=bool)
        for members, stack, first in self._groups:
            position = np.full(len(self.curves), -1)
            position[members] = np.arange(len(members))
            chosen = np.flatnonzero((position[owners] >= 0) & (counts > 0))
            mine = owners[chosen]
            # Two curves at least (not ``np.unique``: its first call imports ``numpy.ma``,
            # what a request of a few paths spends most of its time on).
            if not len(mine) or bool((mine == mine[0]).all()):
                continue
            lengths = counts[chosen]
            edges = np.concatenate(([0], np.cumsum(lengths)))
            at = np.arange(int(edges[-1])) + np.repeat(starts[chosen] - edges[:-1], lengths)
            if isinstance(stack, _PowerForm):
                spans = np.concatenate(
                    [
                        _locate(self.curves[owners[k]]._form().starts, u[starts[k] : ends[k]])
                        + first[position[owners[k]]]
                        for k in chosen.tolist()
                    ]
                )
                for lo in range(0, len(at), _POWER_CHUNK):
                    # In chunks: the temporaries stay small (and in the processor's cache).
                    hi = lo + _POWER_CHUNK
                    h, dh = stack.with_derivative(u[at[lo:hi]], spans[lo:hi])
                    speed[at[lo:hi]] = _norm(_quotient(h, dh)[1])
            else:
                h, dh = stack.with_derivative(
                    u[at], (np.repeat(first[position[owners[chosen]]], lengths), edges)
                )
                for lo in range(0, len(at), _POWER_CHUNK):
                    hi = lo + _POWER_CHUNK
                    speed[at[lo:hi]] = _norm(_quotient(h[lo:hi], dh[lo:hi])[1])
            alone[chosen] = False
        for k in np.flatnonzero(alone & (counts > 0)).tolist():
            speed[starts[k] : ends[k]] = self.curves[owners[k]].unit_speed(u[starts[k] : ends[k]])
        return speed


def _stacks(curves: Sequence[Nurbs]) -> list[tuple[np.ndarray, _PowerForm | _BezierForm, np.ndarray]]:
    """The curves of each kind that has two or more (power form of one degree, or Bézier curves
    of one span and one degree): their indices, their stacked table and each one's first span
    in it."""
    kinds: dict[tuple[bool, int], list[int]] = {}
    if len(curves) > 1:
        for i, nurbs in enumerate(curves):
            form = nurbs._form()
            if isinstance(form, _PowerForm) or len(form.starts) == 1:
                kinds.setdefault((isinstance(form, _PowerForm), nurbs.degree), []).append(i)
    stacks: list[tuple[np.ndarray, _PowerForm | _BezierForm, np.ndarray]] = []
    for members in kinds.values():
        if len(members) > 1:
            forms = [curves[i]._form() for i in members]
            first = np.cumsum([0] + [len(form.starts) for form in forms[:-1]])
            powers = [form for form in forms if isinstance(form, _PowerForm)]
            beziers = [form for form in forms if isinstance(form, _BezierForm)]
            stack = _PowerForm.stacked(powers) if powers else _BezierForm.stacked(beziers)
            stacks.append((np.array(members), stack, first))
    return stacks


def _power_forms(curves: Sequence[Nurbs]) -> None:
    """Gives the curves of degree 7 or less that have none their power form, those of one
    degree made together (``_PowerForm.many``)."""
    degrees: dict[int, list[Nurbs]] = {}
    for nurbs in curves:
        if nurbs.degree <= _POWER_FORM_DEGREE and nurbs._power is None:
            degrees.setdefault(nurbs.degree, []).append(nurbs)
    for same in degrees.values():
        if len(same) > 1:
            for nurbs, form in zip(same, _PowerForm.many(same), strict=True):
                nurbs._power = form


def points_of(curves: Sequence[Nurbs], parameters: Sequence[FloatArray]) -> list[FloatArray]:
    """``Nurbs.points_at`` of each curve at its own parameters (each at most ``_BEZIER_CHUNK``,
    what one call evaluates in one chunk), the curves of one kind in one pass through their
    stacked table (as ``NurbsBatch``): each value by the operations it has alone, so the points
    are those of ``points_at``, to the bit. What a motion path costs at the few dozen frames of a
    default range is then its share of a few dozen array operations, not its own."""
    found: list[FloatArray | None] = [None] * len(curves)
    for members, stack, first in _stacks(curves):
        counts = [len(parameters[i]) for i in members.tolist()]
        edges = np.cumsum([0, *counts])
        u = np.concatenate([parameters[i] for i in members.tolist()])
        if isinstance(stack, _PowerForm):
            spans = np.concatenate(
                [
                    _locate(curves[i]._form().starts, parameters[i]) + first[k]
                    for k, i in enumerate(members.tolist())
                ]
            )
            h = stack._evaluate(u, derivative=False, spans=spans)[0]
        else:
            h = stack._evaluate(u, derivative=False, stacked=(np.repeat(first, counts), edges))[0]
        units = np.repeat([curves[i].unit for i in members.tolist()], counts)
        points = h[:, :3] / h[:, 3:4] * units[:, None]
        for k, i in enumerate(members.tolist()):
            found[i] = points[edges[k] : edges[k + 1]]
    return [
        curves[i].points_at(u) if p is None else p
        for i, (p, u) in enumerate(zip(found, parameters, strict=True))
    ]


def _spans(nurbs: Nurbs) -> tuple[np.ndarray, FloatArray, FloatArray]:
    """The knot spans of non-zero length: their indices, start knots and ``1 / (b - a)``."""
    k, n, d = nurbs.knots, len(nurbs.points), nurbs.degree
    spans = np.flatnonzero(k[d:n] < k[d + 1 : n + 1]) + d
    return spans, k[spans], 1.0 / (k[spans + 1] - k[spans])


def _columns(coefficients: FloatArray) -> FloatArray:
    """Power-form coefficients ``(spans, degree + 1, 4)`` as ``(degree + 1, 4, spans)``."""
    return np.ascontiguousarray(coefficients.transpose(1, 2, 0))


def _locate(starts: FloatArray, u: FloatArray) -> np.ndarray:
    """The span of each parameter (the first and last spans extend outwards)."""
    index = np.searchsorted(starts, u, side="right") - 1
    np.clip(index, 0, len(starts) - 1, out=index)
    return index


class _PowerForm:
    """Each span's homogeneous curve as a polynomial in ``t = (u - a) / (b - a)`` on ``[a, b]``.

    The coefficient of ``t^k`` is ``C(d,k)·Δ^k Q_0``, the k-th forward difference of the span's
    Bernstein coefficients (``_blossoms``): differences of equal points are exactly zero, so a
    curve that does not move has no speed at all, and up to degree 7 their growth (below
    ``2^degree``) costs nothing against 1e-9. A point is then a span search and a Horner
    evaluation instead of the ``O(degree²)`` recurrence.
    """

    __slots__ = ("_columns", "coefficients", "scale", "starts")

    def __init__(self, nurbs: Nurbs, coefficients: FloatArray | None = None) -> None:
        """``coefficients``: the curve's, when they were worked out with others (``many``)."""
        spans, self.starts, self.scale = _spans(nurbs)
        if coefficients is None:
            coefficients = power_coefficients(_blossoms(nurbs, spans), nurbs.degree)
        self.coefficients = coefficients
        self._columns = _columns(self.coefficients)

    @classmethod
    def many(cls, curves: Sequence[Nurbs]) -> list[_PowerForm]:
        """The forms of several curves of one degree, their blossoms and differences worked out
        in the same array operations (element by element: each curve's are those it has alone),
        each curve then holding its own arrays (a curve kept in a cache holds its spans, not
        the group's)."""
        spans = [_spans(nurbs)[0] for nurbs in curves]
        knots = np.cumsum([0] + [len(nurbs.knots) for nurbs in curves[:-1]])
        points = np.cumsum([0] + [len(nurbs.points) for nurbs in curves[:-1]])
        runs = [len(part) for part in spans]
        coefficients = power_coefficients(
            blossoms(
                np.concatenate([nurbs.knots for nurbs in curves]),
                np.concatenate([nurbs.points for nurbs in curves]),
                curves[0].degree,
                np.concatenate(spans) + np.repeat(knots, runs),
                np.concatenate(spans) + np.repeat(points, runs),
                runs,
            ),
            curves[0].degree,
        )
        edges = np.cumsum([0, *runs]).tolist()
        return [
            cls(nurbs, coefficients[lo:hi].copy())
            for nurbs, (lo, hi) in zip(curves, itertools.pairwise(edges), strict=True)
        ]

    @classmethod
    def stacked(cls, forms: Sequence[_PowerForm]) -> _PowerForm:
        """The spans of several curves of one degree as one table (``NurbsBatch``)."""
        stack = cls.__new__(cls)
        stack.starts = np.concatenate([form.starts for form in forms])
        stack.scale = np.concatenate([form.scale for form in forms])
        stack.coefficients = np.concatenate([form.coefficients for form in forms])
        stack._columns = _columns(stack.coefficients)
        return stack

    def __call__(self, u: FloatArray) -> FloatArray:
        return self._evaluate(u, derivative=False)[0]

    def with_derivative(self, u: FloatArray, spans: _IntArray | None = None) -> tuple[FloatArray, FloatArray]:
        """Points and their derivatives ``d/du`` from the same coefficients, in one Horner pass;
        ``spans``: each parameter's span when it is known (a stacked table's)."""
        return self._evaluate(u, derivative=True, spans=spans)

    def _evaluate(
        self, u: FloatArray, *, derivative: bool, spans: _IntArray | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Worked coordinate-major (``(4, N)``, returned as its ``(N, 4)`` view): the same
        arithmetic per value as point-major, in loops along the parameters rather than four
        values long."""
        result = np.empty((4, len(u)))
        slopes = np.empty((4, len(u)) if derivative else (4, 0))
        d = self.coefficients.shape[1] - 1
        for start in range(0, len(u), _POWER_CHUNK):
            part = u[start : start + _POWER_CHUNK]
            index = _locate(self.starts, part) if spans is None else spans[start : start + len(part)]
            t = (part - self.starts[index]) * self.scale[index]
            c = self._columns[:, :, index]
            acc = c[d].copy()
            slope = np.zeros_like(acc)
            for order in range(d - 1, -1, -1):
                if derivative:
                    slope *= t
                    slope += acc
                acc *= t
                acc += c[order]
            result[:, start : start + len(part)] = acc
            if derivative:
                slopes[:, start : start + len(part)] = slope * self.scale[index]
        return result.T, slopes.T


class _BezierForm:
    """Each span as a Bézier curve of the same degree, evaluated in a handful of array operations.

    The Bernstein coefficients of span ``[a, b]`` are the blossom values ``f(a, ..., a, b, ..., b)``
    (``degree - i`` times ``a``, ``i`` times ``b``), each one de Boor's algorithm with the
    parameter of level ``r`` set to ``a`` or ``b``; all the coefficients of a span come from one
    triangle. A point is then the Bernstein basis ``C(d,i) t^i (1-t)^(d-i)`` (the powers as
    running products; every term is positive, so the rounding is a few ``degree`` ulps of the
    largest coefficient, as with de Casteljau) times the coefficients; the derivative is the
    Bézier curve of the coefficients' differences, of one degree less, from the same powers.
    That is a few array operations per chunk of parameters whatever the degree: on the small
    batches that measuring an arc length asks for, numpy's per-call cost is what counts.
    """

    __slots__ = ("differences", "scale", "starts", "weighted")

    def __init__(self, nurbs: Nurbs) -> None:
        d = nurbs.degree
        spans, self.starts, self.scale = _spans(nurbs)
        coefficients = np.empty((len(spans), d + 1, 4))
        per_chunk = max(1, _CHUNK_VALUES // ((d + 1) * 4))
        for first in range(0, len(spans), per_chunk):
            part = spans[first : first + per_chunk]
            coefficients[first : first + len(part)] = _blossoms(nurbs, part)
        binomials = np.array([float(math.comb(d, i)) for i in range(d + 1)])[None, :, None]
        lower = np.array([float(math.comb(d - 1, i)) for i in range(d)])[None, :, None]
        #: Each span's Bernstein coefficients times the binomials ``C(d, i)``, and those of the
        #: derivative in ``t``: ``d·C(d-1, i)·(Q[i+1] - Q[i])``.
        self.weighted = coefficients * binomials
        self.differences = d * lower * np.diff(coefficients, axis=1)

    @classmethod
    def stacked(cls, forms: Sequence[_BezierForm]) -> _BezierForm:
        """Several Bézier curves of one degree (one span each) as one table (``NurbsBatch``)."""
        stack = cls.__new__(cls)
        stack.starts = np.concatenate([form.starts for form in forms])
        stack.scale = np.concatenate([form.scale for form in forms])
        stack.weighted = np.concatenate([form.weighted for form in forms])
        stack.differences = np.concatenate([form.differences for form in forms])
        return stack

    def __call__(self, u: FloatArray) -> FloatArray:
        return self._evaluate(u, derivative=False)[0]

    def with_derivative(
        self, u: FloatArray, stacked: tuple[_IntArray, _IntArray] | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Points and their derivatives ``d/du``, from the same powers of ``t`` and ``1 - t``.

        ``stacked``, for a table of one-span curves (``stacked``): each value's curve, and the
        bounds of the runs of ``u`` that each were one curve's call alone. A run is cut into the
        chunks it has alone and each chunk combined by its curve's own matrix product, so the
        values are those of the curve alone (a product's rounding depends on its shape); the
        arithmetic in between is element by element, and a few runs go through at once."""
        return self._evaluate(u, derivative=True, stacked=stacked)

    def _evaluate(
        self, u: FloatArray, *, derivative: bool, stacked: tuple[_IntArray, _IntArray] | None = None
    ) -> tuple[FloatArray, FloatArray]:
        result = np.empty((4, len(u))).T  # coordinate-major, as the products give them
        slopes = np.empty((4, len(u)) if derivative else (4, 0)).T
        d = self.weighted.shape[1] - 1
        if stacked is None:
            cuts, chunks = np.arange(0, len(u), _BEZIER_CHUNK).tolist(), None
        else:
            runs = stacked[1].tolist()
            cuts = [c for lo, hi in itertools.pairwise(runs) for c in range(lo, hi, _BEZIER_CHUNK)]
            # A few runs at a time, about as many values as a curve of a few spans has alone.
            ends = [*cuts[1:], len(u)]
            chunks = [0]
            for segment in range(1, len(cuts)):
                if ends[segment] - cuts[chunks[-1]] > _STACKED_CHUNK:
                    chunks.append(segment)
        cuts.append(len(u))
        for first, last in itertools.pairwise(
            list(range(len(cuts))) if chunks is None else [*chunks, len(cuts) - 1]
        ):
            start, end = cuts[first], cuts[last]
            part = u[start:end]
            index = _locate(self.starts, part) if stacked is None else stacked[0][start:end]
            t = np.clip((part - self.starts[index]) * self.scale[index], 0.0, 1.0)
            powers, rest = _powers(t, d), _powers(1.0 - t, d)
            within = None if stacked is None else [c - start for c in cuts[first : last + 1]]
            result[start:end] = _combine(powers, rest, self.weighted, index, within)
            if derivative:
                slope = _combine(powers[:d], rest[:d], self.differences, index, within)
                slopes[start:end] = slope * self.scale[index][:, None]
        return result, slopes


def _powers(t: FloatArray, d: int) -> FloatArray:
    """``t^i`` for ``i = 0..d``, as rows ``(d + 1, len(t))``, by doubling: the rows ``k..2k-1``
    are the rows ``0..k-1`` times ``t^k``, six array operations for degree 33 (numpy's running
    product is not vectorised along its axis), each power within a few ulps."""
    rows = np.empty((d + 1, len(t)))
    rows[0] = 1.0
    rows[1] = t
    k = 2
    while k <= d:
        m = min(k, d + 1 - k)
        np.multiply(rows[:m], rows[k - 1] * t, out=rows[k : k + m])
        k *= 2
    return rows


def _combine(
    powers: FloatArray,
    rest: FloatArray,
    coefficients: FloatArray,
    index: _IntArray,
    cuts: list[int] | None = None,
) -> FloatArray:
    """``Σ_i powers[i] · rest[-1-i] · coefficients[span, i]`` per parameter: the Bernstein basis
    of degree ``len(powers) - 1`` (without its binomials, which the coefficients carry) applied.
    ``cuts``: the parameters come in runs ``cuts[k]:cuts[k + 1]`` of one curve of one span each
    (a stacked table), each combined by its own matrix product."""
    basis = np.empty_like(powers)
    np.multiply(powers, rest[::-1], out=basis)
    if cuts is not None:
        combined = np.empty((len(index), coefficients.shape[2]))
        for lo, hi in itertools.pairwise(cuts):
            combined[lo:hi] = (coefficients[index[lo]].T @ basis[:, lo:hi]).T
        return combined
    if len(coefficients) == 1:  # the usual high-degree path: one Bézier curve, no gathering
        single: FloatArray = (coefficients[0].T @ basis).T
        return single
    gathered: FloatArray = np.einsum("in,nij->nj", basis, coefficients[index])
    return gathered


def _quotient(h: FloatArray, dh: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Points and tangents from the homogeneous curve and its derivative (the quotient rule)."""
    # Coordinate-major views (what the forms give): loops along the parameters.
    h, dh = h.T, dh.T
    w = h[3]
    point = h[:3] / w
    return point.T, ((dh[:3] - dh[3] * point) / w).T


def _norm(vectors: FloatArray) -> FloatArray:
    """Each row's length, its squares summed left to right as ``sum(axis=1)`` does."""
    squares = vectors.T**2
    norm: FloatArray = np.sqrt(squares[0] + squares[1] + squares[2])
    return norm


def _blossoms(nurbs: Nurbs, spans: _IntArray) -> FloatArray:
    """The Bernstein coefficients ``(len(spans), degree + 1, 4)`` of the given knot spans."""
    return blossoms(nurbs.knots, nurbs.points, nurbs.degree, spans, spans, [len(spans)])
