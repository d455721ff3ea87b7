"""Channels evaluated at many times (language reference §4).

A channel ``A(W1(W2))`` (or ``A(W1, W2)``) has the value ``A(W1(W2(t)))``: the last warp is
applied first, each warp mapping the time to the time at which the action above it is read; a
motion path receives the result as its percentage of arc length and the channel keeps one axis.
A channel whose checks found an error (``Channel.errors``) is not evaluated; every other channel
is, whatever else is wrong in the file.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..model import (
    ActionRef,
    Channel,
    Curve,
    Document,
    Extrapolation,
    FloatArray,
    MotionCurve,
    ParameterCurve,
    Scalar,
)
from ..offsets import make_span
from .hermite import CurveEvaluator
from .nurbs import Nurbs
from .path_cache import PathCache, held_bytes
from .paths import GROUP_CVS, GROUP_PATHS, PathEvaluator, build_paths, path_points

__all__ = ["AXES", "ChannelRef", "Evaluator", "channels_in_order"]

AXES = {"X": 0, "Y": 1, "Z": 2}

#: What names a motion path in ``PATHS``: its curve's degree, knots and CVs, its extrapolations.
_PathKey = tuple[int, bytes, bytes, Extrapolation, Extrapolation]

#: An action as a document keeps it: a compiled curve, a path's key, a scalar's value.
_Compiled = CurveEvaluator | _PathKey | float


@dataclass(frozen=True, slots=True)
class ChannelRef:
    """A channel with the item it animates, in the order samples list them."""

    node: str
    name: str | None
    item_type: str | None
    channel: Channel


def channels_in_order(doc: Document) -> list[ChannelRef]:
    """IK blocks first, then the hierarchy depth-first (the Samples order)."""
    refs = [ChannelRef(h.id, h.handle, "IK Handle", c) for h in doc.ik for c in h.channels]
    for node in doc.bodies():
        refs.extend(ChannelRef(node.id, node.name, node.item_type, c) for c in node.channels)
    return refs


#: The paths built lately, for every document of this process (see ``path_cache``).
PATHS = PathCache(16 << 20)
#: What a document puts in ``PATHS`` is at most this many bytes per byte of its text, or
#: ``_KEPT_LEAST``: a file of a thousand paths would otherwise fill the whole budget with paths
#: that a request for it again evicts before it reaches them, and hold many times its size.
_KEPT_PER_BYTE = 4
_KEPT_LEAST = 4 << 20


def _nurbs(key: _PathKey) -> Nurbs:
    degree, knots, cvs, _, _ = key
    points = np.frombuffer(cvs, dtype=np.float64).reshape(-1, 4)
    curve = Curve(
        "", _NOWHERE, _NOWHERE, degree=degree, knots=np.frombuffer(knots, dtype=np.float64), cvs=points
    )
    return Nurbs(curve)


def _cvs(key: _PathKey) -> int:
    return len(key[2]) // 32


_NOWHERE = make_span(0, 0)

#: Points of paths worked out ahead of their channels hold at most this many values (paths x
#: times), and times beyond ``_AHEAD_TIMES`` are never worked ahead: a few hundred kB at most.
_AHEAD_VALUES = 1 << 14
_AHEAD_TIMES = 2048
#: Paths whose points are kept worked out at once, over every chain of warps.
_AHEAD_KEPT = 4 * GROUP_PATHS
#: Planned channels through the same warps looked at for paths to work ahead with the one
#: asked (a bound on the search when many channels follow the same path).
_AHEAD_CHANNELS = 4 * GROUP_PATHS


def _is_sorted(values: FloatArray) -> bool:
    return bool(np.all(values[1:] >= values[:-1]))


class Evaluator:
    """Evaluates the sound actions and channels of one document; compiles each action once."""

    __slots__ = (
        "_added",
        "_ahead",
        "_allowance",
        "_compiled",
        "_following",
        "_held",
        "_kept",
        "_places",
        "_plan",
        "_points",
        "_points_at",
        "doc",
    )

    def __init__(self, doc: Document, plan: Sequence[Channel] = ()) -> None:
        """``plan``: the channels about to be evaluated, in order. A path that is not built yet
        is built with those that the next channels follow (``build_paths``, a group at a time),
        which costs a fraction of building each alone; the document keeps their keys, the
        shared cache the paths."""
        self.doc = doc
        self._compiled: dict[str, _Compiled] = {}
        self._plan = list(plan)
        #: The paths that the plan follows, in order of first use (found on first need).
        self._ahead: dict[_PathKey, int] | None = None
        #: Each planned channel's place in the plan (by identity), and per chain of warps the
        #: places of the planned channels that follow a path through it and their paths
        #: (found with ``_ahead``).
        self._places = {id(c): i for i, c in enumerate(self._plan)}
        self._following: dict[tuple[str, ...], tuple[list[int], list[_PathKey]]] = {}
        #: Points of the paths the next channels follow, by path and warps, at ``_points_at``
        #: (times, ordered): worked out together with those of the channel asked.
        self._points: dict[tuple[_PathKey, tuple[str, ...]], FloatArray] = {}
        self._points_at: tuple[FloatArray, bool] | None = None
        #: The paths built last (a group), whether kept in ``PATHS`` or not, and the bytes of
        #: paths this document put there, within its allowance.
        self._held: dict[_PathKey, PathEvaluator] = {}
        self._kept = 0
        #: The paths of the last group put there, in order.
        self._added: list[_PathKey] = []
        self._allowance = max(_KEPT_LEAST, _KEPT_PER_BYTE * len(doc.text))

    def _path(self, key: _PathKey) -> PathEvaluator:
        """A compiled path, shared by every document that has the same curve.

        Building the arc-length table costs milliseconds; the same file evaluated again (a
        service answering repeated requests, a page replotting another range) reuses it. A
        document keeps the keys of its paths, not the paths, and puts in the cache no more than
        its allowance (in proportion to its size); past it, a path is built with its group and
        held by the evaluator until the next group is built.
        """
        held = self._held.get(key)
        if held is not None:
            PATHS.find(key)  # now the one in use there, when kept: measured once it is left
            return held
        if self._kept <= self._allowance:
            return PATHS.get(key, lambda: self._build(key))
        return PATHS.find(key) or self._build(key)

    def _build(self, key: _PathKey) -> PathEvaluator:
        """The path of ``key``, built with the next ones of the plan that are not kept; all of
        them held until the next group is built (the cache may evict them before their turn),
        and kept in ``PATHS`` while the document's allowance lasts."""
        group = self._group(key)
        paths = build_paths([(_nurbs(k), k[3], k[4]) for k in group])
        self._held = dict(zip(group, paths, strict=True))
        self._added = []
        if self._kept <= self._allowance:
            # The first is kept by ``PATHS.get``, which asked for it.
            self._kept += held_bytes(paths[0])
            self._added.append(key)
            for later, path in zip(group[1:], paths[1:], strict=True):
                if self._kept > self._allowance:
                    break
                self._kept += PATHS.add(later, path)
                self._added.append(later)
        return paths[0]

    def _group(self, key: _PathKey) -> list[_PathKey]:
        """``key`` and the paths the plan follows next that are not kept, within the bounds."""
        if self._ahead is None:
            self._ahead = self._index()
        order = list(self._ahead)
        group, cvs = [key], _cvs(key)
        for later in order[self._ahead.get(key, len(order)) + 1 :]:
            if len(group) == GROUP_PATHS or cvs + _cvs(later) > GROUP_CVS:
                break
            if later not in PATHS:
                group.append(later)
                cvs += _cvs(later)
        return group

    def _index(self) -> dict[_PathKey, int]:
        """The paths the plan follows, in order of first use; and per chain of warps
        (``_following``) the places of the planned channels that follow a path through it,
        with their paths."""
        ahead: dict[_PathKey, int] = {}
        for place, planned in enumerate(self._plan):
            if not planned.errors:
                chain = planned.action.chain()
                found = self._compile(chain[0].name)
                if isinstance(found, tuple):
                    ahead.setdefault(found, len(ahead))
                    places, keys = self._following.setdefault(tuple(r.name for r in chain[1:]), ([], []))
                    places.append(place)
                    keys.append(found)
        return ahead

    def _compile(self, name: str) -> _Compiled:
        found = self._compiled.get(name)
        if found is None:
            declaration = self.doc.find(name)
            if isinstance(declaration, ParameterCurve):
                found = CurveEvaluator(declaration)
            elif isinstance(declaration, MotionCurve):
                assert declaration.curve is not None
                curve = self.doc.find(declaration.curve)
                assert isinstance(curve, Curve) and curve.degree is not None
                found = (
                    curve.degree,
                    curve.knots.tobytes(),
                    curve.cvs.tobytes(),
                    declaration.pre,
                    declaration.post,
                )
            else:
                assert isinstance(declaration, Scalar) and declaration.value is not None
                found = declaration.value
            self._compiled[name] = found
        return found

    def parameter_curve(self, name: str, times: FloatArray, *, ordered: bool = False) -> FloatArray:
        """A parameter curve on its own (the ``actions`` of samples)."""
        compiled = self._compile(name)
        assert isinstance(compiled, CurveEvaluator)
        return compiled(times, ordered=ordered)

    def channel(self, channel: Channel, times: FloatArray, *, ordered: bool = False) -> FloatArray | None:
        """The channel's values at ``times``, or None when its actions are broken."""
        if channel.errors:
            return None
        chain = channel.action.chain()
        base = chain[0]
        action = self._compile(base.name)
        if isinstance(action, tuple):
            assert base.axis is not None
            times = np.asarray(times, dtype=np.float64)
            points = self._planned_points(channel, action, times, ordered)
            if points is None:
                points = self._path(action)(self._warped(chain, times, ordered)[0])
            return np.ascontiguousarray(points[:, AXES[base.axis.upper()]])
        inputs, ordered = self._warped(chain, times, ordered)
        if isinstance(action, float):
            return np.full(inputs.shape, action)
        return action(inputs, ordered=ordered)

    def _warped(
        self, chain: Sequence[ActionRef], times: FloatArray, ordered: bool
    ) -> tuple[FloatArray, bool]:
        """What the warps of a chain make of the times (the last warp applied first), and
        whether that is still sorted."""
        inputs = np.asarray(times, dtype=np.float64)
        for ref in reversed(chain[1:]):
            warp = self._compile(ref.name)
            if isinstance(warp, float):
                inputs = np.full(inputs.shape, warp)
            else:
                assert isinstance(warp, CurveEvaluator)
                inputs = warp(inputs, ordered=ordered)
                ordered = ordered and _is_sorted(inputs)
        return inputs, ordered

    def _planned_points(
        self, channel: Channel, key: _PathKey, times: FloatArray, ordered: bool
    ) -> FloatArray | None:
        """The points of the channel's path at its inputs when they were worked out ahead, or
        now with those of the next channels of the plan that follow other paths through the
        same warps (hence at the same inputs): ``path_points``, the values of each path alone.
        None when the times are too many to work ahead (the channel is then evaluated alone)."""
        chain = channel.action.chain()
        warps = tuple(ref.name for ref in chain[1:])
        at = self._points_at
        if at is not None and at[1] == ordered and np.array_equal(at[0], times):
            found = self._points.get((key, warps))
            if found is not None:
                return found
        if len(times) > _AHEAD_TIMES or not self._plan:
            return None
        keys = self._next_paths(channel, key, warps, max(1, _AHEAD_VALUES // max(1, len(times))))
        paths = [self._held.get(k) or self._path(k) for k in keys]
        points = path_points(paths, self._warped(chain, times, ordered)[0])
        # Their grids were built: what they hold now counts, and those kept last go past the
        # allowance (they were let in at the size they had before).
        self._kept += PATHS.measure(keys)
        while self._kept > self._allowance and len(self._added) > 1:
            self._kept -= PATHS.discard(self._added.pop())
        if (
            at is None
            or at[1] != ordered
            or not np.array_equal(at[0], times)
            or len(self._points) > _AHEAD_KEPT
        ):
            self._points = {}
        else:  # the points at these times through other warps stay (channels alternate)
            self._points = {k: v for k, v in self._points.items() if k[1] != warps}
        self._points.update(zip(((k, warps) for k in keys), points, strict=True))
        self._points_at = (times.copy(), ordered)
        return self._points[(key, warps)]

    def _next_paths(
        self, channel: Channel, key: _PathKey, warps: tuple[str, ...], most: int
    ) -> list[_PathKey]:
        """``key`` and the other paths that the next channels of the plan follow through
        ``warps``, in order, within ``GROUP_PATHS``, ``GROUP_CVS`` CVs and ``most`` paths."""
        if self._ahead is None:
            self._ahead = self._index()
        places, later = self._following.get(warps, ([], []))
        place = bisect.bisect_right(places, self._places.get(id(channel), len(self._plan)))
        chosen, cvs = {key: None}, _cvs(key)
        for found in later[place : place + _AHEAD_CHANNELS]:
            if len(chosen) >= min(GROUP_PATHS, most):
                break
            if found in chosen:
                continue
            if cvs + _cvs(found) > GROUP_CVS:
                break
            chosen[found] = None
            cvs += _cvs(found)
        return list(chosen)
