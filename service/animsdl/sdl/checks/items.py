"""Vertices and CVs used by name in ``cvs`` lists (reference §3.5), resolved before any check.

The parser leaves a row of NaN and a ``Reference`` for every item written as a name. Here each
name is looked up (declarations of the file, then of the files it includes): a vertex or CV of
the list's kind fills its row, so every later check and the evaluator see the list as if the
item were written in place; anything else leaves the row undefined and the curve unusable
(SDL302 undefined or declared later, SDL342 the wrong kind). The checks of the item's values
then point at its declaration (``ItemSpans.refer``), and a named item no list uses is SDL420.
"""

from __future__ import annotations

from ..codes import with_errors
from ..diagnostics import DiagnosticSink, SourceMap
from ..model import Curve, Document, Item, ParameterCurve, Reference, location
from ..offsets import span_end, span_start
from ..suggest import Vocabulary, phrase
from ..syntax.spans import ItemSpans

__all__ = ["resolve_items"]

_KINDS = {Curve: "cv", ParameterCurve: "parameter_vertex"}
_OWNERS = {Curve: "curve", ParameterCurve: "parameter curve"}


def resolve_items(doc: Document, sink: DiagnosticSink, locator: ItemSpans, source: SourceMap) -> None:
    used = doc.mentioned
    names: dict[str, Vocabulary] = {}
    # For SDL420, once every list has named its items. The declarations are walked in place
    # (nothing here declares): a copy of their pairs was 70 bytes a declaration, a fifth of what
    # a file of named CVs holds.
    declared: list[Item] = []
    for owner in doc.declarations.values():
        if isinstance(owner, Item):
            declared.append(owner)
            continue
        if not isinstance(owner, (Curve, ParameterCurve)) or not owner.references:
            continue
        kind = _KINDS[type(owner)]
        codes: set[str] = set()
        for reference in owner.references:
            # Named is used, found or not: no SDL420 on top of an SDL302 or SDL342 here.
            used.add(reference.name)
            item = _find(doc, owner, reference, kind, sink, source, names, codes)
            if item is None:
                continue
            _fill(owner, reference.index, item)
            codes |= item.errors
            assert owner.cvs_span is not None
            here = doc.declarations.get(item.name) is item
            locator.refer(owner.cvs_span, reference.index, item.literal_span if here else reference.span)
        if codes:
            owner.errors = with_errors(owner.errors, codes)
    if declared and (doc.hierarchy or doc.ik):
        for declaration in declared:
            name = declaration.name
            if name not in used:
                span = declaration.name_span
                where = location(declaration)
                sink.add(
                    "SDL420",
                    span_start(span),
                    span_end(span),
                    variant="item",
                    kind=declaration.kind,
                    name=name,
                    where=where,
                )


def _find(
    doc: Document,
    owner: Curve | ParameterCurve,
    reference: Reference,
    kind: str,
    sink: DiagnosticSink,
    source: SourceMap,
    names: dict[str, Vocabulary],
    codes: set[str],
) -> Item | None:
    """The item ``reference`` names, or None after reporting why there is none."""
    span = reference.span
    where = location(owner)
    target = doc.find(reference.name)
    if target is None:
        hint = None if sink.full else phrase(_names(doc, kind, names).closest(reference.name))
        sink.add("SDL302", span_start(span), span_end(span), name=reference.name, hint=hint, where=where)
        codes.add("SDL302")
    elif not isinstance(target, Item) or target.kind != kind:
        sink.add(
            "SDL342",
            span_start(span),
            span_end(span),
            name=reference.name,
            kind=target.kind,
            expected=kind,
            owner=_OWNERS[type(owner)],
            where=where,
        )
        codes.add("SDL342")
    elif doc.declarations.get(target.name) is target and span_start(target.name_span) > span_start(span):
        line = source.position(span_start(target.name_span)).line
        sink.add(
            "SDL302",
            span_start(span),
            span_end(span),
            variant="later",
            name=reference.name,
            line=line,
            where=where,
        )
        codes.add("SDL302")
    else:
        return target
    return None


def _names(doc: Document, kind: str, cache: dict[str, Vocabulary]) -> Vocabulary:
    """The names of this file's items of ``kind``, for a did-you-mean (made once per kind)."""
    found = cache.get(kind)
    if found is None:
        found = cache[kind] = Vocabulary(
            n for n, d in doc.declarations.items() if isinstance(d, Item) and d.kind == kind
        )
    return found


def _fill(owner: Curve | ParameterCurve, row: int, item: Item) -> None:
    """Write the item's values into row ``row`` of the owner's list, as if written in place."""
    numbers, words = item.numbers, item.words
    if isinstance(owner, Curve):
        if len(numbers) == owner.cvs.shape[1]:  # else it broke off, reported there
            owner.cvs[row] = numbers
        return
    if len(numbers) != 6 or len(words) != 2:
        return  # its declaration broke off (reported there): the row stays undefined
    owner.numbers[row], owner.words[row] = numbers, words
