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

A motion path's random percentages are bound by memory latency rather than arithmetic: its
inverse table (thousands of pieces, a few hundred kB) is read at random. So its loop
(``_path``, tables from ``path_tables``) takes one load to find a piece, with no walk and no
branch (its bucket holds the piece and at most one break past it), finds the knot span from
the piece's (a piece lies within one span but for its end), and works in blocks of
``_BLOCK`` samples, one short loop per stage (the pieces, the parameters, the points), so that
the loads of many samples are under way at once.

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

__all__ = ["Kernels", "active", "bucket_table", "compiled", "evaluate_with", "path_tables", "warm_up"]

#: Buckets per segment of the table that starts each segment search.
_BUCKETS_PER_SEGMENT = 4
#: Steps walked from a sample's bucket before a binary search takes over.
_WALK = 4
#: Samples of a motion path taken a stage at a time (``_path``): enough loads in flight to
#: hide the table's latency, few enough that the block's own arrays stay in the first cache.
_BLOCK = 1024
#: A bucket of a path's pieces without a piece of its own: its samples are bisected.
_CROWDED = -1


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


def path_tables(
    breaks: FloatArray, rows: FloatArray, starts: FloatArray, scale: FloatArray, coefficients: FloatArray
) -> tuple[object, ...]:
    """The arguments of ``_path`` after ``ends``/``directions``, from the inverse table
    (``breaks`` its pieces' arc lengths, ``rows`` per piece ``(1 / ΔS, b0, b1, b2, b3, u at its
    start, u at its end)``, as ``_Table.rows`` gives them) and the power form (``starts``,
    ``scale``, ``coefficients``, as ``Nurbs.power_form``).

    Per piece, in the order the loop reads them, one 64-byte row ``(S at its start, 1 / ΔS, b0,
    b1, b2, b3, u at its start, u at its end)`` and the knot span of its start; the buckets of
    the pieces (``_piece_buckets``); per span ``(start, 1 / width)``; the coefficients.
    """
    piece_rows = np.ascontiguousarray(np.column_stack((breaks[:-1], rows)))
    spans = np.ascontiguousarray(np.column_stack((starts, scale)))
    piece_spans = np.searchsorted(starts, rows[:, 5], side="right") - 1
    np.clip(piece_spans, 0, len(starts) - 1, out=piece_spans)
    return (
        piece_rows,
        np.ascontiguousarray(breaks, dtype=np.float64),
        *_piece_buckets(breaks),
        spans,
        piece_spans.astype(np.int32),
        np.ascontiguousarray(coefficients),
    )


