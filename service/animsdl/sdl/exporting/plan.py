"""Which scene node gets which channel, and how each channel goes out (service §2 ``export``).

* **Nodes.** Every block of HIERARCHY that is an object becomes a node, in document order, with
  its parent and children: a Dag Node (named by its type statement), an empty placeholder (an
  empty node: its position matters, as Alias matches objects by position), and an item of another
  object type (Camera, Light ...: a node whose own channels are left out, see below). A block of a
  CV type (Surface CV, Curve CV, Polyset Vertex) animates a point of its parent's geometry: no
  target holds that, so it makes no node and its channels (and anything under it) are left out,
  listed in the report. IK blocks are left out likewise (a target plays no IK solver).
* **Channels.** A Dag Node's X/Y/Z Translate, Rotate and Scale channel becomes a ``Track``
  (``tracks``): a plain parameter curve (no warp) exactly, its extrapolation unrolled over the
  range; a scalar exactly, as a constant; anything else (time warps, a motion path) is fitted
  with the bake's fitting (``baking.fit``, on the bake's check grid, ten times per step) and
  goes out as the fitted curve: within the fit's tolerance at every time of the check grid.
  Visibility goes out as the times it turns on or off (``visibility_keys``). A Camera's or a
  Light's channel that glTF has a property for (``properties``) becomes a track the same way
  (``Plan.properties``), if its values stay within glTF's bounds on the check grid; the other
  channels of a camera or a light, and those of other item types, are left out with the reason.
* **Errors.** ``measure`` gives the largest difference between what a target plays and the core's
  own evaluation of the channel at every time of the check grid.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..baking.bake import MAX_TIMES, BakingError, check_times
from ..baking.fit import NotFinite, fit
from ..evaluate.channels import ChannelRef, Evaluator, channels_in_order
from ..evaluate.ranges import default_range
from ..model import Document, FloatArray, ParameterCurve, Scalar
from .properties import CAMERA_DEFAULTS, PROPERTIES, out_of_bounds
from .tracks import TooManyKeys, Track, constant, fitted_instants, of_curve

__all__ = [
    "CV_TYPES",
    "TRANSFORM_CHANNELS",
    "VISIBILITY",
    "ChannelExport",
    "ChannelTrack",
    "ExportError",
    "LeftOut",
    "Plan",
    "SceneNode",
    "Switches",
    "measure",
    "plan",
    "spline_report",
    "visibility_keys",
]

#: Item types whose blocks animate a point of their parent's geometry (no node of their own).
CV_TYPES = frozenset({"Surface CV", "Curve CV", "Polyset Vertex"})
#: A Dag Node's transform channels: (property, axis index, value when nothing animates it).
TRANSFORM_CHANNELS: dict[str, tuple[str, int, float]] = {
    f"{axis} {kind}": (kind.lower(), i, 1.0 if kind == "Scale" else 0.0)
    for kind in ("Translate", "Rotate", "Scale")
    for i, axis in enumerate("XYZ")
}


#: The Dag Node channel that shows or hides the node: visible where its value is not 0.
VISIBILITY = "Visibility"


class ExportError(BakingError):
    """An export that cannot be carried out (its range, tolerance or frame rate); a
    ``SamplingError`` as the bake's and eval's bad options are."""


@dataclass(frozen=True, slots=True)
class SceneNode:
    """A node of the exported scene: one object block of HIERARCHY."""

    id: str
    name: str | None
    item_type: str | None
    #: Index of the parent in ``Plan.nodes`` (None at the top) and of the children, in order.
    parent: int | None
    children: tuple[int, ...]


@dataclass(frozen=True, slots=True)
class ChannelTrack:
    """A transform channel that goes out, as a track over the range."""

    node: int
    ref: ChannelRef
    track: Track
    #: ``"exact"`` (the channel's own curve or scalar) or ``"fitted"`` (``baking.fit``).
    method: str
    #: The fit's tolerance (absolute, the channel's units); None for an exact track.
    tolerance: float | None


@dataclass(frozen=True, slots=True)
class ChannelExport:
    """How one channel went out (the report's entry)."""

    node: str
    item: str | None
    channel: str
    #: What holds it in the target (``translation``, ``xformOp:rotateZ`` ...).
    target: str
    #: ``exact``, ``fitted`` (the bake's fitting, within ``tolerance``) or ``sampled``.
    method: str
    interpolation: str
    keys: int
    #: The largest difference from the original on the check grid (degrees of rotation for a
    #: glTF rotation, the channel's units otherwise), and the first time it occurs.
    error: float
    at: float
    tolerance: float | None = None
    #: Jumps that became steep segments (glTF's continuous splines hold no jump).
    jumps: int = 0


@dataclass(frozen=True, slots=True)
class LeftOut:
    """A channel (or a block) that does not go out, and why."""

    node: str
    item: str | None
    channel: str | None
    reason: str


@dataclass(frozen=True, slots=True)
class Plan:
    nodes: tuple[SceneNode, ...]
    tracks: tuple[ChannelTrack, ...]
    left_out: tuple[LeftOut, ...]
    start: float
    end: float
    step: float
    #: The check grid (ten times per step, the range's ends included).
    grid: FloatArray
    tolerance: float | None
    evaluator: Evaluator
    #: The camera and light channels glTF holds (``properties``), in channel order.
    properties: tuple[ChannelTrack, ...] = ()

    def node_tracks(self, index: int) -> dict[str, ChannelTrack]:
        """The tracks of one node by channel name."""
        return {t.ref.channel.name: t for t in self.tracks if t.node == index}


def plan(
    doc: Document,
    *,
    start: float | None = None,
    end: float | None = None,
    step: float = 1.0,
    tolerance: float | None = None,
    max_times: int = MAX_TIMES,
) -> Plan:
    """The export plan of a sound document (see the module); ``ExportError`` (a
    ``SamplingError``) for a range or tolerance that cannot be met."""
    if tolerance is not None and not (math.isfinite(tolerance) and tolerance > 0):
        raise ExportError(f"tolerance must be a positive number, not {tolerance}")
    default = default_range(doc)
    low = default[0] if start is None else start
    high = default[1] if end is None else end
    grid = check_times(low, high, step, max_times)
    low, high = float(grid[0]), float(grid[-1])
    nodes, index_of = _scene(doc)
    left_out: list[LeftOut] = []
    evaluator = Evaluator(doc)
    tracks: list[ChannelTrack] = []
    properties: list[ChannelTrack] = []
    refs = channels_in_order(doc)
    for ref in refs:
        where = index_of.get(ref.node)
        reason = _left_out_reason(ref, where is not None)
        if reason is None and ref.item_type in PROPERTIES:
            reason = _bounds_reason(evaluator, ref, refs, grid)
        if reason is not None:
            left_out.append(LeftOut(ref.node, ref.name, ref.channel.name, reason))
            continue
        assert where is not None
        made = _track(doc, evaluator, ref, low, high, grid, tolerance)
        if isinstance(made, str):
            left_out.append(LeftOut(ref.node, ref.name, ref.channel.name, made))
        else:
            track, method, limit = made
            chosen = properties if ref.item_type in PROPERTIES else tracks
            chosen.append(ChannelTrack(where, ref, track, method, limit))
    return Plan(
        tuple(nodes),
        tuple(tracks),
        tuple(left_out),
        low,
        high,
        step,
        grid,
        tolerance,
        evaluator,
        tuple(properties),
    )


def measure(plan: Plan, track: ChannelTrack, played: Track) -> tuple[float, float]:
    """The largest ``|played - channel|`` on the check grid, and the first time it occurs."""
    original = plan.evaluator.channel(track.ref.channel, plan.grid, ordered=True)
    assert original is not None
    error = np.abs(played(plan.grid) - original)
    worst = int(np.argmax(error))
    return float(error[worst]), float(plan.grid[worst])


@dataclass(frozen=True, slots=True)
class Switches:
    """A visibility channel as the times where it turns on or off (held between them)."""

    times: FloatArray
    visible: npt.NDArray[np.bool_]
    #: ``exact`` (the track is a staircase: its own keys) or ``sampled`` (the check grid's
    #: times where the channel turns).
    method: str
    #: 1 where the keys disagree with the channel at some time of the check grid, else 0.
    error: float
    at: float


def visibility_keys(plan: Plan, track: ChannelTrack) -> Switches:
    """Where the channel turns the node on or off: visible where its value is not 0 (as
    ``KHR_animation_pointer`` reads a byte); at the track's own keys when it is a staircase,
    else at the first time of the check grid after each turn."""
    original = plan.evaluator.channel(track.ref.channel, plan.grid, ordered=True)
    assert original is not None
    wanted = original != 0
    own = track.track
    if own.held() and not own.seams:
        inner = own.times[(own.times > plan.start) & (own.times <= plan.end)]
        times = np.concatenate(([plan.start], inner))
        visible = own.split(times).values != 0
        method = "exact"
    else:
        turns = np.flatnonzero(wanted[1:] != wanted[:-1]) + 1
        times = np.concatenate(([plan.start], plan.grid[turns]))
        visible = np.concatenate((wanted[:1], wanted[turns]))
        method = "sampled"
    index = np.clip(np.searchsorted(times, plan.grid, side="right") - 1, 0, len(times) - 1)
    wrong = np.flatnonzero(visible[index] != wanted)
    at = float(plan.grid[wrong[0]]) if len(wrong) else float(plan.grid[0])
    return Switches(times, visible, method, 1.0 if len(wrong) else 0.0, at)


def _scene(doc: Document) -> tuple[list[SceneNode], dict[str, int]]:
    """The object blocks as nodes (see the module) and the index of each by node id (a CV
    block and what is under it have none: their channels are left out)."""
    nodes: list[SceneNode] = []
    index_of: dict[str, int] = {}
    children: dict[int, list[int]] = {}
    skipped: set[str] = set()
    for node in doc.nodes():
        parent_id = node.id.rpartition(".")[0] or None
        if parent_id in skipped or node.item_type in CV_TYPES:
            skipped.add(node.id)
            continue
        parent = index_of.get(parent_id) if parent_id is not None else None
        index = len(nodes)
        index_of[node.id] = index
        nodes.append(SceneNode(node.id, node.name, node.item_type, parent, ()))
        children[index] = []
        if parent is not None:
            children[parent].append(index)
    final = [SceneNode(n.id, n.name, n.item_type, n.parent, tuple(children[i])) for i, n in enumerate(nodes)]
    return final, index_of


def _left_out_reason(ref: ChannelRef, has_node: bool) -> str | None:
    if ref.node.startswith("ik."):
        return "an IK handle's channel: glTF and USD play no IK solver"
    if not has_node:
        if ref.item_type in CV_TYPES:
            return f"a {ref.item_type} channel: glTF and USD animate no single CV of a surface or curve"
        return "under a CV block: no node of its own"
    if ref.item_type in PROPERTIES:
        held = PROPERTIES[ref.item_type]
        if ref.channel.name not in held:
            return (
                f"{ref.channel.name}: glTF's {ref.item_type.lower()} has no such property "
                f"(only {', '.join(held)} go out)"
            )
    elif ref.item_type != "Dag Node":
        return (
            f"a {ref.item_type or 'placeholder'} channel: not exported (only a Dag Node's transform and "
            "a camera's or a light's glTF properties are)"
        )
    elif ref.channel.name not in TRANSFORM_CHANNELS and ref.channel.name != VISIBILITY:
        return f"{ref.channel.name}: not exported (only translate, rotate, scale and visibility are)"
    if ref.channel.errors:
        return "its actions are broken: " + ", ".join(sorted(ref.channel.errors))
    return None


def _bounds_reason(
    evaluator: Evaluator, ref: ChannelRef, refs: list[ChannelRef], grid: FloatArray
) -> str | None:
    """Why a camera's or a light's channel leaves glTF's bound on the check grid (a far plane:
    also where it is not beyond the near plane the camera gets: its channel's if that goes out,
    else the default), or None."""
    assert ref.item_type is not None
    values = evaluator.channel(ref.channel, grid, ordered=True)
    assert values is not None
    near = None
    if ref.channel.name == "Far Clipping Plane":
        near = np.full(len(grid), CAMERA_DEFAULTS["perspective/znear"])
        for other in refs:
            if (
                other.node == ref.node
                and other.channel.name == "Near Clipping Plane"
                and not other.channel.errors
            ):
                own = evaluator.channel(other.channel, grid, ordered=True)
                if (
                    own is not None
                    and out_of_bounds(PROPERTIES["Camera"][other.channel.name], grid, own) is None
                ):
                    near = own
    return out_of_bounds(PROPERTIES[ref.item_type][ref.channel.name], grid, values, near)


def _track(
    doc: Document,
    evaluator: Evaluator,
    ref: ChannelRef,
    start: float,
    end: float,
    grid: FloatArray,
    tolerance: float | None,
) -> tuple[Track, str, float | None] | str:
    """The channel's track and how it was made, or why it cannot go out."""
    chain = ref.channel.action.chain()
    base = doc.find(chain[0].name)
    if len(chain) == 1 and isinstance(base, ParameterCurve):
        try:
            return of_curve(base, start, end), "exact", None
        except TooManyKeys:
            pass  # A short period over a long range: fitted like any other channel.
    if len(chain) == 1 and isinstance(base, Scalar) and base.value is not None:
        return constant(base.value), "exact", None
    channel = ref.channel

    def function(times: FloatArray) -> FloatArray:
        values = evaluator.channel(channel, times)
        assert values is not None
        return values

    try:
        fitted = fit(function, grid, f"export_{ref.node}_{channel.name}", tolerance)
    except NotFinite as error:
        return f"not finite on the range ({error})"
    track = fitted_instants(of_curve(fitted.curve, start, end), function, grid, fitted.tolerance)
    return track, "fitted", fitted.tolerance


def spline_report(plan: Plan, target_of: Mapping[str, str]) -> list[ChannelExport]:
    """The report of a target that holds every track as it is (USD splines; visibility as its
    switches): per channel its method and the largest difference from the original on the
    check grid."""
    reports = []
    for track in plan.tracks:
        if track.ref.channel.name == VISIBILITY:
            switches = visibility_keys(plan, track)
            reports.append(
                ChannelExport(
                    track.ref.node,
                    track.ref.name,
                    VISIBILITY,
                    target_of[VISIBILITY],
                    switches.method,
                    "held",
                    len(switches.times),
                    switches.error,
                    switches.at,
                )
            )
            continue
        error, at = measure(plan, track, track.track)
        reports.append(
            ChannelExport(
                track.ref.node,
                track.ref.name,
                track.ref.channel.name,
                target_of[track.ref.channel.name],
                "sampled" if track.track.seams else track.method,
                "spline",
                len(track.track),
                error,
                at,
                track.tolerance,
                track.track.seams,
            )
        )
    return reports
