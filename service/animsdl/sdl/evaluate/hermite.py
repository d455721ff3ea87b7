"""Parameter curves evaluated at many times at once (language reference §3.3).

A curve is compiled once into per-segment cubic coefficients in the segment parameter
``u = (t - tA) / d`` (Hermite in value, linear in time)::

    v(u) = a0 + u·(a1 + u·(a2 + u·a3)),   a0 = vA, a1 = d·mA, a2 = 3Δ - 2d·mA - d·mB,
                                          a3 = d·mA + d·mB - 2Δ,   Δ = vB - vA

which is the reference's Hermite form rearranged. A TAN_STEP out-tangent makes its segment
constant; the last vertex is a segment of its own (``a0 = vl``, nothing else) so that a time
equal to the last vertex time gets exactly its value. Evaluating N times is then a search (or,
for sorted times, a merge of the vertex times into them) and a few array operations.
"""

from __future__ import annotations

import numpy as np

from ..model import Extrapolation, FloatArray, ParameterCurve, Tangent
from . import kernels

__all__ = ["CurveEvaluator"]

_STEP = int(Tangent.STEP)


class CurveEvaluator:
    """A sound parameter curve ready for evaluation; ``curve(times)`` gives its values."""

    __slots__ = (
        "_a0",
        "_a1",
        "_a2",
        "_a3",
        "_compiled",
        "_scale",
        "_times",
        "first",
        "last",
        "period",
        "post",
        "pre",
        "slope_first",
        "slope_last",
        "value_first",
        "value_last",
    )

    def __init__(self, curve: ParameterCurve) -> None:
        # Decreasing times never get here; of equal ones the later stands (SDL321).
        keep = curve.standing()
        t = np.ascontiguousarray(curve.times[keep])
        v = np.ascontiguousarray(curve.values[keep])
        in_slopes, out_slopes = curve.tangent_slopes()
        m_in, m_out = in_slopes[keep], out_slopes[keep]
        stepped = curve.out_types[keep][:-1] == _STEP
        d = np.diff(t)
        delta = np.diff(v)
        out_d, in_d = m_out[:-1] * d, m_in[1:] * d
        a1 = np.where(stepped, 0.0, out_d)
        a2 = np.where(stepped, 0.0, 3 * delta - 2 * out_d - in_d)
        a3 = np.where(stepped, 0.0, out_d + in_d - 2 * delta)
        self._times = t
        self._scale = np.append(1.0 / d, 0.0)
        self._a0 = v
        self._a1, self._a2, self._a3 = (np.append(a, 0.0) for a in (a1, a2, a3))
        self.first, self.last = float(t[0]), float(t[-1])
        self.value_first, self.value_last = float(v[0]), float(v[-1])
        self.slope_first, self.slope_last = float(m_in[0]), float(m_out[-1])
        self.period = self.last - self.first
        self.pre, self.post = curve.pre, curve.post
        self._compiled: tuple[object, ...] | None = None

    def __call__(self, times: FloatArray, *, ordered: bool = False) -> FloatArray:
        """Values at ``times``; ``ordered`` promises they are sorted (the common frame grid).

        With the compiled loops warmed up (``kernels``) one pass does it all, in any order of
        the times; else ``numpy_values``. Both give the same values.
        """
        compiled = kernels.active()
        if compiled is None:
            return self.numpy_values(times, ordered=ordered)
        if self._compiled is None:
            self._compiled = self._kernel_arguments()
        return kernels.evaluate_with(compiled.hermite, times, *self._compiled)

    def _kernel_arguments(self) -> tuple[object, ...]:
        table, origin, inverse = kernels.bucket_table(self._times)
        rows = np.ascontiguousarray(np.column_stack((self._scale, self._a0, self._a1, self._a2, self._a3)))
        ends = np.array(
            [self.first, self.last, self.value_first, self.value_last, self.slope_first, self.slope_last]
        )
        return (self._times, table, origin, inverse, rows, ends, int(self.pre), int(self.post))

    def numpy_values(self, times: FloatArray, *, ordered: bool = False) -> FloatArray:
        """``__call__`` by whole-array operations (the path without compiled loops)."""
        times = np.asarray(times, dtype=np.float64)
        below = times < self.first
        above = times > self.last
        if not (below.any() or above.any()):
            return self._inside(times, ordered)
        mapped = times.copy()
        direct: list[tuple[np.ndarray, FloatArray]] = []
        for mask, kind, before in ((below, self.pre, True), (above, self.post, False)):
            if mask.any():
                outside = times[mask]
                if kind in (Extrapolation.CYCLE, Extrapolation.OSCILLATE) and self.period > 0:
                    mapped[mask] = self._wrap(outside, kind)
                else:
                    mapped[mask] = self.first if before else self.last
                    direct.append((mask, self._beyond(outside, kind, before)))
        result = self._inside(mapped, False)
        for mask, values in direct:
            result[mask] = values
        return result

    def _wrap(self, times: FloatArray, kind: Extrapolation) -> FloatArray:
        """CYCLE and OSCILLATE map a time outside the curve to one inside it."""
        cycles, phase = np.divmod(times - self.first, self.period)
        if kind is Extrapolation.CYCLE:
            return self.first + phase
        odd = np.mod(cycles, 2) == 1
        return np.where(odd, self.last - phase, self.first + phase)

    def _beyond(self, times: FloatArray, kind: Extrapolation, before: bool) -> FloatArray:
        """CONSTANT, LINEAR and IDENTITY (and CYCLE/OSCILLATE of a single vertex) outside."""
        end, value = (self.first, self.value_first) if before else (self.last, self.value_last)
        if kind is Extrapolation.LINEAR:
            slope = self.slope_first if before else self.slope_last
            return value + (times - end) * slope
        if kind is Extrapolation.IDENTITY:
            return value + (times - end)
        return np.full(times.shape, value)

    def _inside(self, times: FloatArray, ordered: bool) -> FloatArray:
        """Values for times within [first, last] (NaN stays NaN)."""
        if ordered and len(times) > 4 * len(self._times):
            # Sorted times: the vertex times split them into runs, one per segment.
            edges = np.searchsorted(times, self._times[1:], side="left")
            counts = np.diff(edges, prepend=0, append=len(times))
            start = np.repeat(self._times, counts)
            scale = np.repeat(self._scale, counts)
            a0, a1, a2, a3 = (np.repeat(a, counts) for a in (self._a0, self._a1, self._a2, self._a3))
        else:
            index = np.searchsorted(self._times, times, side="right") - 1
            np.clip(index, 0, len(self._times) - 1, out=index)
            start, scale = self._times[index], self._scale[index]
            a0, a1, a2, a3 = self._a0[index], self._a1[index], self._a2[index], self._a3[index]
        u = times - start
        u *= scale
        result = a3 * u
        result += a2
        result *= u
        result += a1
        result *= u
        result += a0
        return result
