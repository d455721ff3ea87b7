"""The Bernstein coefficients of NURBS knot spans (``nurbs``'s power and Bézier forms start from
them), of one curve or of several side by side.

Coefficient r of span ``[a, b]`` is the blossom ``f(a^(d-r), b^r)``: two de Boor triangles per
span (``a`` inserted to full multiplicity, then ``b``), every span at once, so ``2·degree``
levels of array operations and ``O(degree²)`` arithmetic per span. Every combination is convex
(each ``alpha`` is in ``[0, 1]``), so the rounding stays that of de Boor's algorithm; every
operation is element by element, so the spans of several curves worked together have the
coefficients they have alone.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..model import FloatArray

__all__ = ["blossoms", "power_coefficients"]


def power_coefficients(differences: FloatArray, d: int) -> FloatArray:
    """The coefficients of ``t^k`` from the Bernstein ones: ``C(d,k)·Δ^k Q_0`` (``nurbs``'s power form)."""
    coefficients = np.empty_like(differences)
    for power in range(d + 1):
        coefficients[:, power] = math.comb(d, power) * differences[:, 0]
        differences = np.diff(differences, axis=1)
    return coefficients


def blossoms(
    k: FloatArray, p: FloatArray, d: int, spans: np.ndarray, at: np.ndarray, runs: list[int]
) -> FloatArray:
    """The coefficients ``(len(spans), d + 1, 4)`` of knot spans of curves of degree ``d``:
    their knots ``k`` and points ``p`` side by side, each span's index among the knots
    (``spans``) and among the points (``at``), each curve's number of spans (``runs``, in
    order; one curve: ``spans`` twice and ``[len(spans)]``)."""
    local = p[at[:, None] - d + np.arange(d + 1)[None, :]]
    left, right = k[spans[:, None] - d + 1 + np.arange(d)], k[spans[:, None] + 1 + np.arange(d)]
    # A curve every span of which has its ends as knots, each ``degree`` times (a Bézier curve,
    # as one span of a clamped curve is): its control points are its Bernstein coefficients.
    plain = np.all(left == k[spans][:, None], axis=1) & np.all(right == k[spans + 1][:, None], axis=1)
    edges = list(itertools.pairwise(np.cumsum([0, *runs]).tolist()))
    bezier = [bool(plain[lo:hi].all()) for lo, hi in edges]
    if all(bezier):
        return local
    a, b = k[spans][:, None], k[spans + 1][:, None]
    # De Boor's triangle at ``a``: level r holds the blossoms f(a^r, K[i+1], ..., K[i+d-r]) of
    # the local indices i = r..d, and its last point, f(a^r, K[j+1], ..., K[j+d-r]), is control
    # point d - r of the span once ``a`` is a knot of multiplicity d.
    right_points = np.empty_like(local)
    right_points[:, d] = local[:, d]
    current = local
    # A Bézier curve's spans (worked with the others, then replaced) may divide zero by zero.
    with np.errstate(divide="ignore", invalid="ignore"):
        for level in range(1, d + 1):
            i = spans[:, None] - d + np.arange(level, d + 1)
            left, right = k[i], k[i + d + 1 - level]
            alpha = ((a - left) / (right - left))[..., None]
            current = (1 - alpha) * current[:, :-1] + alpha * current[:, 1:]
            right_points[:, d - level] = current[:, -1]
        # The same at ``b`` on those points, whose knots are d times ``a`` then K[j+1], ...,
        # K[j+d]: the first point of level r is f(b^r, a^(d-r)), the span's r-th Bernstein
        # coefficient.
        coefficients = np.empty_like(local)
        coefficients[:, 0] = right_points[:, 0]
        current = right_points
        for level in range(1, d + 1):
            far = k[spans[:, None] + 1 + np.arange(d + 1 - level)]
            alpha = ((b - a) / (far - a))[..., None]
            current = (1 - alpha) * current[:, :-1] + alpha * current[:, 1:]
            coefficients[:, level] = current[:, 0]
    for (lo, hi), plainly in zip(edges, bezier, strict=True):
        if plainly:
            coefficients[lo:hi] = local[lo:hi]
    return coefficients
