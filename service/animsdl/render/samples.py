"""Samples as JSON or CSV, written chunk by chunk (service contract §1, "Samples").

``samples_json`` produces the same document as ``samples_model(...).model_dump_json()`` (the
tests hold them to it) but streams it: ten million values are never one string in memory.
Values are written at full double precision; a value that is not finite is ``null`` in JSON
and an empty field in CSV.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator

import numpy as np

from ..documents import ActionSamples, ChannelSamples, SamplesModel, diagnostic_models, to_json
from ..sdl.diagnostics import SourceMap
from ..sdl.model import FloatArray
from ..sdl.sampling import SampleRun

__all__ = ["samples_csv", "samples_json", "samples_model"]

_CSV_ROWS = 8192


def _numbers(values: FloatArray) -> str:
    """Comma-separated full-precision numbers, ``null`` for what is not finite."""
    items = values.tolist()
    if not np.all(np.isfinite(values)):
        return ",".join("null" if not np.isfinite(v) else repr(v) for v in items)
    return ",".join(map(repr, items))


def _array(chunks: Iterable[FloatArray] | None) -> Iterator[str]:
    if chunks is None:
        yield "null"
        return
    yield "["
    first = True
    for chunk in chunks:
        if len(chunk):
            yield ("" if first else ",") + _numbers(chunk)
            first = False
    yield "]"


def samples_json(run: SampleRun, source: SourceMap) -> Iterator[str]:
    yield '{"path":' + json.dumps(run.path) + ',"times":'
    yield from _array(run.times[a:b] for a, b in run.chunks())
    yield ',"channels":['
    for index, ref in enumerate(run.channels):
        head = {"node": ref.node, "name": ref.name, "item_type": ref.item_type, "channel": ref.channel.name}
        yield ("," if index else "") + _open(head)
        yield from _array(run.channel_values(ref))
        yield ',"errors":' + json.dumps(sorted(ref.channel.errors)) + "}"
    yield '],"actions":['
    for index, curve in enumerate(run.actions):
        yield ("," if index else "") + _open({"name": curve.name})
        yield from _array(run.action_values(curve))
        yield ',"errors":' + json.dumps(sorted(curve.errors)) + "}"
    diagnostics = diagnostic_models(run.diagnostics, source)
    yield '],"diagnostics":[' + ",".join(to_json(d) for d in diagnostics) + "]}"


def _open(fields: dict[str, str | None]) -> str:
    """The start of an object with ``fields``, up to its ``"values":``."""
    return "{" + "".join(f"{json.dumps(k)}:{json.dumps(v)}," for k, v in fields.items()) + '"values":'


def samples_csv(run: SampleRun) -> Iterator[str]:
    """A header ``time,<node>/<channel>,...`` (then ``action:<name>`` columns), a row per time."""
    header = [
        "time",
        *(f"{r.node}/{r.channel.name}" for r in run.channels),
        *(f"action:{c.name}" for c in run.actions),
    ]
    yield ",".join(_csv_field(h) for h in header) + "\n"
    columns = [run.channel_values(r) for r in run.channels] + [run.action_values(c) for c in run.actions]
    iterators = [iter(c) if c is not None else None for c in columns]
    for a, b in run.chunks():
        block = [run.times[a:b]] + [
            next(it) if it is not None else np.full(b - a, np.nan) for it in iterators
        ]
        # Text is made a few thousand rows at a time: strings cost far more than floats.
        for start in range(0, b - a, _CSV_ROWS):
            fields = [_fields(column[start : start + _CSV_ROWS]) for column in block]
            yield "".join(",".join(row) + "\n" for row in zip(*fields, strict=True))


def _fields(values: FloatArray) -> list[str]:
    if np.all(np.isfinite(values)):
        return list(map(repr, values.tolist()))
    return ["" if not np.isfinite(v) else repr(v) for v in values.tolist()]


def _csv_field(text: str) -> str:
    if any(c in text for c in ',"\n\r'):
        return '"' + text.replace('"', '""') + '"'
    return text


def samples_model(run: SampleRun, source: SourceMap) -> SamplesModel:
    """The samples as one pydantic document (for small runs and for the tests)."""

    def values(chunks: Iterable[FloatArray] | None) -> list[float | None] | None:
        if chunks is None:
            return None
        return [v if np.isfinite(v) else None for chunk in chunks for v in chunk.tolist()]

    return SamplesModel(
        path=run.path,
        times=run.times.tolist(),
        channels=[
            ChannelSamples(
                node=r.node,
                name=r.name,
                item_type=r.item_type,
                channel=r.channel.name,
                values=values(run.channel_values(r)),
                errors=sorted(r.channel.errors),
            )
            for r in run.channels
        ],
        actions=[
            ActionSamples(name=c.name, values=values(run.action_values(c)), errors=sorted(c.errors))
            for c in run.actions
        ],
        diagnostics=diagnostic_models(run.diagnostics, source),
    )
