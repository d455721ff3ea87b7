"""Compiled loops for the evaluators' hot paths, with the numpy code as the reference.

numpy evaluates a curve as a search and a dozen whole-array operations, each reading and
writing every sample: memory traffic and temporaries bound it at about 50 M samples/s on a
sorted grid and much less on random or cycling times (every extrapolated time is masked,
copied and searched again). One pass per sample, compiled by numba, does the same arithmetic
in registers: the segment comes from a table of buckets over the curve's domain (a bucket
holds the segment its start lies in, and a few steps forward or back find the sample's, so a
sorted grid, each period of a cycled one and random times all cost the same), and falls back
to a binary search when those steps are not enough, so a sample never costs more than a
logarithm of the number of vertices whatever the spacing of the vertices.

The arithmetic is the numpy path's, operation for operation and in the same order (no fast
math, no fused multiply-add), so both give the same values; the tests compare them.

When: the loops are used only after ``warm_up()`` has compiled them (or loaded them from
numba's cache, ``cache=True``) in a long-running process, the server at start before its
first request, so no request pays compilation and a short command (the CLI) never pays
numba's import (about 0.3 s). Without numba installed ``warm_up`` does nothing; the server
skips it with ``ANIMSDL_KERNELS=numpy``. Either way the numpy path is used throughout.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..compiling import Compile, compiler, rebound
from ..model import FloatArray

__all__ = ["Kernels", "active", "bucket_table", "compiled", "evaluate_with", "warm_up"]

#: Buckets per segment of the table that starts each segment search.
_BUCKETS_PER_SEGMENT = 4
#: Steps walked from a sample's bucket before a binary search takes over.
_WALK = 4


def bucket_table(breaks: FloatArray) -> tuple[np.ndarray, float, float]:
    """For increasing ``breaks``: ``(table, origin, inverse width)`` with ``table[b]`` the
    segment (``searchsorted(breaks, x, "right") - 1``, clipped to ``[0, len - 1]``) of bucket
    ``b``'s start ``x = origin + b / inverse width``."""
    count = max(1, _BUCKETS_PER_SEGMENT * (len(breaks) - 1))
    origin, span = float(breaks[0]), float(breaks[-1] - breaks[0])
    inverse = count / span if span > 0 and math.isfinite(count / span) else 0.0
    starts = origin + np.arange(count) * (span / count)
    table = np.searchsorted(breaks, starts, side="right") - 1
    np.clip(table, 0, len(breaks) - 1, out=table)
    return table.astype(np.int64), origin, inverse


def _segment(breaks: Any, table: Any, origin: float, inverse: float, x: float) -> int:
    """``searchsorted(breaks, x, "right") - 1`` clipped to ``[0, len(breaks) - 1]``, for a
    number ``x`` (not NaN): the bucket's segment, up to ``_WALK`` steps from it, else a binary
    search."""
    n = len(breaks)
    f = (x - origin) * inverse
    b = 0
    if f >= len(table):
        b = len(table) - 1
    elif f > 0:
        b = int(f)
    j = int(table[b])
    steps = 0
    while j + 1 < n and breaks[j + 1] <= x:
        j += 1
        steps += 1
        if steps == _WALK:
            return _search(breaks, x)
    while j > 0 and breaks[j] > x:
        j -= 1
        steps += 1
        if steps == _WALK:
            return _search(breaks, x)
    return j


def _search(breaks: Any, x: float) -> int:
    """``_segment`` by bisection."""
    low, high = 0, len(breaks)
    while low < high:
        middle = (low + high) >> 1
        if breaks[middle] <= x:
            low = middle + 1
        else:
            high = middle
    return max(low - 1, 0)


def _floor_mod(a: float, b: float) -> tuple[float, float]:
    """numpy's ``divmod`` of floats (``npy_divmod``), for ``b > 0``: the same quotient and
    remainder to the last bit."""
    mod = np.fmod(a, b)
    div = (a - mod) / b
    if mod != 0.0:
        if (b < 0) != (mod < 0):
            mod += b
            div -= 1.0
    else:
        mod = math.copysign(0.0, b)
    if div != 0.0:
        floor = np.floor(div)
        if div - floor > 0.5:
            floor += 1.0
    else:
        floor = math.copysign(0.0, a / b)
    return floor, mod


