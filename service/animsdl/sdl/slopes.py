"""The slope of a tangent as Alias reads it: ``y / x``, clamped at a vertical tangent.

Shared by the checks (which report tangents that are vertical or steep), the evaluator and the
exports, on numpy arrays or one pair at a time on Python floats: the two give the same result to
the bit (the same IEEE operations), and the tests hold them to it.
"""

from __future__ import annotations

import math
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

__all__ = ["FEW_PAIRS", "VERTICAL_SLOPE", "array_slopes", "divide", "slope", "slopes"]

FloatArray: TypeAlias = npt.NDArray[np.float64]

#: Slope of a vertical tangent: Alias clamps tangent angles at 89.99999 degrees.
VERTICAL_SLOPE = 5729577.95


#: Pairs whose slopes are found one at a time by ``slope``: for a curve of a vertex or two the
#: array operations (and their ``errstate``) cost ten times the arithmetic.
FEW_PAIRS = 8


def slopes(pairs: FloatArray) -> FloatArray:
    """``y / x`` of each tangent pair, clamped to ±VERTICAL_SLOPE as Alias clamps tangent angles.

    A vertical pair (``x = 0``) takes the clamp with the sign of ``y``; so does any pair steeper
    than it (which also keeps a tiny ``x`` from overflowing to infinity).
    """
    if len(pairs) <= FEW_PAIRS:
        return np.array([slope(x, y) for x, y in pairs.tolist()], dtype=np.float64)
    return array_slopes(pairs)


def array_slopes(pairs: FloatArray) -> FloatArray:
    """``slopes`` with array operations, whatever the number of pairs."""
    x, y = pairs[:, 0], pairs[:, 1]
    # ``VERTICAL_SLOPE * |x|`` overflows for an |x| near the largest double: it is then not steep.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        steep = np.abs(y) >= VERTICAL_SLOPE * np.abs(x)
        result = np.where(steep, np.copysign(VERTICAL_SLOPE, y), y / np.where(steep, 1.0, x))
    # ``+ 0.0`` turns -0.0 (a flat tangent pointing back) into 0.0.
    return result.astype(np.float64, copy=False) + 0.0


def slope(x: float, y: float) -> float:
    """``slopes`` of one pair, on Python floats (the same IEEE operations, the same result): what
    a check of a few vertices uses, where a numpy call costs more than the arithmetic."""
    if abs(y) >= VERTICAL_SLOPE * abs(x):
        return math.copysign(VERTICAL_SLOPE, y) + 0.0
    if x == 0:  # and not steep: y is NaN (``divide`` without its call, in the checks' inner loop)
        return math.nan
    return y / x + 0.0


def divide(a: float, b: float) -> float:
    """``a / b`` as numpy divides (with its warnings off): by zero gives a signed infinity, or
    NaN for ``0 / 0`` and ``NaN / 0``, where Python raises."""
    if b == 0:
        if a == 0 or math.isnan(a):
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)
    return a / b
