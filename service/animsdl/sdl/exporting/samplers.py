"""The plan's transform channels as glTF animation samplers, and how far each is from the original.

glTF holds one sampler per node and property, with the X, Y and Z components together, times in
seconds (``frame / fps``) from 0 on, everything as 32-bit floats, and the value held before the
first key and after the last. So per node:

* **Translation and scale.** The X, Y and Z tracks (a component nothing animates holds the node's
  rest value: 0 or 1, or the model's with ``--onto``) are split at the union of their key times
  within the range, plus the range's ends (``tracks.split_all``: exact). When every segment of every
  component is constant the sampler is ``STEP`` (exact); otherwise ``CUBICSPLINE``, whose
  segment is the same cubic Hermite with the slopes times the interval (glTF's tangents are the
  slopes in value per second: ``slope · fps``). A jump (a stepped vertex next to a moving
  component, a CYCLE seam) cannot be held by a continuous spline: a key is added just before it
  (``_ramp`` frames, at least what 32-bit times tell apart) and the jump becomes a steep segment
  there, counted in ``jumps``; the channel is then ``sampled``.
* **Rotation.** Euler angles in Alias's order as quaternions (``rotation``): ``STEP`` when every
  component is a staircase, else ``LINEAR`` (slerp) keys sampled within the rotation tolerance
  (degrees).
* **Visibility.** ``KHR_node_visibility``'s ``visible``, animated through
  ``KHR_animation_pointer`` with a ``STEP`` sampler of bytes (``plan.visibility_keys``).
* **Cameras and lights.** Every Camera block is a perspective camera (``/cameras/N``), every
  Light block a ``KHR_lights_punctual`` light (``/extensions/KHR_lights_punctual/lights/N``: a
  spot light when it has a Spread channel that goes out, else a point light), numbered in node
  order (``SceneObject``), holding their properties' values at the range's start. Each of the
  plan's ``properties`` is a scalar sampler through ``KHR_animation_pointer``, made as one
  component of a translation is (``STEP`` or ``CUBICSPLINE``, jumps as steep segments), its
  values times the property's unit factor (``properties``); its error is in the channel's units.
* **Errors** are measured against the core's own evaluation of each channel on the check grid
  (and, for rotations, at the check points of every key interval), reading back what the file
  holds: times and values rounded to 32-bit floats.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from ..model import FloatArray
from .plan import (
    TRANSFORM_CHANNELS,
    VISIBILITY,
    ChannelExport,
    ChannelTrack,
    ExportError,
    Plan,
    measure,
    visibility_keys,
)
from .properties import CAMERA_DEFAULTS, PROPERTIES
from .rotation import (
    check_points,
    continuous,
    euler_from_quaternion,
    quaternions,
    rotation_angle,
    sample,
    slerp_at,
)
from .tracks import MAX_KEYS, Track, constant, split_all

__all__ = [
    "DEFAULT_FPS",
    "DEFAULT_ROTATION_TOLERANCE",
    "LEAST_ROTATION_TOLERANCE",
    "LIGHTS",
    "GltfAnimation",
    "Rest",
    "Sampler",
    "SceneObject",
    "gltf_animation",
]

DEFAULT_FPS = 24.0
#: Degrees: the largest rotation between the sampled and the original orientation.
DEFAULT_ROTATION_TOLERANCE = 1e-3
#: Degrees: 32-bit quaternion components are about 6e-8 apart, a few 1e-6 degrees of turn.
LEAST_ROTATION_TOLERANCE = 1e-5
#: Sampled rotation keys at most per time of the check grid (the rest is reported as error).
_KEYS_PER_CHECK = 10
#: Frames: the least length of the steep segment that stands for a jump.
_RAMP = 1e-3
Float32Array = npt.NDArray[np.float32]
#: The glTF extension of lights.
LIGHTS = "KHR_lights_punctual"


@dataclass(frozen=True, slots=True)
class Rest:
    """A node's own transform: what a component keeps when no channel animates it."""

    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: ``(x, y, z, w)``.
    rotation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True, slots=True)
