"""JSON text straight from the core's objects, for the lists of a document that grow with the file.

Hierarchy nodes, channels, declarations (curves, actions, triples, skipped declarations),
parameter-curve vertices and CVs are written here, each item as the compact JSON its model
(``models``) would give, with the fields in the model's order; ``build`` keeps them as
``Written`` lists. One string per item and no object in between: the hierarchy of a 16 MiB file
may hold five million nodes, and a file of ``x;`` lines five million skipped declarations (as
models, 600 bytes of memory per byte of the file). ``tests/test_documents.py`` holds every item
to its model.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from json.encoder import encode_basestring

import numpy as np
from pydantic_core import to_json

from ..sdl.diagnostics import SourceMap
from ..sdl.model import (
    Body,
    Channel,
    Curve,
    Hierarchy,
    MotionCurve,
    ParameterCurve,
    Reference,
    Scalar,
    Tangent,
    Triple,
)
from ..sdl.offsets import Span, span_bounds
from ..sdl.skipped import Skipped, SkippedList
from ..sdl.slopes import FEW_PAIRS, slope

__all__ = [
    "action_text",
    "channel_text",
    "curve_text",
    "cv_texts",
    "node_batches",
    "node_text",
    "node_texts",
    "skipped_texts",
    "triple_text",
    "vertex_texts",
]

#: A tangent type as its JSON string (``TAN_IN_OUT`` is reported as ``TAN_INOUT``); -1 is unknown.
_TANGENT_WORDS = {t.value: f'"TAN_{t.name}"' for t in Tangent} | {-1: "null"}


def _string(value: str | None) -> str:
    return "null" if value is None else encode_basestring(value)


def _number(value: float) -> str:
    """Full precision (``repr``); JSON has no NaN or infinity, so those are ``null``."""
    return repr(float(value)) if math.isfinite(value) else "null"


def _strings(values: Sequence[str]) -> str:
    return "[" + ",".join(map(encode_basestring, values)) + "]"


def _argument(value: str | float) -> str:
    return encode_basestring(value) if isinstance(value, str) else _number(value)


def _value(value: object) -> str:
    """A number or a list of numbers as pydantic writes it (its spelling; not finite is null)."""
    return to_json(value, inf_nan_mode="null").decode()


def curve_text(curve: Curve, length: float | None) -> str:
    """A ``CurveModel``, with its arc length (None when not measured)."""
    domain = curve.domain() if not curve.errors else None
    return (
        f'{{"name":{encode_basestring(curve.name)},"degree":{_value(curve.degree)},'
        f'"knots":{_value(curve.knots.tolist())},"cvs":[{",".join(cv_texts(curve))}],'
        f'"domain":{_value(None if domain is None else list(domain))},"length":{_value(length)},'
        f'"errors":{_strings(sorted(curve.errors))}}}'
    )


def action_text(action: ParameterCurve | MotionCurve | Scalar, vertices: bool = True) -> str:
    """A ``ParameterCurveModel`` (its vertices left out unless ``vertices``), ``MotionCurveModel``
    or ``ScalarModel``."""
    name, errors = encode_basestring(action.name), _strings(sorted(action.errors))
    if isinstance(action, Scalar):
        return f'{{"kind":"scalar","name":{name},"value":{_value(action.value)},"errors":{errors}}}'
    ends = f'"pre":"PRE_{action.pre.name}","post":"POST_{action.post.name}"'
    if isinstance(action, MotionCurve):
        curve = _string(action.curve)
        return f'{{"kind":"motion_curve","name":{name},"curve":{curve},{ends},"errors":{errors}}}'
    listed = ",".join(vertex_texts(action)) if vertices else ""
    return f'{{"kind":"parameter_curve","name":{name},{ends},"vertices":[{listed}],"errors":{errors}}}'


def triple_text(triple: Triple) -> str:
    """A ``TripleModel``."""
    value = None if triple.value is None else list(triple.value)
    return f'{{"name":{encode_basestring(triple.name)},"value":{_value(value)}}}'


def skipped_texts(skipped: Sequence[Skipped], text: str, source: SourceMap) -> Iterator[str]:
    """Every ``SkippedModel`` of ``skipped`` (their text is ``text``'s over their spans), the
    positions found a block at a time (one search each was most of the cost)."""
    for first in range(0, len(skipped), _BLOCK):
        keywords, names, spans = _skipped_fields(skipped, first, first + _BLOCK)
        starts, ends = span_bounds(spans)
        lines, columns = source.positions(np.concatenate((starts, ends)))
        count = len(spans)
        for keyword, name, start, end, start_line, start_column, end_line, end_column in zip(
            keywords,
            names,
            starts.tolist(),
            ends.tolist(),
            lines[:count].tolist(),
            columns[:count].tolist(),
            lines[count:].tolist(),
            columns[count:].tolist(),
            strict=True,
        ):
            yield (
                f'{{"keyword":{encode_basestring(keyword)},"name":{_string(name)},'
                f'"text":{encode_basestring(text[start:end])},"range":{{'
                f'"start":{{"line":{start_line},"column":{start_column},"offset":{start}}},'
                f'"end":{{"line":{end_line},"column":{end_column},"offset":{end}}}}}}}'
            )


#: Skipped declarations whose positions are found at once.
_BLOCK = 4096


def _skipped_fields(
    skipped: Sequence[Skipped], start: int, stop: int
) -> tuple[list[str], list[str | None], list[Span]]:
    """Keywords, names and spans of ``skipped[start:stop]``: a document's list gives them from
    its columns (making a ``Skipped`` each was a third of the cost of a file of ``x;`` lines)."""
    if isinstance(skipped, SkippedList):
        return skipped.fields(start, stop)
    block = skipped[start:stop]
    return [s.keyword for s in block], [s.name for s in block], [s.span for s in block]


def channel_text(channel: Channel) -> str:
    """A ``ChannelModel``: the action with its warps flattened in document order."""
    base, *warps = channel.action.chain()
    listed = ",".join(f'{{"name":{encode_basestring(w.name)},"axis":{_string(w.axis)}}}' for w in warps)
    return (
        f'{{"channel":{encode_basestring(channel.name)},'
        f'"action":{{"name":{encode_basestring(base.name)},"axis":{_string(base.axis)},"warps":[{listed}]}},'
        f'"errors":{_strings(sorted(channel.errors))}}}'
    )


def node_texts(hierarchy: Hierarchy) -> Iterator[str]:
    """Every node of ``hierarchy`` as a ``NodeModel``, in document (pre-)order."""
    for own, parent, depth, count, body in hierarchy.rows():
        yield node_text(own, parent, depth, count, body)


_DOTTED = [f".{index}" for index in range(256)]


def node_batches(hierarchy: Hierarchy, items: int, characters: int) -> Iterator[str]:
    """``node_texts`` joined by commas, up to ``items`` nodes or about ``characters`` characters
    at a time. Each node is a list of pieces joined once with its batch, so an id (1,800
    characters at depth 900, spelled as id, as parent and in its parent's children) is copied
    once into the batch, not again into a node's text first. The rows are walked here as
    ``Hierarchy.rows`` walks them (a tuple a node costs as much as the rest of the writing)."""
    sizes, bodies = hierarchy.sizes, hierarchy.bodies
    pieces: list[str] = []
    add, extend = pieces.append, pieces.extend
    ids: list[str] = []
    ends: list[int] = []
    following = [0]
    #: What follows a placeholder's parent, by depth.
    middles: list[str] = []
    size = in_batch = 0
    for row in range(len(sizes)):
        while ends and row >= ends[-1]:
            ends.pop()
            ids.pop()
            following.pop()
        index = following[-1]
        following[-1] = index + 1
        depth = len(ids)
        if depth:
            up = ids[-1]
            own = up + (_DOTTED[index] if index < 256 else f".{index}")
            parent: str | None = up
        else:
            parent = None
            own = str(index)
        width = sizes[row]
        count = 0
        if width > 1:
            end = row + width
            child = row + 1
            while child < end:
                count += 1
                child += sizes[child]
            ids.append(own)
            ends.append(end)
            following.append(0)
        body = bodies.get(row) if bodies else None
        if body is not None:
            text = node_text(own, parent, depth, count, body)
            extend(("," if in_batch else "", text))
            size += len(text)
        else:
            while len(middles) <= depth:
                middles.append(
                    f'"depth":{len(middles)},"item_type":null,"arguments":[],"name":null,"channels":[],"children":['
                )
            if parent is None:
                extend(("," if in_batch else "", '{"id":"', own, '","parent":null,', middles[depth]))
            else:
                extend(
                    ("," if in_batch else "", '{"id":"', own, '","parent":"', parent, '",', middles[depth])
                )
            if count == 1:
                extend(('"', own, '.0"]}'))
            elif count:
                add('"')
                for k in range(count - 1):
                    extend((own, f'.{k}","'))
                extend((own, f'.{count - 1}"]}}'))
            else:
                add("]}")
            size += (2 + count) * len(own) + 8 * count + 120
        in_batch += 1
        if in_batch == items or size >= characters:
            yield "".join(pieces)
            pieces.clear()
            size = in_batch = 0
    if pieces:
        yield "".join(pieces)


def node_text(own: str, parent: str | None, depth: int, count: int, body: Body | None) -> str:
    """One node (a ``Hierarchy.row``): a node id is digits and dots, quoted as it is."""
    children = ",".join([f'"{own}.{k}"' for k in range(count)]) if count else ""
    up = "null" if parent is None else f'"{parent}"'
    if body is None:
        return (
            f'{{"id":"{own}","parent":{up},"depth":{depth},"item_type":null,"arguments":[],"name":null,'
            f'"channels":[],"children":[{children}]}}'
        )
    arguments = ",".join(map(_argument, body.arguments)) if body.arguments else ""
    channels = ",".join(map(channel_text, body.channels)) if body.channels else ""
    return (
        f'{{"id":"{own}","parent":{up},"depth":{depth},"item_type":{_string(body.item_type)},'
        f'"arguments":[{arguments}],"name":{_string(body.name)},"channels":[{channels}],'
        f'"children":[{children}]}}'
    )


#: A vertex and a CV, with the places of their pieces of text.
_VERTEX = (
    '{"time":%s,"value":%s,"in":{"type":%s,"x":%s,"y":%s,"slope":%s},'
    '"out":{"type":%s,"x":%s,"y":%s,"slope":%s},"name":%s}'
)
_CV = '{"x":%s,"y":%s,"z":%s,"w":%s,"name":%s}'


#: Rows of numbers few enough that a copy more costs less than ``column_stack``'s calls.
_FEW_ROWS = 64


def _number_columns(columns: Sequence[np.ndarray]) -> list[list[str]]:
    """Each column of numbers as its JSON texts, written by pydantic's serializer (the one
    that writes the models, so the spelling is theirs; not finite is ``null``) in one call for
    them all: no Python code runs per number."""
    if len(columns[0]) <= _FEW_ROWS:  # a third of ``column_stack``'s cost, a copy more
        rows = np.array(columns, dtype=np.float64).T
    else:
        rows = np.column_stack(columns).astype(np.float64, copy=False)
    if not rows.size:
        return [[] for _ in columns]
    words = to_json(rows.ravel().tolist(), inf_nan_mode="null").decode()[1:-1].split(",")
    width = len(columns)
    return [words[k::width] for k in range(width)]


def vertex_texts(curve: ParameterCurve) -> Iterator[str]:
    """Every vertex of ``curve`` as a ``VertexModel``, with the slopes the core gives: the
    numbers written at once, each vertex a ``%`` of its pieces (no Python code per item)."""
    return _few_vertex_texts(curve) if len(curve.numbers) <= FEW_PAIRS else _vertex_columns_texts(curve)


def _vertex_columns_texts(curve: ParameterCurve) -> Iterator[str]:
    """``vertex_texts`` of any curve, a column at a time."""
    in_slopes, out_slopes = curve.tangent_slopes(keep=False)
    ins, outs = curve.in_tangents, curve.out_tangents
    time, value, ix, iy, islope, ox, oy, oslope = _number_columns(
        (curve.times, curve.values, ins[:, 0], ins[:, 1], in_slopes, outs[:, 0], outs[:, 1], out_slopes)
    )
    in_types = map(_TANGENT_WORDS.__getitem__, curve.in_types.tolist())
    out_types = map(_TANGENT_WORDS.__getitem__, curve.out_types.tolist())
    names = _names(curve.references, len(time))
    pieces = zip(time, value, in_types, ix, iy, islope, out_types, ox, oy, oslope, names, strict=True)
    return map(_VERTEX.__mod__, pieces)


def _few_vertex_texts(curve: ParameterCurve) -> Iterator[str]:
    """``vertex_texts`` of a curve of a few vertices (or none), from its rows as Python floats:
    the slopes are ``slope``'s, as the core's are for so few pairs (``slopes``), and the numbers
    still written by pydantic in one call. The columns, slopes and arrays of the general way
    were 20 µs a one-vertex curve, most of the JSON of a file of them."""
    rows = curve.numbers.tolist()
    if not rows:
        return iter(())
    flat: list[float] = []
    for time, value, in_x, in_y, out_x, out_y in rows:
        flat += (time, value, in_x, in_y, slope(in_x, in_y), out_x, out_y, slope(out_x, out_y))
    words = to_json(flat, inf_nan_mode="null").decode()[1:-1].split(",")
    names = _names(curve.references, len(rows))
    texts = []
    for k, ((in_type, out_type), name) in enumerate(zip(curve.words.tolist(), names, strict=True)):
        time, value, in_x, in_y, in_slope, out_x, out_y, out_slope = words[8 * k : 8 * k + 8]
        pieces = (
            *(time, value, _TANGENT_WORDS[in_type], in_x, in_y, in_slope),
            *(_TANGENT_WORDS[out_type], out_x, out_y, out_slope, name),
        )
        texts.append(_VERTEX % pieces)
    return iter(texts)


def cv_texts(curve: Curve) -> Iterator[str]:
    """Every row ``(x, y, z, w)`` of a curve's CVs as a ``CVModel``, as ``vertex_texts``."""
    cvs = curve.cvs.reshape(-1, 4)
    x, y, z, w = _number_columns((cvs[:, 0], cvs[:, 1], cvs[:, 2], cvs[:, 3]))
    return map(_CV.__mod__, zip(x, y, z, w, _names(curve.references, len(x)), strict=True))


def _names(references: Sequence[Reference], count: int) -> list[str]:
    """The JSON name of each of ``count`` items: ``null`` but for those written by name."""
    names = ["null"] * count
    for reference in references:
        if 0 <= reference.index < count:
            names[reference.index] = encode_basestring(reference.name)
    return names