def _hermite(
    times: Any,
    out: Any,
    breaks: Any,
    table: Any,
    origin: float,
    inverse: float,
    coefficients: Any,
    ends: Any,
    pre: int,
    post: int,
) -> None:
    """``CurveEvaluator.__call__`` for every time: ``coefficients`` rows ``(scale, a0, a1, a2,
    a3)`` per segment; ``ends`` ``(first, last, value_first, value_last, slope_first,
    slope_last)``; ``pre``/``post`` the kinds (0 constant, 1 linear, 2 cycle, 3 oscillate, 4
    identity)."""
    first, last = ends[0], ends[1]
    period = last - first
    n = len(breaks)
    j = 0
    for i in range(len(times)):
        t = times[i]
        if t != t:
            out[i] = t
            continue
        kind = -1
        before = t < first
        if before:
            kind = pre
        elif t > last:
            kind = post
        if kind >= 0:
            if (kind == 2 or kind == 3) and period > 0:
                if math.isinf(t):
                    out[i] = math.nan
                    continue
                cycles, phase = _floor_mod(t - first, period)
                t = first + phase
                if kind == 3:
                    odd = np.fmod(cycles, 2.0)
                    if odd < 0:
                        odd += 2.0
                    if odd == 1.0:
                        t = last - phase
            else:
                end = first if before else last
                value = ends[2] if before else ends[3]
                if kind == 1:
                    out[i] = value + (t - end) * (ends[4] if before else ends[5])
                elif kind == 4:
                    out[i] = value + (t - end)
                else:
                    out[i] = value
                continue
        # The previous sample's segment first: on a sorted run it nearly always holds.
        if not (breaks[j] <= t and (j + 1 == n or t < breaks[j + 1])):
            j = _segment(breaks, table, origin, inverse, t)
        u = t - breaks[j]
        u *= coefficients[j, 0]
        r = coefficients[j, 4] * u
        r += coefficients[j, 3]
        r *= u
        r += coefficients[j, 2]
        r *= u
        r += coefficients[j, 1]
        out[i] = r


def _path(
    percents: Any,
    out: Any,
    pre: int,
    post: int,
    lengths: Any,
    ends: Any,
    directions: Any,
    table: Any,
    table_breaks: Any,
    table_buckets: Any,
    table_origin: float,
    table_inverse: float,
    spans: Any,
    span_buckets: Any,
    span_origin: float,
    span_inverse: float,
    coefficients: Any,
) -> None:
    """``PathEvaluator.__call__`` through the inverse table and a power-form NURBS curve, for
    every percentage: ``out`` ``(N, 3)``; ``lengths`` ``(unit_length, length, unit)``;
    ``table`` rows ``(scale, b0, b1, b2, b3, u, next u)`` per piece of the inverse table, whose
    arc lengths are ``table_breaks``; ``spans`` rows ``(start, scale)`` per knot span with its
    ``coefficients`` ``(spans, degree + 1, 4)``; ``pre``/``post`` 0 constant, 1 linear, 2
    cycle, 3 oscillate."""
    unit_length, length, unit = lengths[0], lengths[1], lengths[2]
    pieces, n_spans = len(table_breaks), len(spans)
    degree = coefficients.shape[1] - 1
    j = 0
    k = 0
    for i in range(len(percents)):
        p = percents[i]
        mapped = p
        kind = -1
        end = 0
        if p < 0:
            kind = pre
        elif p > 100:
            kind = post
            end = 1
        if kind == 2 or kind == 3:
            if math.isinf(p):
                mapped = math.nan
            else:
                cycles, phase = _floor_mod(p, 100.0)
                mapped = phase
                if kind == 3:
                    odd = np.fmod(cycles, 2.0)
                    if odd < 0:
                        odd += 2.0
                    if odd == 1.0:
                        mapped = 100.0 - phase
        elif kind >= 0:
            mapped = 100.0 * end
        if kind == 1:
            beyond = (p - 100.0 * end) / 100.0 * length
            for axis in range(3):
                out[i, axis] = ends[end, axis] + beyond * directions[end, axis]
            continue
        if mapped != mapped:
            for axis in range(3):
                out[i, axis] = math.nan
            continue
        s = mapped / 100.0 * unit_length
        if not (table_breaks[j] <= s and (j + 2 == pieces or s < table_breaks[j + 1])):
            j = min(_segment(table_breaks, table_buckets, table_origin, table_inverse, s), pieces - 2)
        tau = (s - table_breaks[j]) * table[j, 0]
        u = table[j, 1] + tau * (table[j, 2] + tau * (table[j, 3] + tau * table[j, 4]))
        u = min(max(u, table[j, 5]), table[j, 6])
        if not (spans[k, 0] <= u and (k + 1 == n_spans or u < spans[k + 1, 0])):
            k = _segment(spans[:, 0], span_buckets, span_origin, span_inverse, u)
        t = (u - spans[k, 0]) * spans[k, 1]
        h0 = coefficients[k, degree, 0]
        h1 = coefficients[k, degree, 1]
        h2 = coefficients[k, degree, 2]
        h3 = coefficients[k, degree, 3]
        for order in range(degree - 1, -1, -1):
            h0 = h0 * t + coefficients[k, order, 0]
            h1 = h1 * t + coefficients[k, order, 1]
            h2 = h2 * t + coefficients[k, order, 2]
            h3 = h3 * t + coefficients[k, order, 3]
        out[i, 0] = h0 / h3 * unit
        out[i, 1] = h1 / h3 * unit
        out[i, 2] = h2 / h3 * unit


