"""Building the documents from the core's results: a field-by-field mapping, no computation.

What a document reports that the file does not say outright (arc lengths, the default range,
curve domains, tangent slopes) is asked of the core; this module only copies it into the models.
The lists that grow with the file (hierarchy nodes, declarations, channels, vertices, CVs) are
written as JSON text by ``text`` and kept as ``Written`` lists (the hierarchy and the declarations
``Streamed``: written as they are written): a model per item would cost hundreds of bytes per
byte of the file.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar

import numpy as np
from pydantic import BaseModel, TypeAdapter

from ..sdl.catalogue import RULES, Rule, Severity
from ..sdl.diagnostics import Diagnostic, SourceMap
from ..sdl.evaluate.measures import measure
from ..sdl.model import Curve, IKHandle, MotionCurve, ParameterCurve, Scalar, Triple
from ..sdl.reading import Result
from .models import (
    ACTION,
    ChannelModel,
    CurveModel,
    DiagnosticModel,
    DocumentModel,
    FileReport,
    IKModel,
    NodeModel,
    Position,
    Range,
    RelatedLocation,
    RuleList,
    RuleModel,
    SkippedModel,
    Summary,
    TripleModel,
    ValidationReport,
)
from .text import (
    action_text,
    channel_text,
    curve_text,
    node_batches,
    node_text,
    node_texts,
    skipped_texts,
    triple_text,
)
from .written import Streamed, Written

M = TypeVar("M", bound=BaseModel)
T = TypeVar("T")

__all__ = [
    "all_rules",
    "diagnostic_models",
    "document_model",
    "file_report",
    "rule_list",
    "rule_model",
    "rule_url",
    "summary",
    "validation_report",
]


def rule_url(code: str) -> str:
    """The one place a rule's page is named: documents carry it, the page and renderers read it."""
    return f"/rules/{code}"


def rule_model(rule: Rule) -> RuleModel:
    return RuleModel(
        code=rule.code,
        severity=rule.severity.value,
        severities=[s.value for s in rule.all_severities],
        title=rule.title,
        description=rule.description,
        help=rule.help,
        url=rule_url(rule.code),
        messages=dict(rule.messages),
    )


def all_rules() -> list[RuleModel]:
    return [rule_model(rule) for rule in RULES.values()]


def rule_list() -> RuleList:
    return RuleList(rules=all_rules())


#: Every field is given to these models, so each instance can share one set of the fields
#: given instead of making its own: ten thousand listed diagnostics held 14 MB of such sets.
#: A shared set stays right even if a field is assigned later (adding a member it has).
_POSITION_FIELDS = set(Position.model_fields)
_RANGE_FIELDS = set(Range.model_fields)
_DIAGNOSTIC_FIELDS = set(DiagnosticModel.model_fields)
_DIAGNOSTIC_PRIVATE = {name: a.get_default() for name, a in DiagnosticModel.__private_attributes__.items()}


def _trusted(
    cls: type[M], fields: set[str], values: dict[str, Any], private: dict[str, Any] | None = None
) -> M:
    """``cls.model_construct(fields, **values)`` when ``values`` gives every field and ``cls``
    has no aliases nor extra fields: the same object, without the walk over the fields that
    made four such models (a diagnostic, its range, two positions) half the cost of listing
    ten thousand diagnostics. ``tests/test_documents.py`` holds it to ``model_construct``."""
    model = cls.__new__(cls)
    object.__setattr__(model, "__dict__", values)
    object.__setattr__(model, "__pydantic_fields_set__", fields)
    object.__setattr__(model, "__pydantic_extra__", None)
    object.__setattr__(model, "__pydantic_private__", private)
    return model


def _position(line: int, column: int, offset: int) -> Position:
    return _trusted(Position, _POSITION_FIELDS, {"line": line, "column": column, "offset": offset})


def _range(source: SourceMap, start: int, end: int) -> Range:
    first, last = source.position(start), source.position(end)
    return _trusted(
        Range,
        _RANGE_FIELDS,
        {
            "start": _position(first.line, first.column, first.offset),
            "end": _position(last.line, last.column, last.offset),
        },
    )


