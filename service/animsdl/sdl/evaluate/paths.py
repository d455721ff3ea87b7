"""Motion paths: a percentage of arc length to a 3-D point (language reference §3.4).

The arc length ``S(u)`` is measured once per path, as a piecewise Chebyshev series
(``series``: many paths of a request measured in the same rounds, ``build_paths``).

The inverse ``u(s)`` is not tabulated in advance:

* a batch of up to ``_FEW_SAMPLES`` arc lengths (the default range of a file is tens of frames)
  is solved directly, by safeguarded Newton steps on each sample's piece of the series
  (vectorised over the batch), to the series' rounding;
* a larger batch goes through a table of cubic Hermite interpolants whose end slopes are
  ``du/ds = 1/speed``, built on the first such batch from the series (never the curve): each
  piece is checked at interior points by the series' ``S`` of the interpolated parameter and
  split until the arc length it lands on is within ``TOLERANCE`` of the one asked for. A sample
  is then a search in the table, a cubic, and one NURBS evaluation, so a million percentages
  cost a few dozen array operations.

The two agree within ``TOLERANCE`` of the length; which one a batch takes depends on its size
alone, so the same request always gives the same values.

Everything works in the curve's ``unit`` (its largest coordinate), so every intermediate value
is finite whatever the magnitude of the CVs, and every loop is bounded: a piece whose series is
not finite is never split and a residual that is not finite ends its Newton steps (neither
can make it a number), no step splits past ``MAX_PIECES`` pieces or ``MAX_ROUNDS`` rounds,
and Newton stops after ``_MAX_STEPS`` (bisection alone needs about 55).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..model import Extrapolation, FloatArray
from . import kernels
from .nurbs import Nurbs, points_of
from .series import AT_NODES, MAX_PIECES, MAX_ROUNDS, NODES, POINTS, ArcSeries, measure_series

__all__ = [
    "GROUP_CVS",
    "GROUP_PATHS",
    "TOLERANCE",
    "ArcLength",
    "PathEvaluator",
    "build_paths",
    "curve_length",
    "curve_lengths",
    "invert",
    "path_points",
]

#: Accuracy of the arc-length inversion, relative to the curve's length (the reference asks 1e-9).
TOLERANCE = 1e-10
_MAX_STEPS = 64
#: Curves measured together hold at most this many CVs (or one curve, whatever its size) and
#: are this many at most: enough to spread numpy's cost per call, few enough bytes (a cubic's
#: path holds a few kB per CV) to stay well within the path cache's budget.
GROUP_CVS = 512
GROUP_PATHS = 64
#: Batches up to this size are inverted by Newton steps; larger ones through the table.
_FEW_SAMPLES = 2048
#: The orders of the integral's terms, ``k`` of ``T_k``.
_ORDERS = np.arange(POINTS + 1)


def curve_length(nurbs: Nurbs) -> float:
    """The arc length over the domain (the series alone, without the inverse table)."""
    return curve_lengths([nurbs])[0]


def curve_lengths(curves: Sequence[Nurbs]) -> list[float]:
    """``curve_length`` of each curve, measured in groups (the same values as alone)."""
    lengths: list[float] = []
    group: list[Nurbs] = []
    for nurbs in [*curves, None]:
        if group and (
            nurbs is None
            or len(group) == GROUP_PATHS
            or sum(len(n.points) for n in group) + len(nurbs.points) > GROUP_CVS
        ):
            lengths.extend(
                series.length * n.unit for series, n in zip(measure_series(group), group, strict=True)
            )
            group = []
        if nurbs is not None:
            group.append(nurbs)
    return lengths


class ArcLength:
    """The arc length of a NURBS curve over its domain, and its inverse.

    A batch of up to ``_FEW_SAMPLES`` arc lengths is inverted directly, by safeguarded Newton
    steps on the series (vectorised over the batch: a handful of array operations per step); a
    larger one through the Hermite table, built on the first such batch. Either way a sample
    lands within ``TOLERANCE`` of the length (the direct one much closer), and a given batch
    always takes the same way, so a request gives the same values however often it is made.
    """

    __slots__ = ("_grid", "_table", "length", "nurbs", "series", "unit_length")

    def __init__(self, nurbs: Nurbs, series: ArcSeries | None = None) -> None:
        """``series``: the curve's, when it was measured already (with others)."""
        self.nurbs = nurbs
        self.series = measure_series([nurbs])[0] if series is None else series
        #: The length in the curve's units (the table's), and in the file's.
        self.unit_length = self.series.length
        self.length = self.unit_length * nurbs.unit
        self._table: _Table | None = None
        self._grid: _Grid | None = None

    def parameters(self, s: FloatArray) -> FloatArray:
        """The curve parameters at arc lengths ``s`` in ``[0, unit_length]`` (in units)."""
        s = np.asarray(s, dtype=np.float64)
        if len(s) <= _FEW_SAMPLES:
            return invert([self], [s])[0]
        return self.table().parameters(s)

    def table(self) -> _Table:
        """The inverse table of large batches, built on the first call."""
        table = self._table
        if table is None:
            # Built whole, then published in one assignment: a thread reading meanwhile sees
            # either no table or a finished one.
            table = self._table = _Table(self.series, TOLERANCE * self.unit_length)
        return table

    def grid(self) -> _Grid:
        """The first guesses of the direct inversion, built on the first call."""
        grid = self._grid
        if grid is None:
            grid = self._grid = _Grid(self.series)
        return grid


