"""Baking a document: every channel driven by one parameter curve of its own (service §2 ``bake``).

Alias's "Data Per Frame": the time warps and motion paths of a channel are folded into one plain
parameter curve that stays within a tolerance of the original at every time of the range, and
the hierarchy is the same (same blocks, item types, arguments, names and channels, in order).

* **The range**: ``start`` and ``end`` default to the file's default range (``ranges``), the step
  to 1; the curves are checked at every time of a grid ten times finer than the step
  (``check_times``: the range's ends included) and hold CONSTANT outside the range.
* **A channel driven by a plain parameter curve** (no warp) is copied: exact at every time, with
  its own extrapolation and vertex types. Any other sound channel is fitted (``fit``); its
  vertices are ``TAN_FIXED`` (``TAN_FLAT``, ``TAN_STEP`` where it holds).
* **A channel that cannot be baked** (its checks found an error, or it is not finite on the grid)
  keeps its action as written, and the report says why.
* **Declarations**: the baked curves, named ``bake_<node>_<channel>`` (``bake_0_2_0_X_Position``,
  ``bake_ik_0_X_Translate``; made unique with ``#2`` ...), come after what is kept of the
  original's: its skipped regular-SDL declarations (lights, shaders, system variables: not
  animation, but part of the scene), and whatever a channel left unbaked still names (its
  actions, a motion path's curve, the named vertices and CVs their lists use). Everything else
  (warps, motion paths, scalars, triples, named items) is dropped. ``#include`` lines and what
  they bring are kept only when an unbaked channel needs them; other directives are dropped.
* **A file with no channel** (a library of actions) has nothing to bake: its declarations are kept.

The baked document is new: the read one (which a cache may share) is never changed. Its text is
the original's, which the hierarchy's spans still point into; the new declarations' spans are
empty. ``report`` gives, per channel, the vertex count and the largest difference from the
original on the check grid, measured by evaluating the baked document with the core evaluator.
"""

from __future__ import annotations

import math
import re
from array import array
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace

import numpy as np

from ..codes import NO_ERRORS
from ..evaluate.channels import ChannelRef, Evaluator, channels_in_order
from ..evaluate.ranges import default_range
from ..model import (
    ActionRef,
    Channel,
    Curve,
    Declaration,
    Document,
    FloatArray,
    Hierarchy,
    MotionCurve,
    ParameterCurve,
    Tangent,
)
from ..offsets import make_span
from ..reading import Result
from ..sampling import SamplingError
from ..skipped import Skipped, SkippedList
from .fit import NotFinite, fit, tolerance_for

__all__ = [
    "MAX_TIMES",
    "SUBDIVISIONS",
    "BakeReport",
    "Baked",
    "BakingError",
    "ChannelBake",
    "bake",
    "check_times",
]

#: Check-grid times per step.
SUBDIVISIONS = 10
#: Check-grid times at most (each costs a few evaluations of every channel).
MAX_TIMES = 10_000_000
#: Tolerance, in steps, for the end of a range to count as on the grid (as samples have it).
_ON_GRID = 1e-9
_NOWHERE = make_span(0, 0)
_NOT_A_NAME = re.compile(r"[^A-Za-z0-9_#.]")
_STEP = int(Tangent.STEP)


class BakingError(SamplingError):
    """A bake that cannot be carried out (its range or tolerance); a ``SamplingError``, as the
    same options of ``eval`` give, so that front doors report both alike."""


@dataclass(frozen=True, slots=True)
class ChannelBake:
    """What became of one channel (in the Samples order: IK blocks first, then the hierarchy)."""

    node: str
    #: The animated item's name (the IK handle's, the Dag Node's), if it has one.
    item: str | None
    channel: str
    #: ``"copied"`` (a plain parameter curve), ``"fitted"`` or ``"kept"`` (not baked).
    method: str
    #: The baked curve; None when kept.
    curve: str | None = None
    vertices: int | None = None
    #: Vertices that hold their value to the next (``TAN_STEP`` out-tangents).
    steps: int = 0
    #: The tolerance the curve was fitted within (a copy: the one it would have been).
    tolerance: float | None = None
    #: The largest ``|baked - original|`` on the check grid, and the first time it occurs.
    error: float | None = None
    at: float | None = None
    #: Why a kept channel was not baked: its error codes, or a sentence.
    errors: frozenset[str] = NO_ERRORS
    problem: str | None = None


@dataclass(frozen=True, slots=True)
class BakeReport:
    start: float
    end: float
    step: float
    #: The tolerance asked for (absolute), or None for each channel's default (``fit``).
    tolerance: float | None
    #: Times of the check grid.
    times: int
    channels: tuple[ChannelBake, ...]


@dataclass(frozen=True, slots=True)
class Baked:
    document: Document
    report: BakeReport