class Sampler:
    """One glTF animation sampler and the node property it drives."""

    #: Index of the node in ``Plan.nodes``.
    node: int
    #: ``translation``, ``rotation``, ``scale`` or ``visibility`` (``KHR_node_visibility``).
    path: str
    #: ``STEP``, ``LINEAR`` or ``CUBICSPLINE``.
    interpolation: str
    seconds: Float32Array
    #: One row per key (3 or 4 columns; one column of bytes, 0 or 1, for visibility).
    values: npt.NDArray[np.float32] | npt.NDArray[np.uint8]
    #: For ``CUBICSPLINE``: in- and out-tangents per key (value per second); else None.
    in_tangents: Float32Array | None = None
    out_tangents: Float32Array | None = None
    #: For a camera's or a light's property (``path`` ``pointer``): its JSON pointer.
    pointer: str | None = None


@dataclass(frozen=True, slots=True)
class SceneObject:
    """A camera or a light on a node, as the file holds it at the range's start."""

    node: int
    #: ``camera`` or ``light``; ``index`` in ``cameras`` or in ``KHR_lights_punctual.lights``.
    kind: str
    index: int
    #: ``perspective`` (a camera), ``point`` or ``spot`` (a light).
    type: str
    #: Property path (``perspective/yfov``, ``intensity`` ...) to its value in glTF units.
    values: dict[str, float]


@dataclass(frozen=True, slots=True)
class GltfAnimation:
    samplers: tuple[Sampler, ...]
    channels: tuple[ChannelExport, ...]
    fps: float
    rotation_tolerance: float
    objects: tuple[SceneObject, ...] = ()


def gltf_animation(
    plan: Plan,
    *,
    fps: float = DEFAULT_FPS,
    rotation_tolerance: float = DEFAULT_ROTATION_TOLERANCE,
    rest: Mapping[int, Rest] | None = None,
    objects: bool = True,
) -> GltfAnimation:
    """Every node's samplers (see the module), in node order; ``ExportError`` for a range that
    starts before frame 0 (glTF has no negative time) or a bad frame rate or tolerance. Without
    ``objects`` (onto a model) no camera or light is made and their properties are not sampled."""
    if not (np.isfinite(fps) and fps > 0):
        raise ExportError(f"fps must be a positive number, not {fps}")
    if not (np.isfinite(rotation_tolerance) and rotation_tolerance >= LEAST_ROTATION_TOLERANCE):
        raise ExportError(
            f"the rotation tolerance must be at least {LEAST_ROTATION_TOLERANCE:g} degrees (what 32-bit "
            f"quaternions hold), not {rotation_tolerance}"
        )
    if plan.start < 0:
        raise ExportError(
            f"the range starts at frame {plan.start:g}: glTF animations start at time 0 (give a start of 0 or later)"
        )
    samplers: list[Sampler] = []
    reports: list[ChannelExport] = []
    for index in range(len(plan.nodes)):
        tracks = plan.node_tracks(index)
        own = (rest or {}).get(index, Rest())
        for kind in ("translate", "scale"):
            chosen = _components(tracks, kind)
            if chosen:
                defaults = own.translation if kind == "translate" else own.scale
                sampler, played, jumps = _vector(plan, index, kind, chosen, defaults, fps)
                samplers.append(sampler)
                for axis, track in chosen.items():
                    error, at = measure(plan, track, played[axis])
                    method = "sampled" if jumps[axis] else track.method
                    reports.append(_entry(track, sampler, method, error, at, jumps[axis]))
        chosen = _components(tracks, "rotate")
        if chosen:
            sampler, error, at, jumps = _rotation(plan, index, chosen, own.rotation, fps, rotation_tolerance)
            samplers.append(sampler)
            exact = sampler.interpolation == "STEP" and not any(jumps)
            exact = exact and all(t.method == "exact" for t in chosen.values())
            for axis, track in chosen.items():
                if exact:
                    reports.append(_entry(track, sampler, "exact", error, at, 0))
                else:
                    reports.append(
                        _entry(track, sampler, "sampled", error, at, jumps[axis], rotation_tolerance)
                    )
        visibility = tracks.get(VISIBILITY)
        if visibility is not None:
            switches = visibility_keys(plan, visibility)
            seconds, keep = _seconds(switches.times, fps)
            values = switches.visible[keep].astype(np.uint8)[:, None]
            sampler = Sampler(index, "visibility", "STEP", seconds[keep], values)
            samplers.append(sampler)
            reports.append(_entry(visibility, sampler, switches.method, switches.error, switches.at, 0))
    if not objects:
        return GltfAnimation(tuple(samplers), tuple(reports), fps, rotation_tolerance)
    made = _objects(plan)
    where = {(o.node, o.kind): o for o in made}
    for track in plan.properties:
        ref = track.ref
        assert ref.item_type is not None
        prop = PROPERTIES[ref.item_type][ref.channel.name]
        owner = where[track.node, "camera" if ref.item_type == "Camera" else "light"]
        base = "/cameras" if owner.kind == "camera" else f"/extensions/{LIGHTS}/lights"
        scaled = _scaled(track.track, prop.factor)
        sampler, played, jumps = _spline(plan, track.node, "pointer", [scaled], fps)
        sampler = replace(sampler, pointer=f"{base}/{owner.index}/{prop.path}")
        samplers.append(sampler)
        owner.values[prop.path] = float(sampler.values[0, 0])
        error, at = measure(plan, track, _scaled(played[0], 1 / prop.factor))
        reports.append(_entry(track, sampler, "sampled" if jumps[0] else track.method, error, at, jumps[0]))
    return GltfAnimation(tuple(samplers), tuple(reports), fps, rotation_tolerance, made)


