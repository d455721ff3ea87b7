"""One scalar channel as piecewise cubic Hermite segments that a target can hold exactly.

A ``Track`` is a function of time (in frames) made of keys: at each key time a value, the value
approached from the left (``left``: different where the function jumps, as a stepped vertex's
next vertex or a CYCLE seam has it), and the slopes on each side. Between two keys the function
is the cubic Hermite segment from ``(value, out_slope)`` of the first to ``(left, in_slope)`` of
the second, which is the reference's segment form (§3.3) with the slopes in value per frame.
Before the first key and after the last the track holds the end value (slopes 0 there).

* ``of_curve`` carries a sound parameter curve over a range exactly: its own segments (a stepped
  one as a constant segment ending in a jump), and outside its vertices what its extrapolation
  makes: LINEAR and IDENTITY as one straight segment, CYCLE and OSCILLATE as copies of the
  segments (reversed ones, with slopes negated, for the odd cycles of OSCILLATE).
  A fitted curve (``baking.fit``) goes through it the same way: within the fit's tolerance.
* ``split`` gives the track's value, left value and slopes at any times: a segment split at a
  time is two cubic segments that are the same cubic, so splitting the X, Y and Z tracks of one
  transform at common times (``split_all``; the union of their key times: ``merge``) is exact.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..evaluate.hermite import CurveEvaluator
from ..model import Extrapolation, FloatArray, ParameterCurve, Tangent

__all__ = [
    "MAX_KEYS",
    "SEAM",
    "Keys",
    "TooManyKeys",
    "Track",
    "constant",
    "fitted_instants",
    "merge",
    "of_curve",
    "split_all",
]

#: Frames a key holds the curve's value where the curve has it at one instant (``_held_instants``).
SEAM = 1e-3
#: Keys at most in one track (a CYCLE of a short period over a long range unrolls into many).
MAX_KEYS = 1_000_000
_STEP = int(Tangent.STEP)


class TooManyKeys(ValueError):
    """Unrolling the curve's extrapolation over the range takes more than ``MAX_KEYS`` keys."""