def diagnostic_models(diagnostics: Sequence[Diagnostic], source: SourceMap) -> list[DiagnosticModel]:
    """The models of ``diagnostics``, their positions found at once (a search each was a sixth
    of the cost of ten thousand)."""
    if not diagnostics:  # most files: no array calls for them
        return []
    offsets = np.array([o for d in diagnostics for o in (d.start, d.end)], dtype=np.int64)
    offsets = np.clip(offsets, 0, len(source.text))  # as ``position`` places them
    lines, columns = source.positions(offsets)
    placed = zip(offsets.tolist(), lines.tolist(), columns.tolist(), strict=True)
    models = []
    for d in diagnostics:
        start, end = (
            _position(line, column, offset) for offset, line, column in (next(placed), next(placed))
        )
        related = [
            RelatedLocation(message=r.message, range=_range(source, r.start, r.end)) for r in d.related
        ]
        values = {
            "code": d.code,
            "severity": d.severity.value,
            "message": d.message,
            "range": _trusted(Range, _RANGE_FIELDS, {"start": start, "end": end}),
            "hint": d.hint,
            "related": related,
            "where": d.where,
            "url": rule_url(d.code),
        }
        private = {**_DIAGNOSTIC_PRIVATE, "_template": (d.variant, d.arguments)}
        models.append(_trusted(DiagnosticModel, _DIAGNOSTIC_FIELDS, values, private))
    return models


def summary(diagnostics: Sequence[Diagnostic], unlisted: Mapping[Severity, int] | None = None) -> Summary:
    """Counts by severity of every diagnostic of a file: those listed and those past the listing
    limit (``unlisted``, which the closing SDL209 only numbers)."""
    counts = {severity.value: n for severity, n in (unlisted or {}).items()}
    for d in diagnostics:
        counts[d.severity.value] = counts.get(d.severity.value, 0) + 1
    return Summary(
        errors=counts.get("error", 0), warnings=counts.get("warning", 0), infos=counts.get("info", 0)
    )


def file_report(result: Result) -> FileReport:
    report = FileReport(
        path=result.path,
        valid=result.valid,
        summary=summary(result.diagnostics, result.unlisted),
        diagnostics=diagnostic_models(result.diagnostics, result.source),
    )
    report._source = result.source
    return report


def validation_report(results: Sequence[Result]) -> ValidationReport:
    files = [file_report(r) for r in results]
    return ValidationReport(valid=all(f.valid for f in files), files=files)


def _ik(handle: IKHandle) -> IKModel:
    return IKModel(
        id=handle.id,
        solver=handle.solver,
        handle=handle.handle,
        root=handle.root,
        end_effector=handle.end_effector,
        channels=Written(ChannelModel, map(channel_text, handle.channels)),
    )


def document_model(result: Result, *, vertices: bool = True) -> DocumentModel:
    """The parse document of one file (with the arc length of every sound curve). Without
    ``vertices`` every parameter curve's list of vertices is empty: most of a big file's model
    is its vertices, and a reader that only needs the hierarchy and channels first (the page,
    to ask for its first plots) gets them in a fraction of the bytes."""
    source = result.source
    base = DocumentModel(
        path=result.path,
        valid=result.valid,
        summary=summary(result.diagnostics, result.unlisted),
        diagnostics=diagnostic_models(result.diagnostics, source),
    )
    doc = result.document
    if doc is None:
        return base
    measures = measure(doc)
    lengths = measures.lengths
    declared = doc.declarations.values()
    curves = [d for d in declared if isinstance(d, Curve)]
    actions = [d for d in declared if isinstance(d, ParameterCurve | MotionCurve | Scalar)]
    triples = [d for d in declared if isinstance(d, Triple)]
    base.curves = _streamed(CurveModel, curves, lambda c: curve_text(c, lengths.get(c.name)))
    base.actions = _streamed(ACTION, actions, lambda a: action_text(a, vertices))
    base.triples = _streamed(TripleModel, triples, triple_text)
    base.ik = [_ik(h) for h in doc.ik]
    tree = doc.hierarchy
    base.hierarchy = Streamed(
        NodeModel,
        tree.node_count,
        lambda: node_texts(tree),
        lambda row: node_text(*tree.row(row)),
        lambda items, characters: node_batches(tree, items, characters),
    )
    base.default_range = list(measures.default_range)
    skipped = doc.skipped
    base.skipped = Streamed(
        SkippedModel,
        len(skipped),
        lambda: skipped_texts(skipped, doc.text, source),
        lambda index: next(skipped_texts(skipped[index : index + 1], doc.text, source)),
    )
    return base


def _streamed(item: type[M] | TypeAdapter[M], objects: Sequence[T], write: Callable[[T], str]) -> Streamed[M]:
    """The models of ``objects`` as a list written when it is written, each by ``write``: the
    declarations of a file of small ones (a ``scalar`` a line, ``x;`` a line) as pydantic
    objects cost 50 to 600 bytes of memory per byte of the file."""
    return Streamed(item, len(objects), lambda: map(write, objects), lambda index: write(objects[index]))