def _objects(plan: Plan) -> tuple[SceneObject, ...]:
    """A camera per Camera node and a light per Light node, numbered in node order, with the
    defaults a camera needs (``CAMERA_DEFAULTS``); the animated values are set by the caller."""
    spots = {t.node for t in plan.properties if t.ref.channel.name == "Spread"}
    objects = []
    counts = {"camera": 0, "light": 0}
    for index, node in enumerate(plan.nodes):
        if node.item_type == "Camera":
            kind, kind_type, values = "camera", "perspective", dict(CAMERA_DEFAULTS)
        elif node.item_type == "Light":
            kind, kind_type, values = "light", "spot" if index in spots else "point", {}
        else:
            continue
        objects.append(SceneObject(index, kind, counts[kind], kind_type, values))
        counts[kind] += 1
    return tuple(objects)


def _scaled(track: Track, factor: float) -> Track:
    """The track times ``factor`` (a unit's change: exact on every segment)."""
    return Track(
        track.times,
        track.values * factor,
        track.left * factor,
        track.in_slopes * factor,
        track.out_slopes * factor,
        track.seams,
    )


def _entry(
    track: ChannelTrack,
    sampler: Sampler,
    method: str,
    error: float,
    at: float,
    jumps: int,
    tolerance: float | None = None,
) -> ChannelExport:
    ref = track.ref
    return ChannelExport(
        ref.node,
        ref.name,
        ref.channel.name,
        sampler.pointer or sampler.path,
        method,
        sampler.interpolation,
        len(sampler.seconds),
        error,
        at,
        tolerance if tolerance is not None else track.tolerance,
        jumps,
    )


def _components(tracks: Mapping[str, ChannelTrack], kind: str) -> dict[int, ChannelTrack]:
    """The node's tracks of one property by axis index."""
    found: dict[int, ChannelTrack] = {}
    for name, track in tracks.items():
        if name in TRANSFORM_CHANNELS and TRANSFORM_CHANNELS[name][0] == kind:
            found[TRANSFORM_CHANNELS[name][1]] = track
    return found


def _filled(chosen: Mapping[int, ChannelTrack], defaults: Sequence[float] | FloatArray) -> list[Track]:
    return [chosen[axis].track if axis in chosen else constant(float(defaults[axis])) for axis in range(3)]


def _key_times(plan: Plan, tracks: Sequence[Track]) -> FloatArray:
    """The union of the tracks' key times within the range, and the range's ends."""
    inner = [t.times[(t.times > plan.start) & (t.times < plan.end)] for t in tracks]
    return np.unique(np.concatenate([[plan.start, plan.end], *inner]))


def _ramp(time: float, gap: float) -> float:
    """The length of the steep segment before a jump at ``time``: ``_RAMP`` frames, or more
    where 32-bit times could not tell its ends apart, at most half the gap to the key before."""
    return min(max(_RAMP, 64 * 2.0**-23 * abs(time)), gap / 2)


