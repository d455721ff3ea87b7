"""Time ranges and time-warp monotonicity, shared by the checks and the sampler."""

from __future__ import annotations

import math
from typing import NamedTuple, TypeAlias

import numpy as np

from ..model import Document, Extrapolation, ParameterCurve, Tangent
from ..slopes import slope

__all__ = ["backwards_interval", "default_range", "used_parameter_curves"]

_STEP = int(Tangent.STEP)
#: The range used when no channel uses any parameter curve (language reference, Samples).
FALLBACK_RANGE = (0.0, 100.0)


def used_parameter_curves(doc: Document) -> list[ParameterCurve]:
    """Parameter curves some channel uses (as base or warp), in the order channels first use them.

    Looked up by name: a file sees every declaration of the files it includes, and going through
    all of them for each file of a long ``#include`` chain would cost the square of its length.
    """
    names: dict[str, None] = {}
    for channel in [c for h in doc.ik for c in h.channels] + [c for n in doc.bodies() for c in n.channels]:
        names.update(dict.fromkeys(ref.name for ref in channel.action.chain()))
    found = (doc.find(name) for name in names)
    return [d for d in found if isinstance(d, ParameterCurve)]


def default_range(doc: Document, used: list[ParameterCurve] | None = None) -> tuple[float, float]:
    """Earliest to latest vertex time of every parameter curve a channel uses; when no channel
    uses one (a library of actions), of every parameter curve the file declares; else 0 to 100.

    ``used``: ``used_parameter_curves(doc)``, when the caller already has it (the checks gather
    it in their walk of the hierarchy)."""
    curves = (used_parameter_curves(doc) if used is None else used) or [
        d for d in doc.declarations.values() if isinstance(d, ParameterCurve)
    ]
    firsts: list[float] = []
    lasts: list[float] = []
    for curve in curves:
        times = curve.times
        if not len(times):
            continue
        first, last = times.item(0), times.item(-1)
        if not (math.isfinite(first) and math.isfinite(last) and first <= last):
            # Broken or unordered vertices: look at every time, not just the ends.
            finite = times[np.isfinite(times)]
            if not len(finite):
                continue
            first, last = float(finite.min()), float(finite.max())
        firsts.append(first)
        lasts.append(last)
    if not firsts:
        return FALLBACK_RANGE
    return min(firsts), max(lasts)


#: Up to this many vertices, a curve's monotonicity is judged on Python floats (the same IEEE
#: operations, the same result: numpy's cost per call is most of the time there).
SMALL_VERTICES = 64


def backwards_interval(curve: ParameterCurve, low: float, high: float) -> tuple[float, float] | None:
    """The first interval of ``[low, high]`` where the curve decreases, if any (SDL413).

    Within the vertices each Hermite segment's derivative is a quadratic in the segment
    parameter, so its minimum is found exactly; a stepped segment decreases where its next
    vertex is lower. Outside, LINEAR extrapolation decreases with a negative end slope and
    OSCILLATE runs every other cycle backwards.
    """
    small = len(curve.times) <= SMALL_VERTICES
    ends = _plain_segments(curve, low, high) if small else _array_segments(curve, low, high)
    if not isinstance(ends, _Ends):
        return ends
    first, last, varies, m_first, m_last = ends.first, ends.last, ends.varies, ends.m_first, ends.m_last
    if low < first:
        if curve.pre is Extrapolation.LINEAR and m_first < 0:
            return low, first
        if curve.pre is Extrapolation.OSCILLATE and varies:
            return max(low, 2 * first - last), first
    if high > last:
        if curve.post is Extrapolation.LINEAR and m_last < 0:
            return last, high
        if curve.post is Extrapolation.OSCILLATE and varies:
            return last, min(high, 2 * last - first)
    return None


class _Ends(NamedTuple):
    """What the extrapolations are judged on: the first and last standing times, whether the
    values vary, the first in-slope and the last out-slope (a named tuple: made for every warp
    judged, three times quicker than a frozen dataclass)."""

    first: float
    last: float
    varies: bool
    m_first: float
    m_last: float