def _speed(
    parameters: Any,
    out: Any,
    spans: Any,
    span_buckets: Any,
    span_origin: float,
    span_inverse: float,
    coefficients: Any,
) -> None:
    """``Nurbs.unit_speed`` of a power-form curve (``spans`` and ``coefficients`` as in
    ``_path``) at every parameter: the same Horner pass with its derivative, the same tangent
    ``(dh - dw·point) / w`` and the squares summed left to right, as numpy sums three."""
    n_spans = len(spans)
    degree = coefficients.shape[1] - 1
    k = 0
    h = np.empty(4)
    dh = np.empty(4)
    for i in range(len(parameters)):
        u = parameters[i]
        if u != u:
            k = n_spans - 1
        elif not (spans[k, 0] <= u and (k + 1 == n_spans or u < spans[k + 1, 0])):
            k = _segment(spans[:, 0], span_buckets, span_origin, span_inverse, u)
        t = (u - spans[k, 0]) * spans[k, 1]
        for axis in range(4):
            value = coefficients[k, degree, axis]
            slope = 0.0
            for order in range(degree - 1, -1, -1):
                slope = slope * t + value
                value = value * t + coefficients[k, order, axis]
            h[axis] = value
            dh[axis] = slope * spans[k, 1]
        w = h[3]
        total = 0.0
        for axis in range(3):
            tangent = (dh[axis] - dh[3] * (h[axis] / w)) / w
            square = tangent * tangent
            total = square if axis == 0 else total + square
        out[i] = math.sqrt(total)


class Kernels:
    """The compiled loops (each one of the functions above, compiled by numba)."""

    __slots__ = ("hermite", "path", "speed")

    def __init__(self, compile: Compile) -> None:
        segment = compile(rebound(_segment, _search=compile(_search)))
        floor_mod = compile(_floor_mod)
        self.hermite: Callable[..., None] = compile(rebound(_hermite, _segment=segment, _floor_mod=floor_mod))
        self.path: Callable[..., None] = compile(rebound(_path, _segment=segment, _floor_mod=floor_mod))
        self.speed: Callable[..., None] = compile(rebound(_speed, _segment=segment))


_ACTIVE: Kernels | None = None


def active() -> Kernels | None:
    """The compiled loops once ``warm_up`` has made them, else None (the numpy path)."""
    return _ACTIVE


def warm_up() -> bool:
    """Make the compiled loops the ones in use (``compiled``); True when they now are, False
    without numba."""
    global _ACTIVE
    _ACTIVE = compiled()
    return _ACTIVE is not None


_COMPILED: list[Kernels] = []


def compiled() -> Kernels | None:
    """The loops compiled (or loaded from numba's cache) and each run once, made on the first
    call; None without numba. Does not put them in use (``warm_up`` does)."""
    if not _COMPILED:
        compile = compiler()
        if compile is None:
            return None
        kernels = Kernels(compile)
        _exercise(kernels)
        _COMPILED.append(kernels)
    return _COMPILED[0]


def _exercise(kernels: Kernels) -> None:
    """One call of each loop with the argument types used, so that none compiles later."""
    breaks = np.array([0.0, 1.0])
    table, origin, inverse = bucket_table(breaks)
    kernels.hermite(
        np.array([0.5]), np.empty(1), breaks, table, origin, inverse, np.zeros((2, 5)), np.zeros(6), 0, 0
    )
    spans = np.array([[0.0, 1.0]])
    kernels.path(
        np.array([50.0]),
        np.empty((1, 3)),
        0,
        0,
        np.ones(3),
        np.zeros((2, 3)),
        np.zeros((2, 3)),
        np.zeros((1, 7)),
        breaks,
        table,
        origin,
        inverse,
        spans,
        *bucket_table(spans[:, 0]),
        np.ones((1, 2, 4)),
    )
    kernels.speed(np.array([0.5]), np.empty(1), spans, *bucket_table(spans[:, 0]), np.ones((1, 2, 4)))


def evaluate_with(function: Callable[..., None], times: FloatArray, *args: Any) -> FloatArray:
    """``function(times, out, *args)`` into a new array, the times contiguous float64."""
    times = np.ascontiguousarray(times, dtype=np.float64)
    out = np.empty(times.shape)
    function(times.reshape(-1), out.reshape(-1), *args)
    return out