def _seconds(times: FloatArray, fps: float) -> tuple[Float32Array, npt.NDArray[np.bool_]]:
    """Times in seconds as 32-bit floats, and which keys stay (strictly increasing seconds).

    Rounded down, never up: a key (a step's jump above all) then takes effect at its frame, a
    fraction of a 32-bit step early, never after it (frame 1 at 24 fps would round up)."""
    exact = times / fps
    seconds = exact.astype(np.float32)
    late = seconds.astype(np.float64) > exact
    seconds[late] = np.nextafter(seconds[late], np.float32(-np.inf))
    keep = np.ones(len(seconds), dtype=bool)
    keep[1:] = seconds[1:] > np.maximum.accumulate(seconds)[:-1]
    return seconds, keep


def _vector(
    plan: Plan,
    node: int,
    kind: str,
    chosen: Mapping[int, ChannelTrack],
    defaults: Sequence[float],
    fps: float,
) -> tuple[Sampler, list[Track], list[int]]:
    """A translation or scale sampler, the tracks a glTF player plays from it, and how many of
    each component's jumps it does not hold (steep segments; a staircase's held seams), per axis."""
    path = "translation" if kind == "translate" else "scale"
    return _spline(plan, node, path, _filled(chosen, defaults), fps)


def _spline(
    plan: Plan, node: int, path: str, tracks: Sequence[Track], fps: float
) -> tuple[Sampler, list[Track], list[int]]:
    """A ``STEP`` or ``CUBICSPLINE`` sampler of the tracks as its components (``_vector``)."""
    times = _key_times(plan, tracks)
    keys = split_all(tracks, times)
    staircase = bool(
        np.all(keys.in_slopes == 0)
        and np.all(keys.out_slopes == 0)
        and np.all(keys.left[1:] == keys.values[:-1])
    )
    if staircase:
        seconds, keep = _seconds(times, fps)
        values = keys.values[keep].astype(np.float32)
        played_times = seconds[keep].astype(np.float64) * fps
        played = [_staircase(played_times, values[:, axis].astype(np.float64)) for axis in range(len(tracks))]
        return Sampler(node, path, "STEP", seconds[keep], values), played, [t.seams for t in tracks]
    jumping = keys.left[1:] != keys.values[1:]
    jump_rows = np.flatnonzero(np.any(jumping, axis=1)) + 1
    if len(jump_rows):
        before = np.array([times[r] - _ramp(times[r], times[r] - times[r - 1]) for r in jump_rows])
        times = np.unique(np.concatenate((times, before)))
        keys = split_all(tracks, times)
    seconds, keep = _seconds(times, fps)
    values = keys.values[keep].astype(np.float32)
    in_t = (keys.in_slopes[keep] * fps).astype(np.float32)
    out_t = (keys.out_slopes[keep] * fps).astype(np.float32)
    played_times = seconds[keep].astype(np.float64) * fps
    played = []
    for axis in range(len(tracks)):
        v = values[:, axis].astype(np.float64)
        played.append(
            Track(
                played_times,
                v,
                v,
                in_t[:, axis].astype(np.float64) / fps,
                out_t[:, axis].astype(np.float64) / fps,
            )
        )
    jumps = [int(n) for n in np.count_nonzero(jumping, axis=0)]
    return Sampler(node, path, "CUBICSPLINE", seconds[keep], values, in_t, out_t), played, jumps


def _staircase(times: FloatArray, values: FloatArray) -> Track:
    zero = np.zeros(len(times))
    left = values.copy()
    left[1:] = values[:-1]
    return Track(times, values, left, zero, zero.copy())


