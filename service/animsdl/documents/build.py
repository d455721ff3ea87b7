"""Building the documents from the core's results: a field-by-field mapping, no computation.

What a document reports that the file does not say outright (arc lengths, the default range,
curve domains, tangent slopes) is asked of the core; this module only copies it into the models.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence

import numpy as np

from ..sdl.catalogue import RULES, Rule, Severity
from ..sdl.diagnostics import Diagnostic, SourceMap
from ..sdl.evaluate.measures import measure
from ..sdl.model import (
    ActionRef,
    Channel,
    Curve,
    Document,
    IKHandle,
    MotionCurve,
    Node,
    ParameterCurve,
    Scalar,
    Tangent,
    Triple,
)
from ..sdl.reading import Result
from .models import (
    ActionRefModel,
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
    TangentModel,
    TripleModel,
    ValidationReport,
    VertexModel,
)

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


def _position(source: SourceMap, offset: int) -> Position:
    p = source.position(offset)
    return Position.model_construct(line=p.line, column=p.column, offset=p.offset)


def _range(source: SourceMap, start: int, end: int) -> Range:
    first = _position(source, start)
    return Range.model_construct(start=first, end=first if end == start else _position(source, end))


def diagnostic_model(d: Diagnostic, source: SourceMap) -> DiagnosticModel:
    return DiagnosticModel.model_construct(
        code=d.code,
        severity=d.severity.value,
        message=d.message,
        range=_range(source, d.start, d.end),
        hint=d.hint,
        related=[RelatedLocation(message=r.message, range=_range(source, r.start, r.end)) for r in d.related],
        where=d.where,
        url=rule_url(d.code),
    )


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
    return FileReport(
        path=result.path,
        valid=result.valid,
        summary=summary(result.diagnostics, result.unlisted),
        diagnostics=[diagnostic_model(d, result.source) for d in result.diagnostics],
    )


def validation_report(results: Sequence[Result]) -> ValidationReport:
    files = [file_report(r) for r in results]
    return ValidationReport(valid=all(f.valid for f in files), files=files)


def _number(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _numbers(values: np.ndarray) -> list[float | None]:
    return [v if math.isfinite(v) else None for v in values.tolist()]


def _curve(curve: Curve, length: float | None) -> CurveModel:
    domain = curve.domain() if not curve.errors else None
    return CurveModel(
        name=curve.name,
        degree=curve.degree,
        knots=_numbers(curve.knots),
        cvs=[CVModel.model_construct(x=x, y=y, z=z, w=w) for x, y, z, w in _rows(curve.cvs)],
        domain=list(domain) if domain is not None else None,
        length=length,
        errors=sorted(curve.errors),
    )


def _rows(array: np.ndarray) -> Iterator[list[float | None]]:
    for row in array.tolist():
        yield [v if math.isfinite(v) else None for v in row]


def _tangent_word(kind: int) -> str | None:
    return f"TAN_{Tangent(kind).name}" if kind >= 0 else None


def _parameter_curve(curve: ParameterCurve) -> ParameterCurveModel:
    in_slopes, out_slopes = (a.tolist() for a in curve.tangent_slopes())
    vertices = []
    rows = zip(
        curve.times.tolist(),
        curve.values.tolist(),
        curve.in_types.tolist(),
        curve.out_types.tolist(),
        _rows(curve.in_tangents),
        _rows(curve.out_tangents),
        in_slopes,
        out_slopes,
        strict=True,
    )
    for time, value, in_type, out_type, (ix, iy), (ox, oy), in_slope, out_slope in rows:
        vertices.append(
            VertexModel.model_construct(
                time=_number(time),
                value=_number(value),
                in_=TangentModel.model_construct(
                    type=_tangent_word(in_type), x=ix, y=iy, slope=_number(in_slope)
                ),
                out=TangentModel.model_construct(
                    type=_tangent_word(out_type), x=ox, y=oy, slope=_number(out_slope)
                ),
            )
        )
    return ParameterCurveModel(
        name=curve.name,
        pre=f"PRE_{curve.pre.name}",
        post=f"POST_{curve.post.name}",
        vertices=vertices,
        errors=sorted(curve.errors),
    )


def _action_ref(ref: ActionRef) -> ActionRefModel:
    """Built bottom-up without recursion: warp chains can nest as deep as the limit allows."""
    order: list[ActionRef] = []
    stack = [ref]
    while stack:
        current = stack.pop()
        order.append(current)
        stack.extend(current.warps)
    built: dict[int, ActionRefModel] = {}
    for current in reversed(order):
        built[id(current)] = ActionRefModel(
            name=current.name, axis=current.axis, warps=[built[id(w)] for w in current.warps]
        )
    return built[id(ref)]


def _channel(channel: Channel) -> ChannelModel:
    return ChannelModel(
        channel=channel.name, action=_action_ref(channel.action), errors=sorted(channel.errors)
    )


def _ik(handle: IKHandle) -> IKModel:
    return IKModel(
        id=handle.id,
        solver=handle.solver,
        handle=handle.handle,
        root=handle.root,
        end_effector=handle.end_effector,
        channels=[_channel(c) for c in handle.channels],
    )


def _hierarchy(doc: Document) -> list[NodeModel]:
    nodes = doc.nodes()
    built: dict[int, NodeModel] = {}
    for node in reversed(nodes):
        built[id(node)] = _node(node, [built[id(c)] for c in node.children])
    return [built[id(n)] for n in doc.hierarchy]


def _node(node: Node, children: list[NodeModel]) -> NodeModel:
    arguments: list[str | float | None] = [a if isinstance(a, str) else _number(a) for a in node.arguments]
    return NodeModel(
        id=node.id,
        item_type=node.item_type,
        arguments=arguments,
        name=node.name,
        channels=[_channel(c) for c in node.channels],
        children=children,
    )


def document_model(result: Result) -> DocumentModel:
    """The parse document of one file (with the arc length of every sound curve)."""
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
            actions.append(_parameter_curve(declaration))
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
    base.hierarchy = _hierarchy(doc)
    base.default_range = list(measures.default_range)
    base.skipped = [
        SkippedModel(
            keyword=s.keyword, name=s.name, text=s.text, range=_range(source, s.span.start, s.span.end)
        )
        for s in doc.skipped
    ]
    return base