def check_times(start: float, end: float, step: float, max_times: int = MAX_TIMES) -> FloatArray:
    """The check grid: ``start + k·step/10`` up to ``end``, which is always the last time (when it
    is within 1e-9 of a step of the grid, it replaces the last grid time). Raises ``BakingError``."""
    for label, value in (("start", start), ("end", end), ("step", step)):
        if not math.isfinite(value):
            raise BakingError(f"{label} must be a finite number, not {value}")
    if step <= 0:
        raise BakingError(f"step must be positive, not {step:g}")
    if end < start:
        raise BakingError(f"end ({end:g}) is before start ({start:g})")
    fine = step / SUBDIVISIONS
    if fine == 0 or start + fine == start or end + fine == end:
        raise BakingError(f"a step of {step:g} is too small to make distinct times from {start:g} to {end:g}")
    count = (end - start) / fine
    if not math.isfinite(count) or count + 2 > max_times:
        raise BakingError(
            f"a step of {step:g} from {start:g} to {end:g} is more than {max_times} check times"
        )
    whole = math.floor(count + _ON_GRID * SUBDIVISIONS)
    times = start + step * (np.arange(whole + 1, dtype=np.float64) / SUBDIVISIONS)
    if end - times[-1] > _ON_GRID * step:
        return np.append(times, end)
    times[-1] = end
    return times


def bake(
    result: Result,
    *,
    start: float | None = None,
    end: float | None = None,
    step: float = 1.0,
    tolerance: float | None = None,
    max_times: int = MAX_TIMES,
) -> Baked:
    """Every sound channel of a read file as one parameter curve of its own (see the module).

    ``tolerance`` is absolute (in each channel's units), None for each channel's default: 1e-6 of
    its value range on the grid, at least 1e-9 of its largest magnitude (``fit``). A file with no
    document (binary, empty) or a range or tolerance that cannot be met raises ``BakingError``.
    """
    doc = result.document
    if doc is None:
        raise BakingError(f"{result.path} has no document to bake")
    if tolerance is not None and not (math.isfinite(tolerance) and tolerance > 0):
        raise BakingError(f"tolerance must be a positive number, not {tolerance}")
    default = default_range(doc)
    low = default[0] if start is None else start
    high = default[1] if end is None else end
    grid = check_times(low, high, step, max_times)
    refs = channels_in_order(doc)
    evaluator = Evaluator(doc)
    taken: set[str] = set()
    curves: dict[str, ParameterCurve] = {}
    reports: list[ChannelBake] = []
    replaced: dict[int, Channel] = {}
    unbaked: list[Channel] = []
    for ref in refs:
        done, curve = _bake_channel(doc, evaluator, ref, grid, tolerance, taken)
        reports.append(done)
        if curve is None:
            unbaked.append(ref.channel)
            continue
        curves[curve.name] = curve
        replaced[id(ref.channel)] = replace(
            ref.channel, action=ActionRef(curve.name, ref.channel.action.span)
        )
    baked = _document(doc, _kept_declarations(doc, unbaked), curves, replaced) if refs else _unchanged(doc)
    measured = _measured(Evaluator(baked), evaluator, refs, replaced, reports, grid)
    report = BakeReport(float(grid[0]), float(grid[-1]), step, tolerance, len(grid), tuple(measured))
    return Baked(baked, report)


def _bake_channel(
    doc: Document,
    evaluator: Evaluator,
    ref: ChannelRef,
    grid: FloatArray,
    tolerance: float | None,
    taken: set[str],
) -> tuple[ChannelBake, ParameterCurve | None]:
    channel = ref.channel
    head = ChannelBake(ref.node, ref.name, channel.name, "kept")
    if channel.errors:
        return replace(head, errors=channel.errors, problem="its actions have errors"), None
    name = _unique(doc, _NOT_A_NAME.sub("_", f"bake_{ref.node.replace('.', '_')}_{channel.name}"), taken)
    chain = channel.action.chain()
    base = doc.find(chain[0].name)
    if len(chain) == 1 and isinstance(base, ParameterCurve):
        curve = _copy(base, name)
        steps = int(np.count_nonzero(curve.out_types[:-1] == _STEP))
        values = evaluator.channel(channel, grid, ordered=True)
        assert values is not None
        limit = tolerance_for(values, tolerance) if np.all(np.isfinite(values)) else None
        return replace(
            head, method="copied", curve=name, vertices=len(curve.times), steps=steps, tolerance=limit
        ), curve

    def function(times: FloatArray) -> FloatArray:
        values = evaluator.channel(channel, times, ordered=bool(np.all(times[1:] >= times[:-1])))
        assert values is not None
        return values

    try:
        fitted = fit(function, grid, name, tolerance)
    except NotFinite as error:
        taken.discard(name)
        return replace(head, problem=str(error)), None
    curve = fitted.curve
    return (
        replace(
            head,
            method="fitted",
            curve=name,
            vertices=len(curve.times),
            steps=fitted.steps,
            tolerance=fitted.tolerance,
        ),
        curve,
    )


