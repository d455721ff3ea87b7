"""One channel's values as few Hermite vertices as keep it within a tolerance (the bake's fitting).

A channel of any kind (time warps, a motion path, a scalar) is a function of time; ``fit`` turns
it into one parameter curve that the core evaluator reads back within ``tolerance`` of the
function at every time of a grid (the bake's check grid, ten times finer than its step):

1. **Values and slopes.** The function at every grid time, and on each side of each one its
   derivative by a second-order one-sided difference (``h`` a power of two far below the grid
   spacing, so ``t ± h`` are exact): the left one is a vertex's in-slope, the right one its
   out-slope, so a kink (a vertex of the original, a warp's) sits at a vertex exactly. Where the
   two agree the centred difference serves both (a smooth vertex).
2. **Jumps.** A grid interval whose change is far from what its neighbours predict is bisected
   down to the resolution of doubles; a change that does not shrink with the interval is a jump
   (a stepped curve held between its vertices, a CYCLE seam, a stepped warp). The vertex before a
   jump gets a ``TAN_STEP`` out-tangent, and holds its value until the next; a run that holds one
   value exactly between jumps is one stepped vertex, so a stepped channel stays stepped and
   equals the original at every grid time, not just within the tolerance.
3. **Vertices where needed.** Starting from the grid's ends and both sides of every jump, every
   segment whose largest error exceeds the tolerance gets a vertex at the grid time of that
   error (all segments at once each round), with the original's value and slopes, until none
   does. A vertex's value is exact, so this ends at the latest with a vertex at every grid time.
   Then every vertex whose two segments merged stay within the tolerance is dropped.

Vertices are ``TAN_FIXED`` with the pair ``(1, slope)`` (``(-1, -slope)`` pointing back for the
in-tangent, as Alias writes): the one type Alias itself reads the stored pair for, and the
evaluator always does (``hermite``); a zero slope is ``TAN_FLAT``. Extrapolation is CONSTANT on
both sides: the bake covers its range. A function that is constant on the grid is one vertex.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

from ..evaluate.hermite import CurveEvaluator
from ..model import Extrapolation, FloatArray, ParameterCurve, Tangent
from ..offsets import make_span

__all__ = ["FLOOR", "RELATIVE_TOLERANCE", "Fit", "Function", "NotFinite", "fit", "tolerance_for"]

#: Values of the channel at the given (finite) times.
Function: TypeAlias = Callable[[FloatArray], FloatArray]
BoolArray: TypeAlias = npt.NDArray[np.bool_]
IndexArray: TypeAlias = npt.NDArray[np.intp]

#: The default tolerance, relative to the channel's value range on the grid.
RELATIVE_TOLERANCE = 1e-6
#: The least default tolerance, relative to the channel's largest magnitude (at least 1): a
#: constant channel, or one that varies by rounding only, is not chased below what doubles hold.
FLOOR = 1e-9

#: Bisections of a suspect interval at most (the resolution of doubles comes first).
_BISECTIONS = 64
#: A change that keeps this share of the interval's change down to the resolution is a jump.
_JUMP_SHARE = 0.25
#: In- and out-slopes this close (relative) are one smooth slope.
_SMOOTH = 1e-6
_NOWHERE = make_span(0, 0)
_FIXED, _FLAT, _STEP = int(Tangent.FIXED), int(Tangent.FLAT), int(Tangent.STEP)


class NotFinite(ValueError):
    """The channel is NaN or infinite somewhere on the grid: no curve holds it."""


@dataclass(frozen=True, slots=True)
class Fit:
    """The fitted curve and what it was fitted to."""

    curve: ParameterCurve
    #: The tolerance the curve was fitted within (absolute, in the channel's units).
    tolerance: float
    #: How many vertices hold their value to the next (``TAN_STEP`` out-tangents).
    steps: int


def tolerance_for(values: FloatArray, tolerance: float | None) -> float:
    """``tolerance`` when given; else ``RELATIVE_TOLERANCE`` of the value range, at least ``FLOOR``
    of the largest magnitude (and of 1)."""
    if tolerance is not None:
        return tolerance
    scale = max(1.0, float(np.max(np.abs(values))))
    # Scaled before the difference: the range of values near the largest doubles overflows.
    spread = RELATIVE_TOLERANCE * float(np.max(values)) - RELATIVE_TOLERANCE * float(np.min(values))
    return max(spread, FLOOR * scale)


def fit(function: Function, grid: FloatArray, name: str, tolerance: float | None = None) -> Fit:
    """The curve ``name`` within the tolerance of ``function`` at every time of ``grid`` (sorted,
    distinct, finite, at least one time); ``NotFinite`` when the function is not finite there."""
    values = np.asarray(function(grid), dtype=np.float64)
    if not np.all(np.isfinite(values)):
        raise NotFinite(f"the channel is not finite at {float(grid[~np.isfinite(values)][0]):g}")
    limit = tolerance_for(values, tolerance)
    if np.all(values == values[0]):
        zero = np.zeros(1)
        return Fit(_curve(name, grid[:1], values[:1], zero, zero, np.zeros(1, dtype=bool)), limit, 0)
    left, right = _slopes(function, grid, values, limit)
    vertices, stepped = _pieces(values, _jumps(function, grid, values, limit))
    samples = _Samples(name, grid, values, left, right, stepped)
    while True:
        worst = _worst(samples.error(vertices), vertices, limit)
        if not len(worst):
            break
        vertices = np.union1d(vertices, worst)
    vertices = _thinned(samples, vertices, limit)
    return Fit(samples.curve(vertices), limit, int(np.count_nonzero(stepped[vertices][:-1])))


@dataclass(frozen=True, slots=True)
class _Samples:
    """What vertices are made of: the grid, the values and slopes there, where values hold."""

    name: str
    grid: FloatArray
    values: FloatArray
    left: FloatArray
    right: FloatArray
    stepped: BoolArray

    def curve(self, vertices: IndexArray) -> ParameterCurve:
        return _curve(
            self.name,
            self.grid[vertices],
            self.values[vertices],
            self.left[vertices],
            self.right[vertices],
            self.stepped[vertices],
        )

    def error(self, vertices: IndexArray) -> FloatArray:
        """``|curve - values|`` at every grid time for the curve of these vertices."""
        return np.abs(CurveEvaluator(self.curve(vertices))(self.grid, ordered=True) - self.values)


def _slopes(
    function: Function, grid: FloatArray, values: FloatArray, limit: float
) -> tuple[FloatArray, FloatArray]:
    """Left and right derivatives at every grid time (one centred slope where they agree)."""
    spacing = float(np.min(np.diff(grid))) if len(grid) > 1 else 1.0
    h = 2.0 ** math.floor(math.log2(spacing / 64))
    back, back2, ahead, ahead2 = (function(grid + k * h) for k in (-1.0, -2.0, 1.0, 2.0))
    with np.errstate(invalid="ignore", over="ignore"):
        left = (3 * values - 4 * back + back2) / (2 * h)
        right = (4 * ahead - ahead2 - 3 * values) / (2 * h)
        centred = (ahead - back) / (2 * h)
        scale = np.maximum(np.maximum(np.abs(left), np.abs(right)), limit / spacing)
        smooth = np.abs(left - right) <= _SMOOTH * scale
    left = np.where(smooth, centred, left)
    right = np.where(smooth, centred, right)
    # Next to a jump a difference crosses it: it is not finite or not used (a stepped side).
    return np.nan_to_num(left, posinf=0.0, neginf=0.0), np.nan_to_num(right, posinf=0.0, neginf=0.0)


def _jumps(function: Function, grid: FloatArray, values: FloatArray, limit: float) -> BoolArray:
    """Which grid intervals hold a discontinuity (one flag per interval)."""
    delta = np.diff(values)
    suspect = np.abs(delta) > limit
    if len(delta) >= 3:
        # A smooth function's change is close to the mean of its neighbours' (the ends: to the
        # one neighbour's); a jump's is not.
        predicted = np.empty_like(delta)
        predicted[1:-1] = (delta[:-2] + delta[2:]) / 2
        predicted[0], predicted[-1] = delta[1], delta[-2]
        suspect &= np.abs(delta - predicted) > limit
    index = np.flatnonzero(suspect)
    jumps = np.zeros(len(delta), dtype=bool)
    if not len(index):
        return jumps
    a, b = grid[index], grid[index + 1]
    fa, fb = values[index], values[index + 1]
    for _ in range(_BISECTIONS):
        middle = (a + b) / 2
        live = (middle > a) & (middle < b)
        if not live.any():
            break
        fm = np.asarray(function(middle), dtype=np.float64)
        with np.errstate(invalid="ignore"):
            lower = np.abs(fm - fa) >= np.abs(fb - fm)
        take_b = live & lower
        take_a = live & ~lower
        b, fb = np.where(take_b, middle, b), np.where(take_b, fm, fb)
        a, fa = np.where(take_a, middle, a), np.where(take_a, fm, fa)
    with np.errstate(invalid="ignore"):
        change = np.abs(fb - fa)
        jumps[index] = (change > limit) & (change >= _JUMP_SHARE * np.abs(delta[index]))
    return jumps


def _pieces(values: FloatArray, jumps: BoolArray) -> tuple[IndexArray, BoolArray]:
    """The first vertices (grid indices) and which grid times hold their value (``TAN_STEP``).

    Every continuous piece between jumps starts and ends with a vertex, and the end before a jump
    holds; a piece of one value throughout is its first vertex, holding (the last piece keeps its
    end too: the grid's end is always a vertex).
    """
    n = len(values)
    cut = np.flatnonzero(jumps)
    starts = np.concatenate(([0], cut + 1))
    ends = np.concatenate((cut, [n - 1]))
    stepped = np.zeros(n, dtype=bool)
    stepped[cut] = True
    changes = np.concatenate(([0], np.cumsum(values[1:] != values[:-1])))
    constant = (changes[ends] == changes[starts]) & (ends > starts)
    stepped[starts[constant]] = True
    dropped = ends[constant & (ends < n - 1)]
    vertices = np.setdiff1d(np.union1d(starts, ends), dropped)
    stepped[n - 1] = False
    return vertices, stepped


def _worst(error: FloatArray, vertices: IndexArray, limit: float) -> IndexArray:
    """For every segment whose largest error exceeds ``limit``, the grid index of that error."""
    largest = np.maximum.reduceat(error, vertices)
    over = largest > limit
    if not over.any():
        return np.zeros(0, dtype=np.intp)
    segment = np.repeat(np.arange(len(vertices)), np.diff(np.append(vertices, len(error))))
    hits = np.flatnonzero(over[segment] & (error == largest[segment]))
    _, first = np.unique(segment[hits], return_index=True)
    return hits[first]


def _thinned(samples: _Samples, vertices: IndexArray, limit: float) -> IndexArray:
    """The vertices without those the curve does not need: insertion at the largest error leaves
    some a better placed one made redundant (around a kink, a flat end).

    Vertices that are not neighbours are tried together (every other one, alternately), since a
    Hermite segment depends on its two ends only: each removal merges two segments, kept when the
    merged one is within the limit. The range's ends and both sides of a step always stay.
    """
    idle = 0
    parity = 1
    while idle < 2 and len(vertices) > 2:
        inner = np.arange(1, len(vertices) - 1)
        held = samples.stepped[vertices]
        candidates = inner[(inner % 2 == parity) & ~held[inner] & ~held[inner - 1]]
        parity = 1 - parity
        if not len(candidates):
            idle += 1
            continue
        trial = np.delete(vertices, candidates)
        largest = np.maximum.reduceat(samples.error(trial), trial)
        merged = np.searchsorted(trial, vertices[candidates - 1])
        removable = candidates[largest[merged] <= limit]
        idle = 0 if len(removable) else idle + 1
        vertices = np.delete(vertices, removable)
    return vertices


def _curve(
    name: str,
    times: FloatArray,
    values: FloatArray,
    in_slopes: FloatArray,
    out_slopes: FloatArray,
    holds: BoolArray,
) -> ParameterCurve:
    """A parameter curve of these vertices: ``holds`` marks ``TAN_STEP`` out-tangents (and the next
    vertex's in-tangent, as Alias writes both sides of a step)."""
    after_step = np.concatenate(([False], holds[:-1]))
    m_in = np.where(after_step, 0.0, in_slopes) + 0.0
    m_out = np.where(holds, 0.0, out_slopes) + 0.0
    in_types = np.where(after_step, _STEP, np.where(m_in == 0, _FLAT, _FIXED)).astype(np.int8)
    out_types = np.where(holds, _STEP, np.where(m_out == 0, _FLAT, _FIXED)).astype(np.int8)
    ones = np.ones(len(times))
    return ParameterCurve.from_columns(
        name,
        _NOWHERE,
        _NOWHERE,
        Extrapolation.CONSTANT,
        Extrapolation.CONSTANT,
        np.array(times, dtype=np.float64),
        np.array(values, dtype=np.float64),
        in_types,
        out_types,
        np.column_stack((-ones, -m_in + 0.0)),
        np.column_stack((ones, m_out)),
    )