def _joined(arrays: list[FloatArray]) -> FloatArray:
    """One array of rows: a single curve's own (a curve of 20,000 CVs holds tens of MB of
    series), several curves' concatenated."""
    return arrays[0] if len(arrays) == 1 else np.concatenate(arrays)


def invert(arcs: Sequence[ArcLength], lengths: Sequence[FloatArray]) -> list[FloatArray]:
    """The parameters of each curve at its own arc lengths (in units, at most ``_FEW_SAMPLES``
    per curve), every curve's Newton steps in the same array operations.

    Each ``S(u) = s`` is solved within its piece: Newton steps from the guess of the node grid
    (``_Grid``), kept inside the bracket of its two nodes and then of the signs seen (a step
    that leaves it is a bisection instead), until the residual is at the rounding of the series
    (``2^-50`` of its own curve's length) or the step is below a few ulps. From that guess Newton
    needs one step and a check; bisection alone would end in about 55. The pieces of all the
    curves are rows side by side and every operation is element by element or along one row,
    so each value is the one its curve alone gives, to the bit: inverting the few dozen frames
    of a default range costs a curve its share of a few dozen array operations, not its own."""
    grids = [arc.grid() for arc in arcs]
    counts = [len(s) for s in lengths]
    s = _joined(list(lengths))
    local = _joined([grid.interval(part) for grid, part in zip(grids, lengths, strict=True)])
    piece, node = np.divmod(local, POINTS - 1)
    series = [arc.series for arc in arcs]
    if len(arcs) > 1:
        piece += np.repeat(np.cumsum([0] + [len(one.starts) for one in series[:-1]]), counts)
    x, low, high = _guess(
        _joined([grid.values for grid in grids]), _joined([grid.slopes for grid in grids]), piece, node, s
    )
    target = s - _joined([one.cumulative[:-1] for one in series])[piece]
    integral = _joined([one.integral for one in series])[piece]
    speed = _joined([one.slope for one in series])[piece]
    tolerance = np.repeat([2.0**-50 * arc.unit_length for arc in arcs], counts)
    # The unfinished samples' own arrays, compacted as samples finish (most finish together).
    active, here = np.arange(len(s)), x.copy()
    for _ in range(_MAX_STEPS):
        if not len(active):
            break
        powers = np.cos(np.arccos(here)[:, None] * _ORDERS)
        residual = (powers * integral).sum(axis=1) - target
        slope = (powers[:, :POINTS] * speed).sum(axis=1)
        low = np.where(residual < 0, here, low)
        high = np.where(residual > 0, here, high)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            step = here - residual / slope
        inside = (step > low) & (step < high)
        # NaN is never unfinished: no step can make it a number.
        going = np.abs(residual) > tolerance
        moved = np.where(going, np.where(inside, step, (low + high) / 2), here)
        x[active] = moved
        going &= np.abs(moved - here) > 4e-16
        if not going.all():
            active, moved, target, low, high, tolerance = (
                active[going],
                moved[going],
                target[going],
                low[going],
                high[going],
                tolerance[going],
            )
            integral, speed = integral[going], speed[going]
        here = moved
    starts = _joined([one.starts for one in series])[piece]
    widths = _joined([one.widths for one in series])[piece]
    u: FloatArray = np.clip(starts + (x + 1) / 2 * widths, starts, starts + widths)
    # No length is no parameter, as through the table.
    u[np.isnan(s)] = np.nan
    return np.split(u, np.cumsum(counts)[:-1]) if len(arcs) > 1 else [u]


