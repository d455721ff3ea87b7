"""Arc lengths of NURBS curves as piecewise Chebyshev series, measured many curves at once.

The arc length ``S(u)`` of a curve is measured once, as a piecewise Chebyshev series:

1. on each knot span (a piece to begin with), the speed ``|dC/du|`` is sampled at 65
   Chebyshev–Lobatto points and turned into its Chebyshev coefficients (one matrix product for
   every piece at once). The speed of a polynomial or rational curve is analytic except where
   the curve stops, so the coefficients fall geometrically; a piece whose last eight
   coefficients, times its width, sum to less than ``1e-13`` of the length is done, and any
   other piece is halved (cut in four while its error is over a thousand times that) and
   sampled again, all the pieces of a round in one call;
2. the speed's series integrates exactly: each piece carries the coefficients of ``S`` itself,
   so the length is their sum, and ``S(u)`` anywhere is a piece search and one series.

A cubic's spans are done in the first round and a degree-33 Bézier curve (started from its
quarters) in two, one batch of speed evaluations each: measuring a length costs a few dozen
array operations, and it is those operations on small arrays, not the arithmetic, that cost.
So ``measure_series`` measures many curves in the same rounds: their pieces side by side, each
piece's decisions taken against its own curve's length, the speeds of curves of one kind in one
pass (``NurbsBatch``). Every value is computed by the same operations as for a curve alone
(row by row, element by element, each curve's sums over its own pieces), so a curve measured
with others has the series it has alone, to the bit.

Every loop is bounded: a piece whose series is not finite is never split (splitting cannot
make it a number), no curve splits past ``MAX_PIECES`` pieces in a round, and there are at most
``MAX_ROUNDS`` rounds.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from ..model import FloatArray
from .nurbs import Nurbs, NurbsBatch

__all__ = ["AT_NODES", "MAX_PIECES", "MAX_ROUNDS", "NODES", "POINTS", "ArcSeries", "measure_series"]

#: Accuracy asked of each piece's series of the speed, relative to the curve's length.
_SERIES_TOLERANCE = 1e-13
POINTS = 65
#: Above this degree, the spans of a curve with few spans start as their quarters.
_SMALL_DEGREE = 7
#: A piece whose error is this many times its share is cut in four rather than halved.
_FAR = 1e3
#: The Chebyshev–Lobatto points on [-1, 1], ascending.
NODES = -np.cos(np.pi * np.arange(POINTS) / (POINTS - 1))
#: Values at the nodes to Chebyshev coefficients, and coefficients to those of the integral
#: from -1 (one more term).
_TO_COEFFICIENTS = np.asarray(
    np.linalg.inv(np.polynomial.chebyshev.chebvander(NODES, POINTS - 1)).T, np.float64
)
_TO_INTEGRAL = np.asarray(np.polynomial.chebyshev.chebint(np.eye(POINTS), lbnd=-1, axis=1), np.float64)
#: Coefficients (of up to ``POINTS + 1`` terms) to values at the nodes.
AT_NODES = np.ascontiguousarray(np.polynomial.chebyshev.chebvander(NODES, POINTS).T)
#: The coefficients whose size measures a series' error: its last eight.
_TAIL = POINTS - 8
MAX_ROUNDS = 60
MAX_PIECES = 1 << 20
#: Up to this many values a series is summed by cosines, beyond it by Clenshaw's recurrence.
_FEW_VALUES = 256
#: Pieces whose speed is evaluated at once: a path of thousands of CVs starts with thousands of
#: pieces of 65 nodes each, and evaluating them all in one go held hundreds of bytes per node.
_BLOCK = 1024
#: Pieces of several curves whose speeds are evaluated in one call (a curve's block whole):
#: enough to spread numpy's cost per call, few enough that the temporaries stay small.
_PACK = 128


def _series(x: FloatArray, coefficients: FloatArray) -> FloatArray:
    """``Σ_k coefficients[:, k] T_k(x)`` per row. A few values: ``T_k(x) = cos(k·arccos x)``,
    three array operations whatever the number of terms; many: Clenshaw's recurrence, three
    operations per term on plain vectors, cheaper once the cosines outnumber the calls."""
    if len(x) <= _FEW_VALUES:
        angle = np.arccos(np.clip(x, -1.0, 1.0))[:, None] * np.arange(coefficients.shape[1])
        total: FloatArray = (np.cos(angle) * coefficients).sum(axis=1)
        return total
    rows = np.ascontiguousarray(coefficients.T)
    twice = 2 * np.clip(x, -1.0, 1.0)
    later, last = np.zeros(len(x)), np.zeros(len(x))
    for row in rows[:0:-1]:
        later, last = last, row + twice * last - later
    result: FloatArray = rows[0] + twice / 2 * last - later
    return result


class ArcSeries:
    """The arc length ``S(u)`` of a NURBS curve over its domain, as a Chebyshev series per
    piece, in the curve's units (made by ``measure_series``)."""

    __slots__ = ("cumulative", "integral", "length", "slope", "speed_series", "starts", "widths")

    def __init__(
        self, starts: FloatArray, widths: FloatArray, speed: FloatArray, integral: FloatArray
    ) -> None:
        self.starts = starts
        self.widths = widths
        #: Per piece, in ``x ∈ [-1, 1]``: the speed's coefficients, the same times ``du/dx``
        #: (the slope of ``S`` in ``x``) and those of ``S`` from the piece's start.
        self.speed_series = speed
        self.slope = speed * (widths / 2)[:, None]
        self.integral = integral
        #: ``S`` at each piece's start, and at the end (the length).
        self.cumulative = np.concatenate(([0.0], np.cumsum(integral.sum(axis=1))))
        self.length = float(self.cumulative[-1])

    def _local(self, u: FloatArray) -> tuple[np.ndarray, FloatArray]:
        piece = np.searchsorted(self.starts, u, side="right") - 1
        np.clip(piece, 0, len(self.starts) - 1, out=piece)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(self.widths[piece] > 0, 2 * (u - self.starts[piece]) / self.widths[piece] - 1, -1.0)
        return piece, x

    def at(self, u: FloatArray) -> FloatArray:
        """``S(u)`` for parameters within the domain."""
        piece, x = self._local(u)
        s: FloatArray = self.cumulative[piece] + _series(x, self.integral[piece])
        return s

    def speed(self, u: FloatArray) -> FloatArray:
        """The series' speed ``dS/du``."""
        piece, x = self._local(u)
        return _series(x, self.speed_series[piece])

    def breaks(self) -> FloatArray:
        """The pieces' ends, from the domain's start to its end."""
        return np.append(self.starts, self.starts[-1] + self.widths[-1])


