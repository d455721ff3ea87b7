"""Euler rotations (degrees, Alias's order) as unit quaternions, sampled for spherical interpolation.

**Order.** A Dag Node's rotation turns about X first, then Y, then Z, each about the parent's
(fixed) axes: ``R = Rz · Ry · Rx`` for column vectors, the quaternion ``qz ⊗ qy ⊗ qx``
(docs/semantics.md, Export, gives the source). glTF and USD's ``rotateXYZ`` mean the same.

**Sampling.** glTF interpolates rotations by ``slerp`` between keys, so an Euler curve (cubic in
each angle) is only approximated. ``sample`` starts with keys at the range's ends and at every
time where a component may have a kink (the vertex times of the curves it is made of), then
halves every interval whose rotation, at its seven interior check points ``k/8``, is further than
the tolerance (the angle of the rotation between the two, in degrees) from the slerp of its
keys, until every interval is within it, or an interval is shorter than ``_SHORTEST`` frames (a
jump the caller did not announce), or the keys reach ``max_keys``. A jump the caller knows of (a
stepped vertex, a CYCLE seam) is a key at it and one just before it, and the steep interval
between them is left alone. The caller measures the result against the channel's own evaluation
(``samplers``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..model import FloatArray

__all__ = [
    "check_points",
    "continuous",
    "euler_from_quaternion",
    "quaternions",
    "rotation_angle",
    "sample",
    "slerp_at",
]

#: Intervals shorter than this (frames) are not halved again: what is left there is a jump.
_SHORTEST = 1e-6
_CHECKS = np.arange(1, 8) / 8.0


def quaternions(degrees: FloatArray) -> FloatArray:
    """Rows ``(x, y, z, w)`` (glTF's order) of rotations given as rows of X, Y, Z degrees."""
    half = np.radians(np.asarray(degrees, dtype=np.float64)) / 2
    cx, cy, cz = np.cos(half).T
    sx, sy, sz = np.sin(half).T
    # qz ⊗ qy ⊗ qx, written out.
    x = cz * cy * sx - sz * sy * cx
    y = cz * sy * cx + sz * cy * sx
    z = sz * cy * cx - cz * sy * sx
    w = cz * cy * cx + sz * sy * sx
    return np.column_stack((x, y, z, w))


def euler_from_quaternion(q: FloatArray) -> FloatArray:
    """X, Y, Z degrees of one rotation ``(x, y, z, w)``: one of the Euler triples that give it in
    this order (the rest pose of a model's node, whose unanimated rotation channels it keeps)."""
    x, y, z, w = (float(c) for c in q / np.linalg.norm(q))
    # R = Rz Ry Rx: R[2,0] = -sin(ry), R[2,1] = cos(ry) sin(rx), R[2,2] = cos(ry) cos(rx),
    # R[1,0] = cos(ry) sin(rz), R[0,0] = cos(ry) cos(rz).
    r20 = 2 * (x * z - w * y)
    r21 = 2 * (y * z + w * x)
    r22 = 1 - 2 * (x * x + y * y)
    r10 = 2 * (x * y + w * z)
    r00 = 1 - 2 * (y * y + z * z)
    ry = np.arcsin(np.clip(-r20, -1.0, 1.0))
    if abs(r20) < 1 - 1e-12:
        rx = np.arctan2(r21, r22)
        rz = np.arctan2(r10, r00)
    else:
        # Gimbal lock: Y is ±90 degrees; put the whole remaining turn in X.
        r01 = 2 * (x * y - w * z)
        r11 = 1 - 2 * (x * x + z * z)
        rx = np.arctan2(-r01, r11)
        rz = 0.0
    return np.degrees(np.array([rx, ry, rz], dtype=np.float64))


def rotation_angle(a: FloatArray, b: FloatArray) -> FloatArray:
    """Degrees of the rotation between rows of unit quaternions ``a`` and ``b``."""
    # The quaternions are half the turn's angle apart on the sphere, and ``acos`` loses
    # precision near 0: on one hemisphere, |a - b| = 2·sin(θ/4) and |a + b| = 2·cos(θ/4).
    b = b * np.where(np.sum(a * b, axis=1) < 0, -1.0, 1.0)[:, None]
    angle: FloatArray = np.degrees(
        4 * np.arctan2(np.linalg.norm(a - b, axis=1), np.linalg.norm(a + b, axis=1))
    )
    return angle


def continuous(q: FloatArray) -> FloatArray:
    """The same rotations with signs chosen so that consecutive keys are on one hemisphere."""
    q = q.copy()
    if len(q) > 1:
        flips = np.sum(q[1:] * q[:-1], axis=1) < 0
        sign = np.cumprod(np.where(flips, -1.0, 1.0))
        q[1:] *= sign[:, None]
    return q


def slerp_at(times: FloatArray, q: FloatArray, at: FloatArray) -> FloatArray:
    """The keys' spherical linear interpolation at ``at`` (held outside the keys)."""
    index = np.clip(np.searchsorted(times, at, side="right") - 1, 0, len(times) - 1)
    nxt = np.clip(index + 1, 0, len(times) - 1)
    d = times[nxt] - times[index]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(d > 0, (at - times[index]) / np.where(d > 0, d, 1.0), 0.0)
    u = np.clip(u, 0.0, 1.0)
    a, b = q[index], q[nxt]
    dot = np.clip(np.sum(a * b, axis=1), -1.0, 1.0)
    b = np.where(dot[:, None] < 0, -b, b)
    dot = np.abs(dot)
    theta = np.arccos(dot)
    small = theta < 1e-9
    sin = np.where(small, 1.0, np.sin(theta))
    wa = np.where(small, 1 - u, np.sin((1 - u) * theta) / sin)
    wb = np.where(small, u, np.sin(u * theta) / sin)
    result: FloatArray = wa[:, None] * a + wb[:, None] * b
    result /= np.linalg.norm(result, axis=1)[:, None]
    return result


def sample(
    degrees: Callable[[FloatArray], FloatArray],
    start: float,
    end: float,
    kinks: FloatArray,
    tolerance: float,
    max_keys: int,
    steep: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Key times and quaternions (signs continuous) within ``tolerance`` degrees of the rotation
    ``degrees(times)`` (rows X, Y, Z) at the check points of every interval (see the module);
    an interval that starts at a time of ``steep`` (a key just before a jump) is left as it is."""
    inner = kinks[(kinks > start) & (kinks < end)]
    times = np.unique(np.concatenate(([start, end], inner)))
    q = continuous(quaternions(degrees(times)))
    while len(times) > 1:
        points = check_points(times)
        error = rotation_angle(quaternions(degrees(points)), slerp_at(times, q, points))
        worst = error.reshape(-1, len(_CHECKS)).max(axis=1)
        over = (worst > tolerance) & (np.diff(times) > _SHORTEST)
        if steep is not None:
            over &= ~np.isin(times[:-1], steep)
        room = max_keys - len(times)
        if not over.any() or room <= 0:
            break
        last = int(over.sum()) > room
        if last:  # the keys left go to the intervals furthest from the rotation, then stop
            chosen = np.flatnonzero(over)[np.argsort(-worst[over], kind="stable")[:room]]
            over = np.zeros_like(over)
            over[chosen] = True
        middles = (times[:-1][over] + times[1:][over]) / 2
        merged = np.concatenate((times, middles))
        order = np.argsort(merged, kind="stable")
        times = merged[order]
        q = continuous(np.concatenate((q, quaternions(degrees(middles))))[order])
        if last:
            break
    return times, q


def check_points(times: FloatArray) -> FloatArray:
    """The seven interior check points ``k/8`` of every interval between consecutive times."""
    if len(times) < 2:
        return times.copy()
    return (times[:-1, None] + (times[1:] - times[:-1])[:, None] * _CHECKS).ravel()