#: What the vertices say of a curve: None (no standing vertex, or one not finite), the first
#: segment of ``[low, high]`` that decreases, or the ends for the extrapolations.
_Segments: TypeAlias = tuple[float, float] | _Ends | None


def _array_segments(curve: ParameterCurve, low: float, high: float) -> _Segments:
    keep = curve.standing()
    t, v = curve.times[keep], curve.values[keep]
    if len(t) == 0 or not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        return None
    in_slopes, out_slopes = curve.tangent_slopes()
    m_in, m_out = in_slopes[keep], out_slopes[keep]
    scale = max(1.0, float(np.max(np.abs(v))))
    if len(t) >= 2:
        # Slopes and values may be any finite double: products near the largest overflow to
        # infinity (and their differences to NaN), which compare as they should.
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            d = np.diff(t)
            va, vb, ma, mb = v[:-1], v[1:], m_out[:-1] * d, m_in[1:] * d
            a = 6 * va + 3 * ma - 6 * vb + 3 * mb
            b = -6 * va - 4 * ma + 6 * vb - 2 * mb
            c = ma
            lowest = np.minimum(c, a + b + c)
            u = np.where(a > 0, -b / (2 * a), -1.0)
            inside = (u > 0) & (u < 1)
            lowest = np.where(inside, np.minimum(lowest, c - b * b / (4 * np.where(a > 0, a, 1.0))), lowest)
        stepped = curve.out_types[keep][:-1] == Tangent.STEP
        decreasing = np.where(stepped, vb < va - 1e-12 * scale, lowest < -1e-9 * scale)
        decreasing &= (t[1:] > low) & (t[:-1] < high)
        found = np.flatnonzero(decreasing)
        if len(found):
            i = int(found[0])
            return float(t[i]), float(t[i + 1])
    # max > min, not ptp > 0: the range of values near the largest doubles overflows.
    varies = len(t) >= 2 and bool(np.max(v) > np.min(v))
    return _Ends(float(t[0]), float(t[-1]), varies, float(m_in[0]), float(m_out[-1]))


def _plain_segments(curve: ParameterCurve, low: float, high: float) -> _Segments:
    """``_array_segments`` on Python floats, step for step (NaN propagated as numpy's
    ``minimum`` does)."""
    rows = curve.numbers.tolist()  # time, value, in x and y, out x and y: a call, not a column each
    last = len(rows) - 1
    keep = [i for i in range(len(rows)) if i == last or rows[i][0] != rows[i + 1][0]]
    kept = [rows[i] for i in keep]
    t, v = [row[0] for row in kept], [row[1] for row in kept]
    if not t or not (all(map(math.isfinite, t)) and all(map(math.isfinite, v))):
        return None
    types = curve.out_types.tolist()
    m_in, m_out = [slope(row[2], row[3]) for row in kept], [slope(row[4], row[5]) for row in kept]
    scale = max(1.0, max(map(abs, v)))
    for i in range(len(t) - 1):
        d = t[i + 1] - t[i]
        va, vb, ma, mb = v[i], v[i + 1], m_out[i] * d, m_in[i + 1] * d
        a = 6 * va + 3 * ma - 6 * vb + 3 * mb
        b = -6 * va - 4 * ma + 6 * vb - 2 * mb
        c = ma
        lowest = _minimum(c, a + b + c)
        u = -b / (2 * a) if a > 0 else -1.0
        if 0 < u < 1:
            lowest = _minimum(lowest, c - b * b / (4 * a))
        decreasing = vb < va - 1e-12 * scale if types[keep[i]] == _STEP else lowest < -1e-9 * scale
        if decreasing and t[i + 1] > low and t[i] < high:
            return t[i], t[i + 1]
    return _Ends(t[0], t[-1], len(t) >= 2 and max(v) > min(v), m_in[0], m_out[-1])


def _minimum(a: float, b: float) -> float:
    """``np.minimum`` of two floats: NaN if either is."""
    if math.isnan(a) or math.isnan(b):
        return math.nan
    return min(a, b)