def _first_pieces(nurbs: Nurbs) -> tuple[FloatArray, FloatArray]:
    """The pieces a curve starts from: its spans, or their quarters."""
    spans = nurbs.spans()
    a = np.array([lo for lo, _ in spans] or [nurbs.low])
    b = np.array([hi for _, hi in spans] or [nurbs.low])
    if nurbs.degree > _SMALL_DEGREE and 0 < 4 * len(spans) <= nurbs.degree:
        # A curve of high degree and few spans (a Bézier curve, mostly) has a speed that
        # wiggles more on a span than 65 points follow: start from the quarters rather than
        # spend a round finding that out. Many short spans each have little to follow.
        edges = a[:, None] + (b - a)[:, None] * np.array([0.0, 0.25, 0.5, 0.75])
        a, b = edges.ravel(), np.column_stack((edges[:, 1:], b)).ravel()
    return a, b


def _times(rows: FloatArray, matrix: FloatArray, edges: list[int]) -> FloatArray:
    """``rows @ matrix``, one product per run ``edges[k]:edges[k + 1]``: the rounding of a
    matrix product depends on its shape, so each curve's rows are multiplied as they are when
    the curve is measured alone."""
    product = np.empty((len(rows), matrix.shape[1]))
    for lo, hi in itertools.pairwise(edges):
        np.matmul(rows[lo:hi], matrix, out=product[lo:hi])
    return product


def _curve_edges(owner: np.ndarray, count: int) -> list[int]:
    """Where each curve's pieces begin and end (``owner`` keeps a curve's pieces together)."""
    ends = np.cumsum(np.bincount(owner, minlength=count))
    return [0, *sorted(set(ends.tolist()))]