def _rotation(
    plan: Plan,
    node: int,
    chosen: Mapping[int, ChannelTrack],
    rest: Sequence[float],
    fps: float,
    tolerance: float,
) -> tuple[Sampler, float, float, list[int]]:
    """The rotation sampler, its largest error (degrees) where measured with its time, and per
    axis the jumps it holds only as steep intervals (all of the sampler's; a staircase: the
    axis's held seams)."""
    euler = euler_from_quaternion(np.asarray(rest, dtype=np.float64))
    tracks = _filled(chosen, euler)
    if all(t.held() for t in tracks):
        times = _key_times(plan, tracks)
        keys = split_all(tracks, times)
        seconds, keep = _seconds(times, fps)
        stairs = continuous(quaternions(keys.values))[keep].astype(np.float32)
        sampler = Sampler(node, "rotation", "STEP", seconds[keep], stairs)
        played_times = seconds[keep].astype(np.float64) * fps
        error, at = _rotation_error(plan, chosen, euler, sampler, played_times, step=True)
        return sampler, error, at, [t.seams for t in tracks]

    def degrees(times: FloatArray) -> FloatArray:
        # The channels themselves, not their fitted tracks: a fit holds between its check
        # times only nearly, and a slerp key is as cheap to take from the original.
        return _euler(plan, chosen, euler, times)

    # Every key time of the tracks (a fitted track has one at each kink) starts the sampling;
    # a jump is a key at it and one just before it (a steep interval, as for translations).
    kinks = np.unique(np.concatenate([t.times for t in tracks]))
    jumps = np.unique(np.concatenate([_jump_times(plan, t) for t in tracks]))
    previous = np.concatenate(([plan.start], kinks))[np.searchsorted(kinks, jumps, side="left")]
    ramps = np.array([_ramp(t, t - p) for t, p in zip(jumps, previous, strict=True)])
    # A key within two ramps before the jump starts the steep interval itself (a held seam's
    # hold: the channel jumps right after it).
    steep = np.where(jumps - previous <= 2 * ramps, previous, jumps - ramps)
    # At most ten keys per check time (and MAX_KEYS): work in proportion to the range asked.
    most = min(MAX_KEYS, _KEYS_PER_CHECK * len(plan.grid) + len(kinks) + 2 * len(jumps) + 2)
    times, q = sample(degrees, plan.start, plan.end, np.union1d(kinks, steep), tolerance, most, steep)
    seconds, keep = _seconds(times, fps)
    sampler = Sampler(node, "rotation", "LINEAR", seconds[keep], q[keep].astype(np.float32))
    played_times = seconds[keep].astype(np.float64) * fps
    before_jump = np.isin(times, steep)[keep]
    error, at = _rotation_error(plan, chosen, euler, sampler, played_times, step=False, skip=before_jump)
    # One sampler holds all three: its steep intervals are every rotation channel's.
    return sampler, error, at, [len(jumps)] * 3


def _jump_times(plan: Plan, track: Track) -> FloatArray:
    """Times within the range (after its start) where the track jumps."""
    times: FloatArray = track.times[track.left != track.values]
    return times[(times > plan.start) & (times <= plan.end)]


def _euler(plan: Plan, chosen: Mapping[int, ChannelTrack], rest: FloatArray, times: FloatArray) -> FloatArray:
    """Rows of X, Y, Z degrees at ``times``: the channels' own values, the rest elsewhere."""
    columns = []
    for axis in range(3):
        if axis in chosen:
            values = plan.evaluator.channel(chosen[axis].ref.channel, times)
            assert values is not None
            columns.append(values)
        else:
            columns.append(np.full(len(times), rest[axis]))
    return np.column_stack(columns)


def _rotation_error(
    plan: Plan,
    chosen: Mapping[int, ChannelTrack],
    euler: FloatArray,
    sampler: Sampler,
    played_times: FloatArray,
    *,
    step: bool,
    skip: npt.NDArray[np.bool_] | None = None,
) -> tuple[float, float]:
    """The largest angle between the original rotation and the sampler's, on the check grid and
    at the check points of every key interval within the range but those starting at a key of
    ``skip`` (the steep intervals before jumps, counted as jumps instead)."""
    points = check_points(played_times)
    if skip is not None and len(played_times) > 1:
        points = points.reshape(len(played_times) - 1, -1)[~skip[:-1]].ravel()
    points = points[(points >= plan.start) & (points <= plan.end)]
    at = np.unique(np.concatenate((plan.grid, points)))
    truth = quaternions(_euler(plan, chosen, euler, at))
    q: FloatArray = sampler.values.astype(np.float64)
    q /= np.linalg.norm(q, axis=1)[:, None]
    if step:
        index = np.clip(np.searchsorted(played_times, at, side="right") - 1, 0, len(q) - 1)
        played = q[index]
    else:
        played = slerp_at(played_times, q, at)
    error = rotation_angle(truth, played)
    worst = int(np.argmax(error))
    return float(error[worst]), float(at[worst])
