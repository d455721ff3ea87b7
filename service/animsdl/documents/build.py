"""Building the documents from the core's results: a field-by-field mapping, no computation.

What a document reports that the file does not say outright (arc lengths, the default range,
curve domains, tangent slopes) is asked of the core; this module only copies it into the models.
The lists that grow with the file (hierarchy nodes, channels, vertices, CVs) are written as JSON
text by ``text`` and kept as ``Written`` lists: a model per item would cost hundreds of bytes per
byte of the file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..sdl.catalogue import RULES, Rule, Severity
from ..sdl.diagnostics import Diagnostic, SourceMap
from ..sdl.evaluate.measures import measure
from ..sdl.model import (
    Curve,
    IKHandle,
    MotionCurve,
    ParameterCurve,
    Scalar,
    Triple,
    span_end,
    span_start,
)
from ..sdl.reading import Result
from .models import (
    ChannelModel,
    CurveModel,
    CVModel,
    DiagnosticModel,
    DocumentModel,
    FileReport,
    IKModel,
    MotionCurveModel,
    NodeModel,
    ParameterCurveModel,
    Position,
    Range,
    RelatedLocation,
    RuleList,
    RuleModel,
    ScalarModel,
    SkippedModel,
    Summary,
    TripleModel,
    ValidationReport,
    VertexModel,
)
from .text import channel_text, cv_texts, node_batches, node_text, node_texts, vertex_texts
from .written import Streamed, Written

__all__ = [
    "all_rules",
    "diagnostic_model",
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


def _position(source: SourceMap, offset: int) -> Position:
    p = source.position(offset)
    return Position.model_construct(_POSITION_FIELDS, line=p.line, column=p.column, offset=p.offset)


def _range(source: SourceMap, start: int, end: int) -> Range:
    first = _position(source, start)
    end_position = first if end == start else _position(source, end)
    return Range.model_construct(_RANGE_FIELDS, start=first, end=end_position)


def diagnostic_model(d: Diagnostic, source: SourceMap) -> DiagnosticModel:
    model = DiagnosticModel.model_construct(
        _DIAGNOSTIC_FIELDS,
        code=d.code,
        severity=d.severity.value,
        message=d.message,
        range=_range(source, d.start, d.end),
        hint=d.hint,
        related=[RelatedLocation(message=r.message, range=_range(source, r.start, r.end)) for r in d.related],
        where=d.where,
        url=rule_url(d.code),
    )
    model._template = (d.variant, d.arguments)
    return model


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
        diagnostics=[diagnostic_model(d, result.source) for d in result.diagnostics],
    )
    report._source = result.source
    return report


def validation_report(results: Sequence[Result]) -> ValidationReport:
    files = [file_report(r) for r in results]
    return ValidationReport(valid=all(f.valid for f in files), files=files)


def _numbers(values: np.ndarray) -> list[float | None]:
    return [v if math.isfinite(v) else None for v in values.tolist()]


def _curve(curve: Curve, length: float | None) -> CurveModel:
    domain = curve.domain() if not curve.errors else None
    return CurveModel(
        name=curve.name,
        degree=curve.degree,
        knots=_numbers(curve.knots),
        cvs=Written(CVModel, cv_texts(curve)),
        domain=list(domain) if domain is not None else None,
        length=length,
        errors=sorted(curve.errors),
    )


def _parameter_curve(curve: ParameterCurve, vertices: bool) -> ParameterCurveModel:
    return ParameterCurveModel(
        name=curve.name,
        pre=f"PRE_{curve.pre.name}",
        post=f"POST_{curve.post.name}",
        vertices=Written(VertexModel, vertex_texts(curve)) if vertices else [],
        errors=sorted(curve.errors),
    )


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
        diagnostics=[diagnostic_model(d, source) for d in result.diagnostics],
    )
    doc = result.document
    if doc is None:
        return base
    measures = measure(doc)
    lengths = measures.lengths
    actions: list[ParameterCurveModel | MotionCurveModel | ScalarModel] = []
    curves: list[CurveModel] = []
    triples: list[TripleModel] = []
    for declaration in doc.declarations.values():
        if isinstance(declaration, Curve):
            curves.append(_curve(declaration, lengths.get(declaration.name)))
        elif isinstance(declaration, ParameterCurve):
            actions.append(_parameter_curve(declaration, vertices))
        elif isinstance(declaration, MotionCurve):
            actions.append(
                MotionCurveModel(
                    name=declaration.name,
                    curve=declaration.curve,
                    pre=f"PRE_{declaration.pre.name}",
                    post=f"POST_{declaration.post.name}",
                    errors=sorted(declaration.errors),
                )
            )
        elif isinstance(declaration, Scalar):
            actions.append(
                ScalarModel(name=declaration.name, value=declaration.value, errors=sorted(declaration.errors))
            )
        elif isinstance(declaration, Triple):
            triples.append(
                TripleModel(
                    name=declaration.name, value=list(declaration.value) if declaration.value else None
                )
            )
    base.curves = curves
    base.actions = actions
    base.triples = triples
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
    base.skipped = [
        SkippedModel(
            keyword=s.keyword,
            name=s.name,
            text=s.text_in(doc.text),
            range=_range(source, span_start(s.span), span_end(s.span)),
        )
        for s in doc.skipped
    ]
    return base