def _piece_buckets(breaks: FloatArray) -> tuple[np.ndarray, float, float]:
    """``(buckets, origin, inverse width)`` over the pieces between non-decreasing ``breaks``.

    A number ``x``'s bucket is ``b = int((x - origin) * inverse)``, clamped to the table, as
    ``_segment`` computes it. ``buckets[b]`` is the piece ``j`` of everything in bucket ``b``
    before the one break the bucket may hold past it, so that the piece of ``x`` is ``j + (x >=
    breaks[j + 1])`` (and never past the last piece), one load and no branch; a bucket holding
    more breaks than one is ``_CROWDED`` (its samples are bisected: with four buckets per piece,
    a few in a thousand on a path's table).

    Which numbers fall in a bucket is known to rounding: ``x`` in bucket ``b`` lies between
    ``origin + b / inverse`` and ``origin + (b + 1) / inverse`` within a few ulps, so each bucket
    is widened by ``1e-12`` of their magnitude (far more than those ulps) before its breaks are
    counted; widening can only make a bucket crowded, never give a sample a wrong piece.
    """
    interior = breaks[1:-1]
    count = max(1, _BUCKETS_PER_SEGMENT * (len(breaks) - 1))
    origin, span = float(breaks[0]), float(breaks[-1] - breaks[0])
    inverse = count / span if span > 0 and math.isfinite(count / span) else 0.0
    low, high = np.full(count, -np.inf), np.full(count, np.inf)
    if inverse > 0:
        edges = np.arange(count + 1) / inverse
        slack = 1e-12 * (abs(origin) + edges[1:])
        low[1:] = origin + edges[1:-1] - slack[:-1]
        high[:-1] = origin + edges[1:-1] + slack[:-1]
    first = np.searchsorted(interior, low, side="right")
    crowded = np.searchsorted(interior, high, side="right") - first > 1
    return np.where(crowded, _CROWDED, first).astype(np.int32), origin, inverse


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
    rows: Any,
    breaks: Any,
    buckets: Any,
    origin: float,
    inverse: float,
    spans: Any,
    piece_spans: Any,
    coefficients: Any,
) -> None:
    """``PathEvaluator.__call__`` through the inverse table and a power-form NURBS curve, for
    every percentage: ``out`` ``(N, 3)``; ``lengths`` ``(unit_length, length, unit)``; the rest
    as ``path_tables`` makes them; ``pre``/``post`` 0 constant, 1 linear, 2 cycle, 3 oscillate.

    A block at a time: each sample's arc length and piece (or its point, beyond the ends when
    LINEAR, or NaN), then the parameters of the block, then its points. The piece is numpy's
    ``searchsorted`` on ``breaks`` (clipped), the span numpy's on the spans' starts of the
    parameter: from the piece's span, a step when the parameter is at the piece's end and that
    is the next span's start (a walk and then a bisection should a piece ever hold more)."""
    unit_length, length, unit = lengths[0], lengths[1], lengths[2]
    last_piece, n_spans, count = len(rows) - 1, len(spans), len(buckets)
    degree = coefficients.shape[1] - 1
    arcs = np.empty(_BLOCK)
    pieces = np.empty(_BLOCK, dtype=np.int64)
    parameters = np.empty(_BLOCK)
    for block in range(0, len(percents), _BLOCK):
        size = min(_BLOCK, len(percents) - block)
        for q in range(size):
            i = block + q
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
            pieces[q] = -1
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
            f = (s - origin) * inverse
            b = 0
            if f >= count:
                b = count - 1
            elif f > 0:
                b = int(f)
            j = buckets[b]
            if j == _CROWDED:
                j = min(_search(breaks, s), last_piece)
            else:
                j = min(j + (s >= breaks[j + 1]), last_piece)
            arcs[q] = s
            pieces[q] = j
        for q in range(size):
            j = pieces[q]
            if j < 0:
                continue
            tau = (arcs[q] - rows[j, 0]) * rows[j, 1]
            u = rows[j, 2] + tau * (rows[j, 3] + tau * (rows[j, 4] + tau * rows[j, 5]))
            parameters[q] = min(max(u, rows[j, 6]), rows[j, 7])
        for q in range(size):
            j = pieces[q]
            if j < 0:
                continue
            u = parameters[q]
            k = piece_spans[j]
            steps = 0
            while k + 1 < n_spans and spans[k + 1, 0] <= u:
                k += 1
                steps += 1
                if steps == _WALK:
                    k = _search(spans[:, 0], u)
                    break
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
            i = block + q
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
    ``path_tables``) at every parameter: the same Horner pass with its derivative, the same tangent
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
        search = compile(_search)
        segment = compile(rebound(_segment, _search=search))
        floor_mod = compile(_floor_mod)
        self.hermite: Callable[..., None] = compile(rebound(_hermite, _segment=segment, _floor_mod=floor_mod))
        self.path: Callable[..., None] = compile(rebound(_path, _search=search, _floor_mod=floor_mod))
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
        *path_tables(breaks, np.zeros((1, 7)), spans[:, 0], spans[:, 1], np.ones((1, 2, 4))),
    )
    kernels.speed(np.array([0.5]), np.empty(1), spans, *bucket_table(spans[:, 0]), np.ones((1, 2, 4)))


def evaluate_with(function: Callable[..., None], times: FloatArray, *args: Any) -> FloatArray:
    """``function(times, out, *args)`` into a new array, the times contiguous float64."""
    times = np.ascontiguousarray(times, dtype=np.float64)
    out = np.empty(times.shape)
    function(times.reshape(-1), out.reshape(-1), *args)
    return out
