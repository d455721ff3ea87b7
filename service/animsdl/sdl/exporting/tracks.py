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

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..model import Extrapolation, FloatArray, ParameterCurve, Tangent

__all__ = ["MAX_KEYS", "SEAM", "Keys", "TooManyKeys", "Track", "constant", "merge", "of_curve", "split_all"]

#: Frames the last value of a cycling curve is held past its last vertex (``_held_seam``).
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
    #: Instants the track does not hold (the first seam of a CYCLE or OSCILLATE, ``_held_seam``;
    #: a jump in a backward cycle of OSCILLATE, ``_held_after``): it differs from the curve for
    #: ``SEAM`` frames after each.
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
    seams = 0
    if after and curve.post in (Extrapolation.CYCLE, Extrapolation.OSCILLATE) and after[0].values[0] != v[-1]:
        after = [*_held_seam(after[0], float(v[-1])), *after[1:]]
        seams = 1
    if not (before or after):
        return base
    seams += sum(piece.seams for piece in (*before, *after))
    return replace(_joined([*before, base, *after]), seams=seams)


def _held_after(track: Track, jumps: np.ndarray) -> Track:
    """The track with its value at each key of ``jumps`` set to the value it approaches from the
    left, held ``SEAM`` frames (at most half the segment) before it jumps to the track's own."""
    index = np.flatnonzero(jumps)
    delay = np.minimum(SEAM, (track.times[index + 1] - track.times[index]) / 2)
    later = track.split(track.times[index] + delay)
    values = track.values.copy()
    values[index] = track.left[index]
    out_slopes = track.out_slopes.copy()
    out_slopes[index] = 0.0
    # The new keys: held at the left value up to the jump, then the segment as it was.
    merged = [
        (track.times, values, track.left, track.in_slopes, out_slopes),
        (later.times, later.values, track.left[index], np.zeros(len(index)), later.out_slopes),
    ]
    times = np.concatenate([m[0] for m in merged])
    order = np.argsort(times, kind="stable")
    times, values, left, m_in, m_out = (np.concatenate([m[k] for m in merged])[order] for k in range(5))
    return Track(times, values, left, m_in, m_out, seams=track.seams + len(index))


def _held_seam(first: Track, last_value: float) -> list[Track]:
    """The first copy after the curve, starting ``SEAM`` frames late, and a constant piece of the
    curve's last value before it.

    At the last vertex time itself the reference takes the last value (the time is in range),
    and only after it the next cycle's value (the floored modulo). A target's key holds its own
    value from its time on, so no key holds one value at an instant and another right after it:
    the last value is held a moment longer, and the channel differs from the reference there.
    """
    t1 = float(first.times[0])
    delay = min(SEAM, float(first.times[1] - t1) / 2)
    later = first.split(np.array([t1 + delay]))
    hold = Track(
        np.array([t1, t1 + delay]),
        np.full(2, last_value),
        np.full(2, last_value),
        np.zeros(2),
        np.zeros(2),
    )
    moved = Track(
        np.concatenate((later.times, first.times[1:])),
        np.concatenate((later.values, first.values[1:])),
        np.concatenate((later.left, first.left[1:])),
        np.concatenate((later.in_slopes, first.in_slopes[1:])),
        np.concatenate((later.out_slopes, first.out_slopes[1:])),
    )
    return [hold, moved]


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
            # A jump of the curve, mirrored, holds the curve's value at its instant and jumps
            # right after: a key holds its value from its time on, so it is held a moment.
            inner = np.zeros(len(piece), dtype=bool)
            inner[1:-1] = piece.left[1:-1] != piece.values[1:-1]
            if inner.any():
                piece = _held_after(piece, inner)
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
