"""SDL text from the core model alone (no source text): what ``bake`` writes, and what any
tool that builds a ``Document`` can save.

The text is in the canonical layout (``layout``: formatting it changes nothing) and reads back
to the same model: every number is written with ``repr``, which reads back to the same double,
vertices and CVs used by name are written by name where the list used them, skipped
declarations as their text. What the model does not keep is not written: comments, the
spelling of ``pc``, directives other than ``#include``, ENVIRONMENT and MODEL sections.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Sequence

import numpy as np

from ..model import (
    ActionRef,
    Body,
    Channel,
    Curve,
    Declaration,
    Document,
    IKHandle,
    Item,
    MotionCurve,
    ParameterCurve,
    Reference,
    Scalar,
    Tangent,
    Triple,
)
from ..offsets import span_start
from ..skipped import Skipped
from ..syntax.reader import SECTION_TITLES
from .layout import INDENT

__all__ = ["write_document"]

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_#.]*")


def write_document(doc: Document) -> str:
    """The SDL text of ``doc``: ``#include`` lines, then DEFINITION (declarations in the order
    they were read), IK and HIERARCHY, each section only when it has something to hold."""
    lines: list[str] = [
        f'#include "{d.target}"' for d in doc.directives if d.name == "include" and d.target is not None
    ]
    declarations = _in_order(doc)
    if declarations:
        if lines:
            lines.append("")
        lines.append("DEFINITION")
        for declaration in declarations:
            lines.extend(_declaration(declaration, doc.text))
    if doc.ik:
        if lines:
            lines.append("")
        lines.append("IK")
        for handle in doc.ik:
            lines.extend(_ik_block(handle))
    if doc.hierarchy.node_count:
        if lines:
            lines.append("")
        lines.append("HIERARCHY")
        lines.extend(_hierarchy(doc))
    return "\n".join(lines) + "\n" if lines else ""


def _in_order(doc: Document) -> list[Declaration]:
    """Declarations and skipped declarations in file order (a skipped one with a name is in
    both lists, written once; ties keep the dictionary's order, for models made in code)."""
    declared = list(doc.declarations.values())
    seen = {id(d) for d in declared}
    declared.extend(s for s in doc.skipped if id(s) not in seen)
    return sorted(declared, key=lambda d: span_start(d.span))


def number(value: float) -> str:
    """A number that reads back to the same double."""
    return repr(float(value))


def _pair(x: float, y: float) -> str:
    return f"({number(x)}, {number(y)})"


def _declaration(d: Declaration, source: str) -> list[str]:
    if isinstance(d, Curve):
        knots = ", ".join(number(k) for k in d.knots)
        head = f"curve {d.name} (degree = {d.degree}, knots = ({knots}), cvs = ("
        return _listed(head, _cv_items(d.cvs, d.references))
    if isinstance(d, ParameterCurve):
        head = f"parameter_curve {d.name} (in = PRE_{d.pre.name}, out = POST_{d.post.name}, cvs = ("
        return _listed(head, _vertex_items(d))
    if isinstance(d, MotionCurve):
        return [f"motion_curve {d.name} ({d.curve}, in = PRE_{d.pre.name}, out = POST_{d.post.name});"]
    if isinstance(d, Scalar):
        return [f"scalar {d.name} = {number(d.value if d.value is not None else math.nan)};"]
    if isinstance(d, Triple):
        x, y, z = d.value if d.value is not None else (math.nan,) * 3
        return [f"triple {d.name} = ({number(x)}, {number(y)}, {number(z)});"]
    if isinstance(d, Item):
        return [f"{d.kind} {d.name} {_item_arguments(d)};"]
    assert isinstance(d, Skipped)
    return [d.text_in(source) + ";"]


def _listed(head: str, items: Iterator[str]) -> list[str]:
    """A declaration with its ``cvs`` list one item per line (``layout``'s form)."""
    written = [INDENT + item for item in items]
    if not written:
        return [head + "));"]
    return [head, *(line + "," for line in written[:-1]), written[-1], "));"]


def _item_arguments(item: Item) -> str:
    n = item.numbers
    if item.kind == "cv":
        return f"(({number(n[0])}, {number(n[1])}, {number(n[2])}), {number(n[3])})"
    words = item.words
    return (
        f"({number(n[0])}, {number(n[1])}, TAN_{Tangent(int(words[0])).name}, {_pair(n[2], n[3])}, "
        f"TAN_{Tangent(int(words[1])).name}, {_pair(n[4], n[5])})"
    )


def _by_index(references: Sequence[Reference]) -> dict[int, str]:
    return {r.index: r.name for r in references}


def _cv_items(cvs: np.ndarray, references: Sequence[Reference]) -> Iterator[str]:
    names = _by_index(references)
    for index, (x, y, z, w) in enumerate(cvs.tolist()):
        name = names.get(index)
        yield name if name is not None else f"cv(({number(x)}, {number(y)}, {number(z)}), {number(w)})"


def _vertex_items(curve: ParameterCurve) -> Iterator[str]:
    names = _by_index(curve.references)
    rows = zip(
        curve.times.tolist(),
        curve.values.tolist(),
        curve.in_types.tolist(),
        curve.in_tangents.tolist(),
        curve.out_types.tolist(),
        curve.out_tangents.tolist(),
        strict=True,
    )
    for index, (t, v, in_type, (ix, iy), out_type, (ox, oy)) in enumerate(rows):
        name = names.get(index)
        if name is not None:
            yield name
            continue
        yield (
            f"parameter_vertex({number(t)}, {number(v)}, TAN_{Tangent(in_type).name}, {_pair(ix, iy)}, "
            f"TAN_{Tangent(out_type).name}, {_pair(ox, oy)})"
        )


def string(text: str) -> str:
    """A string token that reads back to ``text`` (the lexer unescapes ``\\"`` and ``\\\\``)."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _argument(value: str | float) -> str:
    if isinstance(value, str):
        plain = _NAME.fullmatch(value) is not None and value not in SECTION_TITLES
        return value if plain else string(value)
    if math.isfinite(value) and value.is_integer() and abs(value) < 2**53:
        return str(int(value))
    return number(value)


def _type_statement(written: str, arguments: Sequence[str | float]) -> str:
    return f"type {string(written)} ({', '.join(_argument(a) for a in arguments)});"


def _action(ref: ActionRef) -> str:
    text = ref.name if ref.axis is None else f"{ref.name} [{ref.axis}]"
    if ref.warps:
        text += f" ({', '.join(_action(w) for w in ref.warps)})"
    return text


def _channel(channel: Channel) -> str:
    return f"channel {string(channel.written)} ({_action(channel.action)});"


def _ik_block(handle: IKHandle) -> list[str]:
    lines = ["{"]
    if handle.solver is not None:
        lines.append(INDENT + _type_statement(handle.solver, handle.arguments))
    lines.extend(INDENT + _channel(c) for c in handle.channels)
    return [*lines, "}"]


def _body(body: Body, indent: str) -> Iterator[str]:
    if body.item_type_written is not None:
        yield indent + _type_statement(body.item_type_written, body.arguments)
    for channel in body.channels:
        yield indent + _channel(channel)


def _hierarchy(doc: Document) -> Iterator[str]:
    """Every block by depth, in document order: ``{ }`` for a placeholder without children."""
    tree = doc.hierarchy
    sizes, bodies = tree.sizes, tree.bodies
    open_until: list[int] = []
    for row in range(tree.node_count):
        while open_until and row >= open_until[-1]:
            open_until.pop()
            yield INDENT * len(open_until) + "}"
        indent = INDENT * len(open_until)
        body = bodies.get(row)
        if body is None and sizes[row] == 1:
            yield indent + "{ }"
            continue
        yield indent + "{"
        if body is not None:
            yield from _body(body, indent + INDENT)
        open_until.append(row + sizes[row])
    while open_until:
        open_until.pop()
        yield INDENT * len(open_until) + "}"
