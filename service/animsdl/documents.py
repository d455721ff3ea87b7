"""The JSON documents of the service (service contract §1), as pydantic models.

The API, the command line and the browser page all send these same models, built here from the
core's results, so a document never depends on the door it came through. Field names in the
contract are read by others: fields may be added, never renamed.

Hierarchies and warp chains may nest up to the configured depth (1,000 by default), deeper than
pydantic's serializer goes; ``to_json`` falls back to an iterative encoder for those documents.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Sequence
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field
from pydantic_core import PydanticSerializationError

from .sdl.catalogue import RULES, Rule
from .sdl.checks.actions import alias_knots
from .sdl.diagnostics import Diagnostic, SourceMap
from .sdl.evaluate.channels import Evaluator
from .sdl.model import (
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
from .sdl.reading import Result
from .sdl.evaluate.ranges import default_range

__all__ = [
    "ActionSamples",
    "ChannelSamples",
    "DiagnosticModel",
    "DocumentModel",
    "FileReport",
    "RuleList",
    "RuleModel",
    "SamplesModel",
    "ValidationReport",
    "all_rules",
    "document_model",
    "file_report",
    "rule_model",
    "to_json",
    "validation_report",
]

SeverityName = Literal["error", "warning", "info"]


class _Model(BaseModel):
    model_config = ConfigDict(populate_by_name=True, ser_json_inf_nan="null")


class Position(_Model):
    line: int = Field(description="1-based line")
    column: int = Field(description="1-based column, counted in Unicode code points")
    offset: int = Field(description="0-based character offset")


class Range(_Model):
    start: Position
    end: Position = Field(description="exclusive")


class RelatedLocation(_Model):
    message: str
    range: Range


class DiagnosticModel(_Model):
    code: str = Field(examples=["SDL201"])
    severity: SeverityName
    message: str
    range: Range
    hint: str | None = None
    related: list[RelatedLocation] = []
    where: str | None = Field(None, description="logical location: a node id, action:<name>, curve:<name>")
    url: str = Field(description="the rule's page, relative to the service")


class Summary(_Model):
    errors: int
    warnings: int
    infos: int


class FileReport(_Model):
    path: str
    valid: bool
    summary: Summary
    diagnostics: list[DiagnosticModel]


class ValidationReport(_Model):
    valid: bool = Field(description="false when any file has an error")
    files: list[FileReport]

    def fails(self, level: str) -> bool:
        """Whether anything is at or above ``level`` (``error``, ``warning`` or ``never``)."""
        if level == "never":
            return False
        if level == "warning":
            return any(f.summary.errors or f.summary.warnings for f in self.files)
        return not self.valid


class CVModel(_Model):
    x: float | None
    y: float | None
    z: float | None
    w: float | None


class CurveModel(_Model):
    name: str
    degree: int | None
    knots: list[float | None] = Field(description="as written")
    cvs: list[CVModel]
    domain: list[float] | None = Field(description="[k[degree-1], k[n-1]] of the Alias knots")
    length: float | None = Field(None, description="arc length over the domain")
    errors: list[str] = Field(description="codes of the errors that make the curve unusable")


class TangentModel(_Model):
    type: str | None = Field(description="TAN_SMOOTH ...; null when the type is unknown")
    x: float | None
    y: float | None
    slope: float | None


class VertexModel(_Model):
    time: float | None
    value: float | None
    in_: TangentModel = Field(alias="in")
    out: TangentModel


class ParameterCurveModel(_Model):
    kind: Literal["parameter_curve"] = "parameter_curve"
    name: str
    pre: str
    post: str
    vertices: list[VertexModel]
    errors: list[str]


class MotionCurveModel(_Model):
    kind: Literal["motion_curve"] = "motion_curve"
    name: str
    curve: str | None
    pre: str
    post: str
    errors: list[str]


class ScalarModel(_Model):
    kind: Literal["scalar"] = "scalar"
    name: str
    value: float | None
    errors: list[str]


ActionModel = Annotated[
    ParameterCurveModel | MotionCurveModel | ScalarModel, Field(discriminator="kind")
]


class TripleModel(_Model):
    name: str
    value: list[float] | None


class ActionRefModel(_Model):
    name: str
    axis: str | None
    warps: list[ActionRefModel]


class ChannelModel(_Model):
    channel: str = Field(description="canonical name when the item type knows it")
    action: ActionRefModel
    errors: list[str] = Field(description="codes explaining why the channel cannot be evaluated")


class IKModel(_Model):
    id: str
    solver: str | None
    handle: str | None
    root: str | None
    end_effector: str | None
    channels: list[ChannelModel]


class NodeModel(_Model):
    id: str = Field(examples=["0.2.0"])
    item_type: str | None = Field(description="null for an empty placeholder block")
    arguments: list[str | float | None]
    name: str | None
    channels: list[ChannelModel]
    children: list[NodeModel]


class SkippedModel(_Model):
    keyword: str
    name: str | None
    text: str
    range: Range


class DocumentModel(_Model):
    path: str
    valid: bool
    summary: Summary
    diagnostics: list[DiagnosticModel]
    curves: list[CurveModel] = []
    actions: list[ActionModel] = []
    triples: list[TripleModel] = []
    ik: list[IKModel] = []
    hierarchy: list[NodeModel] = []
    skipped: list[SkippedModel] = []
    default_range: list[float] | None = Field(
        None, description="[start, end] that samples span when no times are asked (service §1 Samples)"
    )


class ChannelSamples(_Model):
    node: str = Field(description="node id, or ik.N for an IK handle")
    name: str | None = Field(description="the item's name (a Dag Node's or IK handle's)")
    item_type: str | None
    channel: str
    values: list[float | None] | None = Field(description="null when the channel cannot be evaluated")
    errors: list[str] = Field(description="codes explaining why values is null")


class ActionSamples(_Model):
    name: str
    values: list[float | None] | None
    errors: list[str]


class SamplesModel(_Model):
    path: str
    times: list[float]
    channels: list[ChannelSamples]
    actions: list[ActionSamples] = Field(description="each parameter curve on its own, when asked")
    diagnostics: list[DiagnosticModel]


class RuleModel(_Model):
    code: str
    severity: SeverityName = Field(description="the default severity")
    severities: list[SeverityName] = Field(description="every severity the rule is reported with")
    title: str
    description: str
    help: str
    url: str
    messages: dict[str, str] = Field(description="message templates, by variant")


class RuleList(_Model):
    rules: list[RuleModel]


# -- building ------------------------------------------------------------------------------


def rule_url(code: str) -> str:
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


def _summary(diagnostics: Sequence[Diagnostic]) -> Summary:
    counts = {"error": 0, "warning": 0, "info": 0}
    for d in diagnostics:
        counts[d.severity.value] += 1
    return Summary(errors=counts["error"], warnings=counts["warning"], infos=counts["info"])


def file_report(result: Result) -> FileReport:
    return FileReport(
        path=result.path,
        valid=result.valid,
        summary=_summary(result.diagnostics),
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
    domain = None
    if not curve.errors and curve.degree is not None:
        knots = alias_knots(curve)
        domain = [float(knots[curve.degree - 1]), float(knots[len(curve.cvs) - 1])]
    return CurveModel(
        name=curve.name,
        degree=curve.degree,
        knots=_numbers(curve.knots),
        cvs=[CVModel.model_construct(x=x, y=y, z=z, w=w) for x, y, z, w in _rows(curve.cvs)],
        domain=domain,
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
        curve.times.tolist(), curve.values.tolist(), curve.in_types.tolist(), curve.out_types.tolist(),
        _rows(curve.in_tangents), _rows(curve.out_tangents), in_slopes, out_slopes, strict=True,
    )
    for time, value, in_type, out_type, (ix, iy), (ox, oy), in_slope, out_slope in rows:
        vertices.append(
            VertexModel.model_construct(
                time=_number(time),
                value=_number(value),
                in_=TangentModel.model_construct(type=_tangent_word(in_type), x=ix, y=iy, slope=_number(in_slope)),
                out=TangentModel.model_construct(type=_tangent_word(out_type), x=ox, y=oy, slope=_number(out_slope)),
            )
        )
    return ParameterCurveModel(
        name=curve.name, pre=f"PRE_{curve.pre.name}", post=f"POST_{curve.post.name}",
        vertices=vertices, errors=sorted(curve.errors),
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
    return ChannelModel(channel=channel.name, action=_action_ref(channel.action), errors=sorted(channel.errors))


def _ik(handle: IKHandle) -> IKModel:
    return IKModel(
        id=handle.id, solver=handle.solver, handle=handle.handle, root=handle.root,
        end_effector=handle.end_effector, channels=[_channel(c) for c in handle.channels],
    )


def _hierarchy(doc: Document) -> list[NodeModel]:
    nodes = doc.nodes()
    built: dict[int, NodeModel] = {}
    for node in reversed(nodes):
        built[id(node)] = _node(node, [built[id(c)] for c in node.children])
    return [built[id(n)] for n in doc.hierarchy]


def _node(node: Node, children: list[NodeModel]) -> NodeModel:
    arguments: list[str | float | None] = [
        a if isinstance(a, str) else _number(a) for a in node.arguments
    ]
    return NodeModel(
        id=node.id, item_type=node.item_type, arguments=arguments, name=node.name,
        channels=[_channel(c) for c in node.channels], children=children,
    )


def document_model(result: Result) -> DocumentModel:
    """The parse document of one file (with the arc length of every sound curve)."""
    source = result.source
    base = DocumentModel(
        path=result.path,
        valid=result.valid,
        summary=_summary(result.diagnostics),
        diagnostics=[diagnostic_model(d, source) for d in result.diagnostics],
    )
    doc = result.document
    if doc is None:
        return base
    lengths = Evaluator(doc).curve_lengths()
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
                    name=declaration.name, curve=declaration.curve, pre=f"PRE_{declaration.pre.name}",
                    post=f"POST_{declaration.post.name}", errors=sorted(declaration.errors),
                )
            )
        elif isinstance(declaration, Scalar):
            actions.append(ScalarModel(name=declaration.name, value=declaration.value, errors=sorted(declaration.errors)))
        elif isinstance(declaration, Triple):
            triples.append(TripleModel(name=declaration.name, value=list(declaration.value) if declaration.value else None))
    base.curves = curves
    base.actions = actions
    base.triples = triples
    base.ik = [_ik(h) for h in doc.ik]
    base.hierarchy = _hierarchy(doc)
    base.default_range = list(default_range(doc))
    base.skipped = [
        SkippedModel(keyword=s.keyword, name=s.name, text=s.text, range=_range(source, s.span.start, s.span.end))
        for s in doc.skipped
    ]
    return base


# -- JSON ------------------------------------------------------------------------------------


def to_json(model: BaseModel, *, indent: int | None = None) -> str:
    """The model as JSON; documents nested deeper than pydantic serializes go iteratively
    (and compactly: ``indent`` applies to the usual case only)."""
    try:
        return model.model_dump_json(by_alias=True, indent=indent)
    except (PydanticSerializationError, ValueError, RecursionError):
        return _encode(model)


def _plain(value: Any) -> Any:
    """One level of a model as plain data; nested models are left for the caller to open."""
    if isinstance(value, BaseModel):
        fields = type(value).model_fields
        return {(info.alias or name): getattr(value, name) for name, info in fields.items()}
    return value


def _encode(model: BaseModel) -> str:
    """Compact JSON for arbitrarily deep models, with an explicit stack instead of recursion."""
    out: list[str] = []
    stack: list[Iterator[tuple[str | None, Any]] | str] = []

    def open_value(value: Any) -> None:
        value = _plain(value)
        if isinstance(value, dict):
            out.append("{")
            stack.extend(("}", iter(value.items())))
        elif isinstance(value, list):
            out.append("[")
            stack.extend(("]", iter((None, v) for v in value)))
        elif isinstance(value, float) and not math.isfinite(value):
            out.append("null")
        else:
            out.append(json.dumps(value))

    open_value(model)
    while stack:
        top = stack[-1]
        if isinstance(top, str):
            out.append(stack.pop())  # type: ignore[arg-type]
            continue
        entry = next(top, None)
        if entry is None:
            stack.pop()
            continue
        key, value = entry
        if out[-1] not in ("{", "["):
            out.append(",")
        if key is not None:
            out.append(json.dumps(key) + ":")
        open_value(value)
    return "".join(out)