class _Grid:
    """``S`` and its slope at every piece's nodes, for a first guess of ``S(u) = s``: a search
    among the nodes, then the cubic Hermite inverse between two of them (their spacing is a
    sixty-fourth of the piece or less, so the guess is within about 1e-9 of it)."""

    __slots__ = ("slopes", "starts", "values")

    def __init__(self, series: ArcSeries) -> None:
        #: ``S`` at the nodes of each piece ``(pieces, POINTS)`` and its slope in ``x`` there.
        self.values = series.cumulative[:-1, None] + series.integral @ AT_NODES
        self.slopes = series.slope @ AT_NODES[:POINTS]
        # Sorted for the search even where rounding makes a standing curve's S dip by an ulp.
        self.starts = np.maximum.accumulate(self.values[:, :-1].ravel())

    def interval(self, s: FloatArray) -> np.ndarray:
        """Each sample's interval between two nodes, counted over every piece's."""
        interval = np.searchsorted(self.starts, s, side="right") - 1
        np.clip(interval, 0, len(self.starts) - 1, out=interval)
        return interval


def _guess(
    values: FloatArray, slopes: FloatArray, piece: np.ndarray, node: np.ndarray, s: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The guess of each sample's ``x`` in its piece (a row of ``values`` and ``slopes``, the
    grids') and the nodes around it."""
    s0, s1 = values[piece, node], values[piece, node + 1]
    low, high = NODES[node], NODES[node + 1]
    ds, dx = s1 - s0, high - low
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        tau = np.clip(np.where(ds > 0, (s - s0) / ds, 0.0), 0.0, 1.0)
        secant = dx / ds
        m0, m1 = (
            np.where(m > 0, 1.0 / m, secant) * ds for m in (slopes[piece, node], slopes[piece, node + 1])
        )
        cubic = low + tau * (m0 + tau * ((3 * dx - 2 * m0 - m1) + tau * (m0 + m1 - 2 * dx)))
    x = np.where(np.isfinite(cubic), np.clip(cubic, low, high), low)
    return x, low.copy(), high.copy()


class _Table:
    """The inverse ``u(s)`` as cubic Hermite pieces, checked against the series."""

    __slots__ = ("_b0", "_b1", "_b2", "_b3", "_s", "_scale", "_u")

    def __init__(self, series: ArcSeries, tolerance: float) -> None:
        """Split pieces until each one's interpolant lands within tolerance; a piece that has
        passed is never tested again (its ends, hence its cubic, do not change).

        The first pieces (the series', of any shape) are tested at a quarter, a half and three
        quarters; a piece made by splitting is small enough for the interpolant's error to be
        its leading term, ``τ²(1-τ)²`` times a constant, largest at the middle, where it is
        tested. A failing piece is split into as many parts as that error says it needs (it
        falls as the fourth power of their length), so that few pieces are tested twice.
        """
        u, s = series.breaks(), series.cumulative
        speed = series.speed(u)
        pending = np.ones(len(u) - 1, dtype=bool)
        fractions: tuple[float, ...] = (0.25, 0.5, 0.75)
        for _ in range(MAX_ROUNDS):
            self._build(u, s, speed, series.length)
            if series.length == 0 or len(u) > MAX_PIECES:
                return
            pieces = np.flatnonzero(pending)
            error = np.zeros(len(pieces))
            for fraction in fractions:
                target = s[pieces] + fraction * (s[pieces + 1] - s[pieces])
                reached = series.at(self._parameters(target, pieces))
                # NaN is never an error: splitting cannot make it a number.
                error = np.fmax(error, np.nan_to_num(np.abs(reached - target), nan=0.0))
            fractions = (0.5,)
            bad = error > tolerance
            split = pieces[bad]
            if not len(split):
                return
            with np.errstate(over="ignore"):
                parts = np.clip(np.ceil(1.2 * (error[bad] / tolerance) ** 0.25), 2, 64).astype(np.intp)
            owner = np.repeat(split, parts - 1)
            # The k - 1 inner points of a piece split in k: 1/k, ..., (k-1)/k of the way.
            first = np.repeat(np.cumsum(parts - 1) - (parts - 1), parts - 1)
            step = (np.arange(len(owner)) - first + 1) / np.repeat(parts, parts - 1)
            inner = u[owner] + step * (u[owner + 1] - u[owner])
            u = np.insert(u, owner + 1, inner)
            s = np.insert(s, owner + 1, series.at(inner))
            speed = np.insert(speed, owner + 1, series.speed(inner))
            # The new pieces are those of the split ones: each piece j of the old table is now
            # piece j + (inner points inserted before it), followed by its parts - 1 new ones.
            shift = np.concatenate(([0], np.cumsum(np.bincount(owner, minlength=len(s) - len(inner) - 1))))
            pending = np.zeros(len(u) - 1, dtype=bool)
            for offset in range(int(parts.max())):
                chosen = parts > offset
                pending[split[chosen] + shift[split[chosen]] + offset] = True

    def _build(self, u: FloatArray, s: FloatArray, speed: FloatArray, length: float) -> None:
        """Hermite coefficients of ``u(s)`` per piece, in ``τ = (s - S_j) / ΔS_j``."""
        ds, du = np.diff(s), np.diff(u)
        with np.errstate(divide="ignore", invalid="ignore"):
            secant = np.where(ds > 0, du / ds, 0.0)
            tiny = speed <= 1e-12 * max(length, 1e-300) / max(u[-1] - u[0], 1e-300)
            slope = np.where(tiny, np.nan, 1.0 / speed)
        m0 = np.where(np.isnan(slope[:-1]), secant, slope[:-1]) * ds
        m1 = np.where(np.isnan(slope[1:]), secant, slope[1:]) * ds
        self._s, self._u = s, u
        self._b0 = u[:-1]
        self._b1 = m0
        self._b2 = 3 * du - 2 * m0 - m1
        self._b3 = m0 + m1 - 2 * du
        with np.errstate(divide="ignore"):
            self._scale = np.where(ds > 0, 1.0 / ds, 0.0)

    def _parameters(self, s: FloatArray, piece: np.ndarray) -> FloatArray:
        tau = (s - self._s[piece]) * self._scale[piece]
        u = self._b0[piece] + tau * (self._b1[piece] + tau * (self._b2[piece] + tau * self._b3[piece]))
        clipped: FloatArray = np.clip(u, self._u[piece], self._u[piece + 1])
        return clipped

    def rows(self) -> tuple[FloatArray, FloatArray]:
        """The arc lengths of the pieces' ends, and per piece ``(1 / ΔS, b0, b1, b2, b3, u at
        its start, u at its end)``: ``parameters`` as a compiled loop takes it."""
        columns = (self._scale, self._b0, self._b1, self._b2, self._b3, self._u[:-1], self._u[1:])
        return self._s, np.ascontiguousarray(np.column_stack(columns))

    def parameters(self, s: FloatArray) -> FloatArray:
        piece = np.searchsorted(self._s, s, side="right") - 1
        np.clip(piece, 0, len(self._s) - 2, out=piece)
        return self._parameters(s, piece)


class PathEvaluator:
    """A motion path: percentages (frames, when nothing warps it) to points ``(N, 3)``."""

    __slots__ = ("_compiled", "_lines", "arc", "nurbs", "post", "pre")

    def __init__(
        self, nurbs: Nurbs, pre: Extrapolation, post: Extrapolation, series: ArcSeries | None = None
    ) -> None:
        """``series``: the curve's arc length, when it was measured already (``build_paths``)."""
        self.nurbs = nurbs
        self.arc = ArcLength(nurbs, series)
        # IDENTITY has no meaning on a path (SDL332): it behaves as CONSTANT.
        self.pre = Extrapolation.CONSTANT if pre is Extrapolation.IDENTITY else pre
        self.post = Extrapolation.CONSTANT if post is Extrapolation.IDENTITY else post
        self._lines: tuple[FloatArray, FloatArray] | None = None
        self._compiled: tuple[object, ...] | None = None

    def _end_lines(self) -> tuple[FloatArray, FloatArray]:
        """The points at both ends and the unit directions there: what LINEAR extrapolation
        follows, found on first use (most paths are never sampled past their ends)."""
        lines = self._lines
        if lines is None:
            ends = np.array([self.nurbs.low, self.nurbs.high])
            points, tangents = self.nurbs.unit_tangents(ends)
            directions = np.array([self._direction(points[i], tangents[i], i) for i in (0, 1)])
            lines = self._lines = (points * self.nurbs.unit, directions)
        return lines

    def _direction(self, point: FloatArray, tangent: FloatArray, end: int) -> FloatArray:
        """The unit tangent at an end; where the curve stops there (zero speed), the direction
        of the last bit of curve before it instead. ``point`` and ``tangent`` are in units."""
        norm = float(np.linalg.norm(tangent))
        if norm > 0:
            return tangent / norm
        low, high = self.nurbs.low, self.nurbs.high
        inner = low + 1e-6 * (high - low) if end == 0 else high - 1e-6 * (high - low)
        chord = point - self.nurbs.unit_tangents(np.array([inner]))[0][0]
        chord = -chord if end == 0 else chord
        norm = float(np.linalg.norm(chord))
        return chord / norm if norm > 0 else np.zeros(3)

    @property
    def length(self) -> float:
        return self.arc.length

    def __call__(self, percent: FloatArray) -> FloatArray:
        """Points ``(N, 3)`` at percentages of arc length. A batch that goes through the
        inverse table is one compiled loop when the loops are warmed up (``kernels``) and the
        curve is of degree 7 or less; else ``numpy_points``. Both give the same values."""
        compiled = kernels.active()
        p = np.asarray(percent, dtype=np.float64)
        if compiled is None or p.ndim != 1 or len(p) <= _FEW_SAMPLES or self.nurbs.power_form() is None:
            return self.numpy_points(p)
        if self._compiled is None:
            self._compiled = self._kernel_arguments()
        out = np.empty((len(p), 3))
        compiled.path(np.ascontiguousarray(p), out, int(self.pre), int(self.post), *self._compiled)
        return out

    def _kernel_arguments(self) -> tuple[object, ...]:
        form = self.nurbs.power_form()
        assert form is not None
        lengths = np.array([self.arc.unit_length, self.arc.length, self.nurbs.unit])
        ends, directions = self._end_lines()
        return (
            lengths,
            np.ascontiguousarray(ends),
            np.ascontiguousarray(directions),
            *kernels.path_tables(*self.arc.table().rows(), *form),
        )

    def numpy_points(self, percent: FloatArray) -> FloatArray:
        """``__call__`` by whole-array operations (the path without compiled loops)."""
        p = np.asarray(percent, dtype=np.float64)
        below, above = p < 0, p > 100
        lengths = self._lengths(p, below, above)
        return self._extended(p, below, above, self.nurbs.points_at(self.arc.parameters(lengths)))

    def _lengths(self, p: FloatArray, below: np.ndarray, above: np.ndarray) -> FloatArray:
        """The arc lengths (in units) at percentages, those past an end mapped by its
        extrapolation: CYCLE and OSCILLATE within the path, the others at the end."""
        mapped = p
        if below.any() or above.any():
            mapped = p.copy()
            for mask, kind, end in ((below, self.pre, 0.0), (above, self.post, 100.0)):
                if not mask.any():
                    continue
                if kind is Extrapolation.CYCLE:
                    mapped[mask] = np.mod(p[mask], 100.0)
                elif kind is Extrapolation.OSCILLATE:
                    cycles, phase = np.divmod(p[mask], 100.0)
                    mapped[mask] = np.where(np.mod(cycles, 2) == 1, 100.0 - phase, phase)
                else:
                    mapped[mask] = end
        lengths: FloatArray = mapped / 100.0 * self.arc.unit_length
        return lengths

    def _extended(
        self, p: FloatArray, below: np.ndarray, above: np.ndarray, points: FloatArray
    ) -> FloatArray:
        """``points`` with those past a LINEAR end on the line it follows."""
        for mask, kind, end, index in ((below, self.pre, 0.0, 0), (above, self.post, 100.0, 1)):
            if kind is Extrapolation.LINEAR and mask.any():
                beyond = (p[mask] - end) / 100.0 * self.arc.length
                ends, directions = self._end_lines()
                points[mask] = ends[index] + beyond[:, None] * directions[index]
        return points


def path_points(paths: Sequence[PathEvaluator], percent: FloatArray) -> list[FloatArray]:
    """Each path's points at the same percentages: ``path(percent)`` of each, to the bit.

    Up to ``_FEW_SAMPLES`` percentages (what ``__call__`` inverts directly, compiled loops or
    not), the paths' Newton steps (``invert``) and their NURBS evaluations (``points_of``) are
    worked together: a file of a thousand paths sampled at the frames of its default range
    costs a few dozen array operations per group of paths, not per path."""
    p = np.asarray(percent, dtype=np.float64)
    if len(paths) < 2 or p.ndim != 1 or not 0 < len(p) <= _FEW_SAMPLES:
        return [path(p) for path in paths]
    below, above = p < 0, p > 100
    lengths = [path._lengths(p, below, above) for path in paths]
    parameters = invert([path.arc for path in paths], lengths)
    points = points_of([path.nurbs for path in paths], parameters)
    return [path._extended(p, below, above, q) for path, q in zip(paths, points, strict=True)]


def build_paths(specs: Sequence[tuple[Nurbs, Extrapolation, Extrapolation]]) -> list[PathEvaluator]:
    """A path per ``(curve, pre, post)``, their arc lengths measured together: what a request
    of many paths costs is then mostly their arithmetic, not numpy's cost per call (the values
    are those of each path built alone)."""
    measured = measure_series([nurbs for nurbs, _, _ in specs])
    return [
        PathEvaluator(nurbs, pre, post, series)
        for (nurbs, pre, post), series in zip(specs, measured, strict=True)
    ]