@dataclass(frozen=True, slots=True)
class Track:
    """Keys of one scalar function of time (see the module); every array has one row per key."""

    times: FloatArray
    values: FloatArray
    left: FloatArray
    in_slopes: FloatArray
    out_slopes: FloatArray
    #: Instants the track holds a moment longer (``_held_instants``: a cycle's seam, a jump in a
    #: backward cycle of OSCILLATE): it differs from the curve for ``SEAM`` frames after each.
    seams: int = 0

    def __len__(self) -> int:
        return len(self.times)

    def held(self) -> bool:
        """Whether every segment is constant (the track is a staircase: glTF's ``STEP``)."""
        flat = (self.in_slopes == 0) & (self.out_slopes == 0)
        return bool(np.all(flat) and np.all(self.left[1:] == self.values[:-1]))

    def split(self, times: FloatArray) -> Keys:
        """Value, left value and slopes at ``times`` (sorted): at a key time its own, inside a
        segment the segment's value and derivative, outside the keys the end values."""
        t = self.times
        index = np.searchsorted(t, times, side="right") - 1
        at_key = (index >= 0) & (t[np.clip(index, 0, None)] == times)
        inside = (index >= 0) & (index < len(t) - 1) & ~at_key
        values = np.where(index < 0, self.values[0], self.values[np.clip(index, 0, None)])
        values = np.where(index >= len(t) - 1, self.values[-1], values)
        left = values.copy()
        zero = np.zeros(len(times))
        in_slopes, out_slopes = zero.copy(), zero.copy()
        k = index[at_key]
        left[at_key] = self.left[k]
        in_slopes[at_key] = self.in_slopes[k]
        out_slopes[at_key] = self.out_slopes[k]
        if inside.any():
            i = index[inside]
            value, slope = self.segment_at(i, times[inside])
            values[inside] = value
            left[inside] = value
            in_slopes[inside] = slope
            out_slopes[inside] = slope
        return Keys(np.asarray(times, dtype=np.float64), values, left, in_slopes, out_slopes)

    def segment_at(self, index: np.ndarray, times: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Value and derivative of segment ``index`` (from key ``index`` to the next) at ``times``."""
        t0, t1 = self.times[index], self.times[index + 1]
        d = t1 - t0
        u = (times - t0) / d
        v0, v1 = self.values[index], self.left[index + 1]
        m0, m1 = self.out_slopes[index] * d, self.in_slopes[index + 1] * d
        h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
        g00, g10, g01, g11 = 6 * u**2 - 6 * u, 3 * u**2 - 4 * u + 1, -6 * u**2 + 6 * u, 3 * u**2 - 2 * u
        value = h00 * v0 + h10 * m0 + h01 * v1 + h11 * m1
        slope = (g00 * v0 + g10 * m0 + g01 * v1 + g11 * m1) / d
        return value, slope

    def __call__(self, times: FloatArray) -> FloatArray:
        """The function's values at ``times`` (any order): the right value at a key time."""
        times = np.asarray(times, dtype=np.float64)
        t = self.times
        index = np.searchsorted(t, times, side="right") - 1
        result = np.where(index < 0, self.values[0], self.values[np.clip(index, 0, len(t) - 1)])
        inside = (index >= 0) & (index < len(t) - 1)
        inside &= times != t[np.clip(index, 0, len(t) - 1)]
        if inside.any():
            result[inside] = self.segment_at(index[inside], times[inside])[0]
        return result


@dataclass(frozen=True, slots=True)
class Keys:
    """Tracks split at common times: one row per time (or, from ``merge``, per time and column)."""

    times: FloatArray
    values: FloatArray
    left: FloatArray
    in_slopes: FloatArray
    out_slopes: FloatArray


def constant(value: float) -> Track:
    """A track that holds one value (a scalar action, or a channel nothing animates)."""
    one = np.array([0.0])
    v = np.array([value])
    return Track(one, v, v.copy(), np.zeros(1), np.zeros(1))


def of_curve(curve: ParameterCurve, start: float, end: float) -> Track:
    """A sound parameter curve, exact over ``[start, end]`` (and beyond, as far as it goes)."""
    keep = curve.standing()
    t = np.ascontiguousarray(curve.times[keep], dtype=np.float64)
    v = np.ascontiguousarray(curve.values[keep], dtype=np.float64)
    in_all, out_all = curve.tangent_slopes()
    m_in = in_all[keep].astype(np.float64)
    m_out = out_all[keep].astype(np.float64)
    stepped = curve.out_types[keep][:-1] == _STEP
    left = v.copy()
    # A stepped segment holds its first value to the next vertex, where the function jumps.
    left[1:] = np.where(stepped, v[:-1], v[1:])
    m_out[:-1] = np.where(stepped, 0.0, m_out[:-1])
    m_in[1:] = np.where(stepped, 0.0, m_in[1:])
    raw = Track(t, v, left, m_in, m_out)
    # Held before the first vertex and after the last unless an extension continues it there.
    base = _with_slope(_with_slope(raw, 0, in_slope=0.0), len(raw) - 1, out_slope=0.0)
    before = (
        _extension(raw, curve.pre, start, before=True) if start < t[0] and _moves(curve.pre, len(t)) else []
    )
    after = (
        _extension(raw, curve.post, end, before=False) if end > t[-1] and _moves(curve.post, len(t)) else []
    )
    if not (before or after):
        return base
    joined = _joined([*before, base, *after])
    return _held_instants(joined, CurveEvaluator(curve)(joined.times), start, end)


def _held_instants(track: Track, wanted: FloatArray, start: float, end: float) -> Track:
    """The track with the curve's own value at every key of ``[start, end]`` where that is
    neither side's.

    Unrolled cycles meet the reference's floored modulo at their seams: at the last vertex time
    of a CYCLE or OSCILLATE curve the reference takes the last value, and only after it the next
    cycle's; a jump of the curve seen backwards in an OSCILLATE copy keeps the curve's value at
    its instant, a value neither side of it has. A key holds its own value from its time on, so
    such a key takes the curve's value and holds it ``SEAM`` frames (at most half the segment),
    then the segment goes on as it was; ``seams`` counts them.
    """
    scale = max(1.0, float(np.max(np.abs(wanted))))
    inside = (track.times >= start) & (track.times <= end)
    index = np.flatnonzero(inside & (np.abs(wanted - track.values) > 1e-9 * scale))
    if not len(index):
        return track
    values = track.values.copy()
    values[index] = wanted[index]
    inner = index[index < len(track) - 1]
    delay = np.minimum(SEAM, (track.times[inner + 1] - track.times[inner]) / 2)
    later = track.split(track.times[inner] + delay)
    out_slopes = track.out_slopes.copy()
    out_slopes[inner] = 0.0
    merged = [
        (track.times, values, track.left, track.in_slopes, out_slopes),
        (later.times, later.values, wanted[inner], np.zeros(len(inner)), later.out_slopes),
    ]
    order = np.argsort(np.concatenate([m[0] for m in merged]), kind="stable")
    times, values, left, m_in, m_out = (np.concatenate([m[k] for m in merged])[order] for k in range(5))
    return Track(times, values, left, m_in, m_out, seams=len(index))


def fitted_instants(
    track: Track, channel: Callable[[FloatArray], FloatArray], grid: FloatArray, limit: float
) -> Track:
    """A fitted staircase with the instants it cannot see held ``SEAM`` frames, as
    ``_held_instants`` holds a curve's: the fit sees a channel only on ``grid``, so a value the
    channel has at one time of it alone (a cycle's last vertex under a warp) becomes a stair to
    the next key. Where a stair covers no other time of the grid and the channel just after its
    key (``SEAM`` frames, at most half the stair) is already the next key's value (within
    ``limit``), the key holds its value that long and the next value follows; ``seams`` counts
    them."""
    if len(track) < 2 or not track.held():
        return track
    times, values = track.times, track.values
    delay = np.minimum(SEAM, np.diff(times) / 2)
    after = channel(times[:-1] + delay)
    covered = np.searchsorted(grid, times[1:], side="left") - np.searchsorted(grid, times[:-1], side="right")
    index = np.flatnonzero(
        (covered == 0) & (np.abs(after - values[:-1]) > limit) & (np.abs(after - values[1:]) <= limit)
    )
    if not len(index):
        return track
    merged = np.concatenate((times, times[index] + delay[index]))
    order = np.argsort(merged, kind="stable")
    new_times = merged[order]
    new_values = np.concatenate((values, values[index + 1]))[order]
    left = np.concatenate((track.left[:1], new_values[:-1]))
    zero = np.zeros(len(new_times))
    return Track(new_times, new_values, left, zero, zero.copy(), seams=track.seams + len(index))


def _moves(kind: Extrapolation, count: int) -> bool:
    """Whether the extrapolation changes the value beyond the end vertex (CONSTANT does not, nor
    do CYCLE and OSCILLATE of a single vertex)."""
    if kind is Extrapolation.CONSTANT:
        return False
    return count > 1 or kind in (Extrapolation.LINEAR, Extrapolation.IDENTITY)


def _with_slope(
    track: Track, index: int, *, in_slope: float | None = None, out_slope: float | None = None
) -> Track:
    m_in, m_out = track.in_slopes.copy(), track.out_slopes.copy()
    if in_slope is not None:
        m_in[index] = in_slope
    if out_slope is not None:
        m_out[index] = out_slope
    return Track(track.times, track.values, track.left, m_in, m_out)


def _extension(track: Track, kind: Extrapolation, to: float, *, before: bool) -> list[Track]:
    """The pieces that continue the track to ``to`` as the extrapolation ``kind`` does, in time
    order; each meets the next at a key time (``_joined``)."""
    t, v = track.times, track.values
    period = float(t[-1] - t[0])
    if kind in (Extrapolation.CYCLE, Extrapolation.OSCILLATE) and period > 0:
        return _copies(track, kind, to, before=before)
    end = 0 if before else len(t) - 1
    if kind is Extrapolation.LINEAR:
        slope = float(track.in_slopes[0] if before else track.out_slopes[-1])
    elif kind is Extrapolation.IDENTITY:
        slope = 1.0
    else:
        slope = 0.0
    value = float(v[end] + (to - t[end]) * slope)
    ends = (value, float(v[end])) if before else (float(v[end]), value)
    times = np.array([to, t[end]] if before else [t[end], to], dtype=np.float64)
    values = np.array(ends)
    slopes = np.full(2, slope)
    return [Track(times, values, values.copy(), slopes, slopes.copy())]


def _copies(track: Track, kind: Extrapolation, to: float, *, before: bool) -> list[Track]:
    """CYCLE or OSCILLATE as copies of the curve's segments out to ``to``, in time order.

    Copy ``k`` (``k = 1`` next to the curve) is the curve shifted by ``k`` periods; for OSCILLATE
    an odd copy runs backwards: its keys are the curve's in reverse order, mirrored in time, with
    the slopes negated and each key's sides swapped. A seam where the copies meet with different
    values is a jump (CYCLE: the last value, then the first; the reference's floored modulo).
    """
    t0, t1 = float(track.times[0]), float(track.times[-1])
    period = t1 - t0
    # After the curve, a range ending on a cycle boundary takes the next cycle's first value
    # there (the floored modulo): one more copy holds it.
    count = int(np.ceil((t0 - to) / period) if before else np.floor((to - t1) / period) + 1)
    if count * len(track) > MAX_KEYS:
        raise TooManyKeys(f"{count} repetitions of {len(track)} keys are more than {MAX_KEYS} keys")
    pieces = []
    for k in range(1, count + 1):
        shift = -k * period if before else k * period
        if kind is Extrapolation.OSCILLATE and k % 2 == 1:
            # Mirrored: time t0 + s maps to t1 - s (then shifted), values read backwards.
            times = (t0 + t1) - track.times[::-1] + shift
            piece = Track(
                times,
                track.left[::-1].copy(),
                track.values[::-1].copy(),
                -track.out_slopes[::-1],
                -track.in_slopes[::-1],
            )
        else:
            piece = Track(track.times + shift, track.values, track.left, track.in_slopes, track.out_slopes)
        pieces.append(piece)
    return pieces[::-1] if before else pieces


def _joined(pieces: Sequence[Track]) -> Track:
    """Consecutive tracks whose ends meet in time, as one: at a seam the earlier piece's last key
    gives the left side (left value, in-slope) and the later piece's first key the right side."""
    columns: list[list[FloatArray]] = [[], [], [], [], []]
    for i, piece in enumerate(pieces):
        arrays = [piece.times, piece.values, piece.left.copy(), piece.in_slopes.copy(), piece.out_slopes]
        if i > 0:
            # The seam's left side as joined so far (a one-key piece got its own from before).
            arrays[2][0] = columns[2][-1][-1]
            arrays[3][0] = columns[3][-1][-1]
            for column in columns:
                column[-1] = column[-1][:-1]
        for column, array in zip(columns, arrays, strict=True):
            column.append(array)
    times, values, left, m_in, m_out = (np.concatenate(column) for column in columns)
    return Track(times, values, left, m_in, m_out)


def merge(tracks: Sequence[Track]) -> Keys:
    """The tracks split at the union of their key times (``split_all``)."""
    times = tracks[0].times
    for track in tracks[1:]:
        times = np.union1d(times, track.times)
    return split_all(tracks, times)


def split_all(tracks: Sequence[Track], times: FloatArray) -> Keys:
    """The tracks split at ``times`` (sorted): rows are times, columns the tracks."""
    parts = [track.split(times) for track in tracks]
    return Keys(
        times,
        np.column_stack([p.values for p in parts]),
        np.column_stack([p.left for p in parts]),
        np.column_stack([p.in_slopes for p in parts]),
        np.column_stack([p.out_slopes for p in parts]),
    )