def _speed_series(batch: NurbsBatch, u: FloatArray, owner: np.ndarray, edges: list[int]) -> FloatArray:
    """The Chebyshev coefficients of the speed on each piece (a row of ``u``: its 65 nodes; its
    curve: ``owner``; each curve's pieces: ``edges``), ``_BLOCK`` pieces of a curve at a time
    (each piece's series is its own), the blocks of several curves evaluated together, about
    ``_PACK`` pieces at once."""
    runs = [s for lo, hi in itertools.pairwise(edges) for s in range(lo, hi, _BLOCK)]
    runs.append(len(u))
    series = np.empty((len(u), POINTS))
    packs = sorted(set(np.searchsorted(runs, np.arange(0, len(u), _PACK)).tolist()))
    for first, last in itertools.pairwise([*packs, len(runs) - 1]):
        lo, hi = runs[first], runs[last]
        bounds = np.array(runs[first : last + 1])
        speed = batch.unit_speed(u[lo:hi].ravel(), owner[bounds[:-1]], np.diff(bounds) * POINTS)
        series[lo:hi] = _times(speed.reshape(-1, POINTS), _TO_COEFFICIENTS, (bounds - lo).tolist())
    return series


def measure_series(curves: Sequence[Nurbs]) -> list[ArcSeries]:
    """The arc-length series of each curve, all measured in the same rounds."""
    batch = NurbsBatch(curves)
    firsts = [_first_pieces(nurbs) for nurbs in curves]
    a = np.concatenate([first[0] for first in firsts])
    b = np.concatenate([first[1] for first in firsts])
    #: Each piece's curve; a curve's pieces stay together, in their order, round after round.
    owner = np.repeat(np.arange(len(curves)), [len(first[0]) for first in firsts])
    done: list[tuple[FloatArray, FloatArray, FloatArray, FloatArray, np.ndarray]] = []
    estimate = np.zeros(0)
    for _ in range(MAX_ROUNDS):
        half = (b - a) / 2
        u = ((a + b) / 2)[:, None] + half[:, None] * NODES
        edges = _curve_edges(owner, len(curves))
        with np.errstate(invalid="ignore", over="ignore"):
            speed = _speed_series(batch, u, owner, edges)
            integral = _times(speed, _TO_INTEGRAL, edges) * half[:, None]
            if not len(estimate):
                # Each curve's first length: the sum of its own pieces' integrals, as alone.
                sums = integral.sum(axis=1)
                bounds = np.cumsum(np.bincount(owner, minlength=len(curves)))[:-1]
                estimate = np.array([max(float(part.sum()), 1e-300) for part in np.split(sums, bounds)])
            error = np.abs(speed[:, _TAIL:]).sum(axis=1) * (b - a)
        # NaN is never an error: splitting cannot make it a number.
        bad = error > _SERIES_TOLERANCE * estimate[owner]
        crowded = np.bincount(owner, minlength=len(curves)) > MAX_PIECES
        if crowded.any():
            bad[crowded[owner]] = False
        good = ~bad
        done.append((a[good], b[good], speed[good], integral[good], owner[good]))
        if not bad.any():
            break
        # Far from converged, a piece is cut in four, else halved: fewer rounds, hardly more
        # speed evaluations (a quarter of a smooth piece converges much faster).
        parts = np.where(error[bad] > _FAR * _SERIES_TOLERANCE * estimate[owner[bad]], 4, 2)
        source = np.repeat(np.arange(len(parts)), parts)
        step = np.arange(len(source)) - np.repeat(np.cumsum(parts) - parts, parts)
        lo, width, count = a[bad][source], (b[bad] - a[bad])[source], parts[source]
        a = lo + width * (step / count)
        b = np.where(step + 1 == count, b[bad][source], lo + width * ((step + 1) / count))
        owner = owner[bad][source]
    return _assemble(done, len(curves))


def _assemble(
    done: list[tuple[FloatArray, FloatArray, FloatArray, FloatArray, np.ndarray]], count: int
) -> list[ArcSeries]:
    """Each curve's finished pieces in order of their start (ties in the order they were done),
    as its own arrays: a curve kept in a cache holds its pieces, not the whole batch's."""
    starts = np.concatenate([d[0] for d in done])
    owner = np.concatenate([d[4] for d in done])
    order = np.lexsort((starts, owner))
    starts = starts[order]
    # One array at a time: a curve of 20,000 CVs has tens of MB of them.
    widths = np.concatenate([d[1] for d in done])[order] - starts
    speed = np.concatenate([d[2] for d in done])[order]
    integral = np.concatenate([d[3] for d in done])[order]
    if count == 1:
        return [ArcSeries(starts, widths, speed, integral)]
    ends = np.cumsum(np.bincount(owner, minlength=count)).tolist()
    return [
        ArcSeries(starts[lo:hi].copy(), widths[lo:hi].copy(), speed[lo:hi].copy(), integral[lo:hi].copy())
        for lo, hi in itertools.pairwise([0, *ends])
    ]
