"""Checks of IK handles, the hierarchy and channels (reference §4 to §6).

Runs after ``check_actions`` so that every action knows whether it is sound: a channel's
``errors`` are its own problems (an undefined name, a missing axis ...) plus those of every
action it uses, which is what evaluation reports for a channel it cannot sample.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence
from typing import TypeAlias

from ..catalogue import Severity
from ..codes import with_errors
from ..diagnostics import DiagnosticSink, Hint, Related
from ..evaluate.ranges import backwards_interval, default_range
from ..model import (
    ActionRef,
    Body,
    Channel,
    Declaration,
    Document,
    IKHandle,
    MotionCurve,
    ParameterCurve,
    Scalar,
)
from ..offsets import span_end, span_start
from ..suggest import MANY, Vocabulary, did_you_mean, phrase
from .item_types import IK_SOLVERS, ITEM_TYPES, ItemType, channel_key, find_item_type

__all__ = ["check_scene", "report_backwards_warps"]

_DAG = find_item_type("Dag Node")
_ACTIONS = (ParameterCurve, MotionCurve, Scalar)
#: The axes a motion path's channel names as written.
_AXES = ("X", "Y", "Z")


def check_scene(doc: Document, sink: DiagnosticSink) -> None:
    titles = {title for title, _ in doc.sections}
    rendering = "ENVIRONMENT" in titles or "MODEL" in titles
    animated = bool(doc.hierarchy or doc.ik)
    # Asked of every error recorded: past the listing limit the SDL204 is only counted.
    if "HIERARCHY" not in titles and not rendering and not sink.has_error("SDL204"):
        sink.add("SDL401", 0, 0, count=len(doc.declarations))
    scene = _Scene(doc, sink)
    for handle in doc.ik:
        scene.ik_handle(handle)
    for body in doc.bodies():
        scene.node(body)
    if scene.warps:  # no warp to judge (most files): no default range to work out either
        _report_warps(sink, scene.warps, *default_range(doc, list(scene.used.values())))
    if animated:
        for name, declaration in doc.declarations.items():
            if isinstance(declaration, _ACTIONS) and name not in doc.mentioned:
                span = declaration.name_span
                sink.add(
                    "SDL420",
                    span_start(span),
                    span_end(span),
                    kind=declaration.kind,
                    name=name,
                    where=f"action:{name}",
                )


class _Scene:
    """One walk of the IK handles and the hierarchy; what later checks need of the channels is
    gathered on the way (``used``, ``warps``) rather than walked for again."""

    __slots__ = ("_actions", "doc", "sink", "used", "warps")

    def __init__(self, doc: Document, sink: DiagnosticSink) -> None:
        self.doc = doc
        self.sink = sink
        self._actions: Vocabulary | None = None
        #: ``used_parameter_curves``: the parameter curves the chains name, by name, in the order
        #: they are first named.
        self.used: dict[str, ParameterCurve] = {}
        #: The warps SDL413 judges (``_judged``), with the node or handle of their channel.
        self.warps: list[_Warp] = []

    def ik_handle(self, handle: IKHandle) -> None:
        where = handle.id
        if handle.solver is not None and handle.type_span is not None:
            span = handle.type_span
            if channel_key(handle.solver) not in IK_SOLVERS:
                hint = _hint(handle.solver, IK_SOLVERS)
                self.sink.add(
                    "SDL415", span_start(span), span_end(span), solver=handle.solver, hint=hint, where=where
                )
            else:
                handle.solver = channel_key(handle.solver)
            if handle.handle is None:
                at = span if handle.arguments_span is None else handle.arguments_span
                count, found = len(handle.arguments), _shown_arguments(handle.arguments)
                variant = "default" if found else "none"
                self.sink.add(
                    "SDL416",
                    span_start(at),
                    span_end(at),
                    variant=variant,
                    count=count,
                    found=found,
                    where=where,
                )
        self.channels(handle.channels, _DAG, where)

    def node(self, node: Body) -> None:
        where = node.id
        item_type = None
        if node.item_type_written is not None and node.type_span is not None:
            span = node.type_span
            item_type = find_item_type(node.item_type_written)
            if item_type is None:
                names = [t.name for t in ITEM_TYPES]
                hint = _hint(node.item_type_written, names)
                self.sink.add(
                    "SDL405",
                    span_start(span),
                    span_end(span),
                    type=node.item_type_written,
                    hint=hint,
                    where=where,
                )
            else:
                node.item_type = item_type.name
                if not item_type.check_arguments(node.arguments):
                    at = span if node.arguments_span is None else node.arguments_span
                    self.sink.add(
                        "SDL406",
                        span_start(at),
                        span_end(at),
                        type=item_type.name,
                        variant="default" if node.arguments else "none",
                        expected=item_type.arguments,
                        found=_shown_arguments(node.arguments),
                        where=where,
                    )
                elif item_type.name == "Dag Node" and node.arguments:
                    node.name = str(node.arguments[0])
        self.channels(node.channels, item_type, where)

    def channels(self, channels: list[Channel], item_type: ItemType | None, where: str) -> None:
        """Channel names against the item type (unless unknown), duplicates, then actions."""
        seen: dict[str, Channel] = {}
        for channel in channels:
            if item_type is not None:
                canonical = item_type.channel(channel.written)
                if canonical is None:
                    severity = Severity.ERROR if item_type.complete else Severity.WARNING
                    hint = _hint(channel.written, item_type.channels)
                    span = channel.name_span
                    self.sink.add(
                        "SDL407",
                        span_start(span),
                        span_end(span),
                        channel=channel.written,
                        type=item_type.name,
                        severity=severity,
                        hint=hint,
                        where=where,
                    )
                else:
                    channel.name = canonical
            key = channel_key(channel.name)
            first = seen.get(key)
            if first is not None:
                span = channel.name_span
                related = [
                    Related("first given here", span_start(first.name_span), span_end(first.name_span))
                ]
                self.sink.add(
                    "SDL408",
                    span_start(span),
                    span_end(span),
                    channel=channel.name,
                    related=related,
                    where=where,
                )
            seen[key] = channel
            self.action(channel, where)

    def action(self, channel: Channel, where: str) -> None:
        """The channel's chain: each name resolved, the base and the warps checked, the errors
        of every action used taken on. The usual channel (a sound action, an axis only on a
        motion path, every letter upper case) goes through without a call for its findings."""
        base = channel.action
        if not base.warps and base.axis is None:
            # The usual channel, a parameter curve with no axis and no warp: what the loop below
            # does for it, without its set, list and calls (a big file has thousands of them).
            declaration = self.doc.find(base.name)
            if isinstance(declaration, ParameterCurve):
                self.doc.mentioned.add(base.name)
                self.used.setdefault(base.name, declaration)
                if declaration.errors:
                    channel.errors = with_errors(channel.errors, declaration.errors)
                return
        chain = base.chain() if base.warps else [base]
        errors: set[str] = set()
        found: list[Declaration | None] = []
        doc, used = self.doc, self.used
        for index, ref in enumerate(chain):
            name = ref.name
            declaration = doc.find(name)
            found.append(declaration)
            if declaration is None or not isinstance(declaration, _ACTIONS):
                self._unusable(ref, declaration, errors, where)
                continue
            # Used (no SDL420); only declared names are kept, however many channels name them.
            doc.mentioned.add(name)
            if declaration.errors:
                errors |= declaration.errors
            if isinstance(declaration, ParameterCurve):
                if name not in used:
                    used[name] = declaration
                if ref.axis is None:
                    continue  # a parameter curve, base or warp, without an axis: nothing to say
            elif isinstance(declaration, MotionCurve) and index == 0 and ref.axis in _AXES:
                continue
            if index == 0:
                self._base(ref, declaration, errors, where)
            else:
                self._warp(ref, declaration, errors, where)
        if errors:
            channel.errors = with_errors(channel.errors, errors)
        if len(chain) > 1:
            self.warps += _judged(where, chain, found)

    def _unusable(
        self, ref: ActionRef, declaration: Declaration | None, errors: set[str], where: str
    ) -> None:
        """A name in a chain that declares nothing (SDL302) or no action (SDL421)."""
        span = ref.span
        if declaration is None:
            suggestion = self._action_names().closest(ref.name)
            hint = phrase(suggestion)
            if suggestion is not None:
                # The action this typo meant is not "unused" (no SDL420 cascade).
                self.doc.mentioned.add(suggestion)
            self.sink.add("SDL302", span_start(span), span_end(span), name=ref.name, hint=hint, where=where)
            errors.add("SDL302")
            return
        self.doc.mentioned.add(ref.name)
        self.sink.add(
            "SDL421",
            span_start(span),
            span_end(span),
            name=ref.name,
            kind=declaration.kind,
            where=where,
        )
        errors.add("SDL421")

    def _base(
        self, ref: ActionRef, action: ParameterCurve | MotionCurve | Scalar, errors: set[str], where: str
    ) -> None:
        if isinstance(action, MotionCurve):
            if ref.axis is None:
                self.sink.add("SDL409", span_start(ref.span), span_end(ref.span), name=ref.name, where=where)
                errors.add("SDL409")
            else:
                self._axis(ref, errors, where)
        elif ref.axis is not None:
            self._no_axis(ref, action.kind, errors, where)

    def _axis(self, ref: ActionRef, errors: set[str], where: str) -> None:
        axis, span = ref.axis, ref.axis_span
        assert axis is not None and span is not None
        if axis in _AXES:
            return
        if axis in ("x", "y", "z"):
            self.sink.add(
                "SDL411",
                span_start(span),
                span_end(span),
                variant="lower",
                severity=Severity.WARNING,
                axis=axis,
                upper=axis.upper(),
                where=where,
            )
            ref.axis = axis.upper()
            return
        self.sink.add("SDL411", span_start(span), span_end(span), axis=axis, where=where)
        errors.add("SDL411")

    def _no_axis(self, ref: ActionRef, kind: str, errors: set[str], where: str) -> None:
        span = ref.span if ref.axis_span is None else ref.axis_span
        self.sink.add("SDL410", span_start(span), span_end(span), name=ref.name, kind=kind, where=where)
        errors.add("SDL410")

    def _warp(
        self, ref: ActionRef, action: ParameterCurve | MotionCurve | Scalar, errors: set[str], where: str
    ) -> None:
        span = ref.span
        if isinstance(action, MotionCurve):
            self.sink.add("SDL412", span_start(span), span_end(span), name=ref.name, where=where)
            errors.add("SDL412")
            return
        if ref.axis is not None:
            self._no_axis(ref, action.kind, errors, where)
        if isinstance(action, Scalar):
            value = "an unknown time" if action.value is None else f"{action.value:g}"
            self.sink.add("SDL414", span_start(span), span_end(span), name=ref.name, value=value, where=where)

    def _action_names(self) -> Vocabulary:
        """The actions the file sees, indexed once for all the names it misspells: its own, and
        the first ``MANY`` it includes (every file of a long chain sees all below it)."""
        if self._actions is None:
            doc = self.doc
            own = (n for n, d in doc.declarations.items() if isinstance(d, _ACTIONS))
            included = (n for n, d in doc.included.items() if isinstance(d, _ACTIONS))
            self._actions = Vocabulary(itertools.chain(own, itertools.islice(included, MANY)))
        return self._actions


def report_backwards_warps(doc: Document, sink: DiagnosticSink, low: float, high: float) -> None:
    """SDL413 for every time warp that decreases somewhere in ``[low, high]``.

    Validation checks the default range; evaluation checks the range it samples. The warp that
    feeds a motion path directly yields a percentage of arc length, not a time: it may go down
    (the object moves back along the path) without running time backwards, so only the warps
    below it are checked.
    """
    handles = [(h.id, c) for h in doc.ik for c in h.channels]
    channels = handles + [(n.id, c) for n in doc.bodies() for c in n.channels]
    warps: list[_Warp] = []
    for where, channel in channels:
        chain = channel.action.chain()
        warps += _judged(where, chain, [doc.find(r.name) for r in chain])
    _report_warps(sink, warps, low, high)


#: A warp SDL413 judges: the node or handle of its channel, where it is named, what it names.
_Warp: TypeAlias = tuple[str, ActionRef, ParameterCurve]


def _judged(where: str, chain: list[ActionRef], found: list[Declaration | None]) -> list[_Warp]:
    """The warps of a chain (``found``: what each of its names declares) that SDL413 judges:
    sound parameter curves, below the first warp of a motion path (which yields a percentage of
    arc length, not a time)."""
    first = 2 if isinstance(found[0], MotionCurve) else 1
    if len(chain) <= first:
        return []
    return [
        (where, ref, warp)
        for ref, warp in zip(chain[first:], found[first:], strict=True)
        if isinstance(warp, ParameterCurve) and not warp.errors
    ]


def _report_warps(sink: DiagnosticSink, warps: list[_Warp], low: float, high: float) -> None:
    for where, ref, warp in warps:
        interval = backwards_interval(warp, low, high)
        if interval is not None:
            start, end = interval
            sink.add(
                "SDL413",
                span_start(ref.span),
                span_end(ref.span),
                name=ref.name,
                first=f"{start:g}",
                last=f"{end:g}",
                where=where,
            )


def _hint(word: str, names: Sequence[str]) -> Hint:
    """A did-you-mean among item-type names, made only if its diagnostic is listed."""
    return functools.partial(did_you_mean, word, names, key=channel_key)


def _shown_arguments(arguments: list[str | float]) -> str:
    """The arguments as a message quotes them (the first five), empty for none."""
    shown = ", ".join(a if isinstance(a, str) else f"{a:g}" for a in arguments[:5])
    return shown + (", ..." if len(arguments) > 5 else "")
