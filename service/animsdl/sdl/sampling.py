"""Samples: which times, which channels, and their values in bounded chunks (service §1).

``prepare`` turns a read file and a ``SampleRequest`` into a ``SampleRun``; writers then pull
the values chunk by chunk (``CHUNK`` times at a time), so that even ten million samples never
hold more than a few chunks of intermediate arrays. A request that cannot be sampled (no times,
a zero step, an end before the start, a NaN, an unknown node) raises ``SamplingError`` with a
message meant for the person who sent it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from .checks.item_types import channel_key
from .checks.scene import report_backwards_warps
from .diagnostics import Diagnostic, DiagnosticSink
from .evaluate.channels import ChannelRef, Evaluator, channels_in_order
from .evaluate.ranges import default_range
from .model import FloatArray, ParameterCurve
from .reading import Result

__all__ = [
    "CHUNK",
    "SampleRequest",
    "SampleRun",
    "SamplingError",
    "TooManySamples",
    "parse_times",
    "prepare",
    "sample_times",
]

#: Times evaluated at once.
CHUNK = 1 << 18
#: More times than this is not a request anyone means (the service caps far lower).
MAX_TIMES = 100_000_000
#: Tolerance, in steps, for the end of a range to count as on the grid.
_ON_GRID = 1e-9


class SamplingError(ValueError):
    """A sampling request that cannot be carried out."""


@dataclass(frozen=True, slots=True)
class SampleRequest:
    times: tuple[float, ...] | None = None
    start: float | None = None
    end: float | None = None
    step: float | None = None
    count: int | None = None
    nodes: tuple[str, ...] = ()
    channels: tuple[str, ...] = ()
    actions: bool = False


def parse_times(text: str) -> tuple[float, ...]:
    """Explicit times as the CLI and the API take them: ``1,2.5,7`` (empty parts ignored)."""
    try:
        return tuple(float(part) for part in text.split(",") if part.strip())
    except ValueError as error:
        raise SamplingError(f"times must be comma-separated numbers, not {text!r}") from error


def _finite(name: str, value: float | None) -> float | None:
    if value is not None and not math.isfinite(value):
        raise SamplingError(f"{name} must be a finite number, not {value}")
    return value


class TooManySamples(SamplingError):
    """More samples asked than the caller allows; ``limit`` is that allowance.

    Samples are times × columns (channels and actions), and at least the times: a request that
    selects no channel still makes and writes every time (more times than the limit are refused
    as such, before the columns are counted).
    """

    def __init__(self, times: int, columns: int, limit: int) -> None:
        super().__init__(
            f"{times} times x {columns} channels = {times * columns} samples is over the limit of {limit}"
        )
        self.times = times
        self.columns = columns
        self.limit = limit


def sample_times(
    request: SampleRequest, default: tuple[float, float], max_times: int = MAX_TIMES
) -> tuple[FloatArray, bool]:
    """The times to sample and whether they are sorted.

    Explicit times, or ``start``/``end`` with ``step`` (the end included when it is on the grid
    within 1e-9 of a step) or ``count`` points; a missing start or end comes from ``default``
    (the file's default range), a missing step is 1. More than ``max_times`` times is refused
    before any is made, so that a caller's limit also bounds the memory of a request.
    """
    return _plan_times(request, default, max_times).make()


@dataclass(frozen=True, slots=True)
class _Times:
    """How many times a request asks for, and how to make them (once the number is allowed)."""

    count: int
    make: Callable[[], tuple[FloatArray, bool]]


def _plan_times(request: SampleRequest, default: tuple[float, float], max_times: int) -> _Times:
    ranged = any(v is not None for v in (request.start, request.end, request.step, request.count))
    if request.times is not None:
        if ranged:
            raise SamplingError("give either times or a range (start, end, step or count), not both")
        if len(request.times) == 0:
            raise SamplingError("times is empty: give at least one time")
        if len(request.times) > max_times:
            raise SamplingError(f"{len(request.times)} times is more than {max_times}")
        if not all(math.isfinite(t) for t in request.times):
            raise SamplingError("every time must be a finite number")
        given = request.times
        return _Times(len(given), lambda: _explicit(given))
    start = _finite("start", request.start)
    end = _finite("end", request.end)
    step = _finite("step", request.step)
    start = default[0] if start is None else start
    end = default[1] if end is None else end
    if end < start:
        raise SamplingError(f"end ({end:g}) is before start ({start:g})")
    if request.count is not None:
        if step is not None:
            raise SamplingError("give step or count, not both")
        if request.count < 1:
            raise SamplingError(f"count must be at least 1, not {request.count}")
        if request.count > max_times:
            raise SamplingError(f"count {request.count} is more than {max_times} times")
        count = request.count
        return _Times(count, lambda: (np.linspace(start, end, count), True))
    step = 1.0 if step is None else step
    if step <= 0:
        raise SamplingError(f"step must be positive, not {step:g}")
    steps = (end - start) / step
    if not math.isfinite(steps) or steps + 1 > max_times:
        raise SamplingError(f"a step of {step:g} from {start:g} to {end:g} is more than {max_times} times")
    count = math.floor(steps + _ON_GRID) + 1
    first, spacing = start, step
    return _Times(count, lambda: (first + spacing * np.arange(count, dtype=np.float64), True))


def _explicit(given: tuple[float, ...]) -> tuple[FloatArray, bool]:
    times = np.array(given, dtype=np.float64)
    return times, bool(np.all(times[1:] >= times[:-1]))


@dataclass(slots=True)
class SampleRun:
    """Everything needed to write samples: times, columns, and how to compute them."""

    path: str
    times: FloatArray
    ordered: bool
    channels: list[ChannelRef]
    actions: list[ParameterCurve]
    diagnostics: list[Diagnostic]
    evaluator: Evaluator | None = None
    chunk: int = CHUNK
    _spans: list[tuple[int, int]] = field(default_factory=list)

    @property
    def count(self) -> int:
        """Samples asked for: times × (channels + actions), and at least the times."""
        return len(self.times) * max(1, len(self.channels) + len(self.actions))

    def chunks(self) -> list[tuple[int, int]]:
        if not self._spans:
            n = len(self.times)
            self._spans = [(i, min(i + self.chunk, n)) for i in range(0, n, self.chunk)]
        return self._spans

    def channel_values(self, ref: ChannelRef) -> Iterator[FloatArray] | None:
        """The channel's values chunk by chunk, or None when it cannot be evaluated."""
        if ref.channel.errors or self.evaluator is None:
            return None
        return self._channel_chunks(ref, self.evaluator)

    def _channel_chunks(self, ref: ChannelRef, evaluator: Evaluator) -> Iterator[FloatArray]:
        for a, b in self.chunks():
            values = evaluator.channel(ref.channel, self.times[a:b], ordered=self.ordered)
            assert values is not None
            yield values

    def action_values(self, curve: ParameterCurve) -> Iterator[FloatArray] | None:
        """A parameter curve's own values chunk by chunk, or None when it is broken."""
        if curve.errors or self.evaluator is None:
            return None
        evaluator = self.evaluator
        return (
            evaluator.parameter_curve(curve.name, self.times[a:b], ordered=self.ordered)
            for a, b in self.chunks()
        )


def prepare(
    result: Result,
    request: SampleRequest,
    *,
    chunk: int = CHUNK,
    max_times: int = MAX_TIMES,
    max_samples: int | None = None,
) -> SampleRun:
    """Resolve a request against a read file (raises ``SamplingError``).

    ``max_samples`` bounds times × columns (``TooManySamples``); like ``max_times`` it is
    applied before any time is made, so a refused request allocates nothing.
    """
    doc = result.document
    default = default_range(doc) if doc is not None else (0.0, 100.0)
    plan = _plan_times(request, default, max_times if max_samples is None else min(max_times, max_samples))
    channels: list[ChannelRef] = []
    actions: list[ParameterCurve] = []
    if doc is not None:
        channels = _select(channels_in_order(doc), request.nodes, request.channels)
        if request.actions:
            actions = [d for d in doc.declarations.values() if isinstance(d, ParameterCurve)]
    columns = len(channels) + len(actions)
    if max_samples is not None and plan.count * max(1, columns) > max_samples:
        raise TooManySamples(plan.count, columns, max_samples)
    times, ordered = plan.make()
    if doc is None:
        return SampleRun(result.path, times, ordered, [], [], list(result.diagnostics), None, chunk)
    # SDL413 depends on the range: it is judged on the times sampled, not on the default range.
    sink = DiagnosticSink()
    report_backwards_warps(doc, sink, float(times.min()), float(times.max()))
    diagnostics = sorted(
        [d for d in result.diagnostics if d.code != "SDL413"] + sink.items,
        key=lambda d: (d.code == "SDL209", d.start, d.end, d.code),
    )
    evaluator = Evaluator(doc, [ref.channel for ref in channels])
    return SampleRun(result.path, times, ordered, channels, actions, diagnostics, evaluator, chunk)


def _select(refs: list[ChannelRef], nodes: Sequence[str], channels: Sequence[str]) -> list[ChannelRef]:
    if nodes:
        known = {r.node for r in refs}
        missing = [n for n in nodes if n not in known]
        if missing:
            listed = ", ".join(sorted(known)[:20]) or "none"
            raise SamplingError(f"no animated node {missing[0]!r} in this file (animated nodes: {listed})")
        refs = [r for r in refs if r.node in nodes]
    if channels:
        wanted = {channel_key(c) for c in channels}
        found = {channel_key(r.channel.name) for r in refs} & wanted
        if found != wanted:
            unknown = next(c for c in channels if channel_key(c) not in found)
            raise SamplingError(f"no channel {unknown!r} among the selected nodes")
        refs = [r for r in refs if channel_key(r.channel.name) in wanted]
    return refs
