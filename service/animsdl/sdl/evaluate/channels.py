"""Channels evaluated at many times (language reference §4).

A channel ``A(W1(W2))`` (or ``A(W1, W2)``) has the value ``A(W1(W2(t)))``: the last warp is
applied first, each warp mapping the time to the time at which the action above it is read; a
motion path receives the result as its percentage of arc length and the channel keeps one axis.
A channel whose checks found an error (``Channel.errors``) is not evaluated; every other channel
is, whatever else is wrong in the file.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..model import (
    Channel,
    Curve,
    Document,
    Extrapolation,
    FloatArray,
    MotionCurve,
    ParameterCurve,
    Scalar,
    make_span,
)
from .hermite import CurveEvaluator
from .nurbs import Nurbs
from .path_cache import PathCache
from .paths import GROUP_CVS, GROUP_PATHS, PathEvaluator, build_paths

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


def _is_sorted(values: FloatArray) -> bool:
    return bool(np.all(values[1:] >= values[:-1]))


class Evaluator:
    """Evaluates the sound actions and channels of one document; compiles each action once."""

    __slots__ = ("_ahead", "_compiled", "_plan", "doc")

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

    def _path(self, key: _PathKey) -> PathEvaluator:
        """A compiled path, shared by every document that has the same curve.

        Building the arc-length table costs milliseconds; the same file evaluated again (a
        service answering repeated requests, a page replotting another range) reuses it. A
        document keeps the keys of its paths, not the paths: a file of a thousand paths holds
        the cache's budget of them at a time, not all of them (once 65 times the file's size).
        """
        return PATHS.get(key, lambda: self._build(key))

    def _build(self, key: _PathKey) -> PathEvaluator:
        group = self._group(key)
        built = build_paths([(_nurbs(k), k[3], k[4]) for k in group])
        for later, path in zip(group[1:], built[1:], strict=True):
            PATHS.add(later, path)
        return built[0]

    def _group(self, key: _PathKey) -> list[_PathKey]:
        """``key`` and the paths the plan follows next that are not kept, within the bounds."""
        if self._ahead is None:
            self._ahead = {}
            for channel in self._plan:
                if not channel.errors:
                    found = self._compile(channel.action.chain()[0].name)
                    if isinstance(found, tuple):
                        self._ahead.setdefault(found, len(self._ahead))
        order = list(self._ahead)
        group, cvs = [key], _cvs(key)
        for later in order[self._ahead.get(key, len(order)) + 1 :]:
            if len(group) == GROUP_PATHS or cvs + _cvs(later) > GROUP_CVS:
                break
            if later not in PATHS:
                group.append(later)
                cvs += _cvs(later)
        return group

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
        inputs = np.asarray(times, dtype=np.float64)
        for ref in reversed(chain[1:]):
            warp = self._compile(ref.name)
            if isinstance(warp, float):
                inputs = np.full(inputs.shape, warp)
            else:
                assert isinstance(warp, CurveEvaluator)
                inputs = warp(inputs, ordered=ordered)
                ordered = ordered and _is_sorted(inputs)
        base = chain[0]
        action = self._compile(base.name)
        if isinstance(action, float):
            return np.full(inputs.shape, action)
        if isinstance(action, tuple):
            assert base.axis is not None
            return np.ascontiguousarray(self._path(action)(inputs)[:, AXES[base.axis.upper()]])
        return action(inputs, ordered=ordered)