def _unique(doc: Document, name: str, taken: set[str]) -> str:
    """``name``, or with ``#2``, ``#3`` ... when a baked curve or any original declaration has it."""
    found, number = name, 1
    while found in taken or doc.find(found) is not None:
        number += 1
        found = f"{name}#{number}"
    taken.add(found)
    return found


def _copy(curve: ParameterCurve, name: str) -> ParameterCurve:
    """The curve under a new name: the vertices that stand (SDL321), literals, its extrapolation."""
    keep = curve.standing()
    # Its rows where they stand (indexing by a mask copies them).
    return ParameterCurve(
        name, _NOWHERE, _NOWHERE, curve.pre, curve.post, curve.numbers[keep], curve.words[keep]
    )


def _kept_declarations(doc: Document, unbaked: Iterable[Channel]) -> dict[str, Declaration]:
    """The original declarations the baked document keeps: skipped ones, and what the channels
    left unbaked name (with the curves their paths follow and the items their lists name)."""
    wanted: set[str] = set()
    for channel in unbaked:
        for ref in channel.action.chain():
            wanted.add(ref.name)
            found = doc.find(ref.name)
            if isinstance(found, MotionCurve) and found.curve is not None:
                wanted.add(found.curve)
    for name in list(wanted):
        found = doc.find(name)
        if isinstance(found, ParameterCurve | Curve):
            wanted.update(r.name for r in found.references)
    kept: dict[str, Declaration] = {}
    for name, declaration in doc.declarations.items():
        if name in wanted or isinstance(declaration, Skipped):
            kept[name] = declaration
    for name in wanted - kept.keys():
        found = doc.included.get(name)
        if found is not None:
            kept[name] = found
    return kept


def _document(
    doc: Document,
    kept: dict[str, Declaration],
    curves: dict[str, ParameterCurve],
    replaced: dict[int, Channel],
) -> Document:
    def channels(listed: list[Channel]) -> list[Channel]:
        return [replaced.get(id(c), c) for c in listed]

    own = {name: d for name, d in kept.items() if doc.declarations.get(name) is d}
    needs_includes = len(own) < len(kept)
    ik = [replace(h, arguments=list(h.arguments), channels=channels(h.channels)) for h in doc.ik]
    hierarchy = _hierarchy(doc.hierarchy, channels)
    declarations: dict[str, Declaration] = {**own, **curves}
    sections = [
        (title, 0)
        for title, present in (
            ("DEFINITION", bool(declarations)),
            ("IK", doc.has_section("IK")),
            ("HIERARCHY", doc.has_section("HIERARCHY")),
        )
        if present
    ]
    return Document(
        doc.text,
        declarations=declarations,
        skipped=SkippedList(doc.skipped),
        ik=ik,
        hierarchy=hierarchy,
        directives=[d for d in doc.directives if d.name == "include"] if needs_includes else [],
        sections=sections,
        included=doc.included if needs_includes else {},
    )


def _hierarchy(original: Hierarchy, channels: Callable[[list[Channel]], list[Channel]]) -> Hierarchy:
    """A copy of the columns and of every body, with the channels replaced."""
    copy = Hierarchy()
    for column in ("starts", "ends", "parents", "sizes"):
        values: array[int] = getattr(original, column)
        setattr(copy, column, array(values.typecode, values))
    copy.open_counts = list(original.open_counts)
    copy.bodies = {
        row: replace(
            body,
            arguments=list(body.arguments),
            argument_spans=list(body.argument_spans),
            channels=channels(body.channels),
        )
        for row, body in original.bodies.items()
    }
    return copy


def _unchanged(doc: Document) -> Document:
    """A library of actions (no channel): a copy with the same declarations."""
    return replace(
        doc,
        declarations=dict(doc.declarations),
        skipped=SkippedList(doc.skipped),
        ik=list(doc.ik),
        hierarchy=_hierarchy(doc.hierarchy, lambda listed: list(listed)),
        directives=list(doc.directives),
        sections=list(doc.sections),
        mentioned=set(doc.mentioned),
    )


def _measured(
    baked: Evaluator,
    original: Evaluator,
    refs: list[ChannelRef],
    replaced: dict[int, Channel],
    reports: list[ChannelBake],
    grid: FloatArray,
) -> list[ChannelBake]:
    """The reports with the largest difference of each baked channel from the original."""
    measured: list[ChannelBake] = []
    for ref, report in zip(refs, reports, strict=True):
        new = replaced.get(id(ref.channel))
        if new is None:
            measured.append(report)
            continue
        before = original.channel(ref.channel, grid, ordered=True)
        after = baked.channel(new, grid, ordered=True)
        assert before is not None and after is not None
        with np.errstate(invalid="ignore"):
            error = np.abs(after - before)
        worst = int(np.nanargmax(error)) if not np.all(np.isnan(error)) else 0
        measured.append(replace(report, error=float(error[worst]), at=float(grid[worst])))
    return measured
