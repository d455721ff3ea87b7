"""The JSON documents of the service (service contract §1), as pydantic models.

The API, the command line and the browser page all send these same models, so a document never
depends on the door it came through. Field names in the contract are read by others: fields may
be added, never renamed. Nothing here computes: ``build`` fills these from the core's results.
The lists that grow with the file (``AS_WRITTEN``: hierarchy nodes, channels of IK handles,
vertices, CVs) hold ``Written`` lists when built from a file and plain lists when read back from
JSON; either is a sequence of the models, and their schema is the plain list's.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, TypeAdapter

from ..sdl.diagnostics import SourceMap
from .written import AS_WRITTEN

__all__ = [
    "ActionModel",
    "ActionRefModel",
    "ActionSamples",
    "CVModel",
    "ChannelModel",
    "ChannelSamples",
    "CurveModel",
    "DiagnosticModel",
    "DocumentModel",
    "FileReport",
    "IKModel",
    "MotionCurveModel",
    "NodeModel",
    "ParameterCurveModel",
    "Position",
    "Range",
    "RelatedLocation",
    "RuleList",
    "RuleModel",
    "SamplesModel",
    "ScalarModel",
    "SkippedModel",
    "Summary",
    "TangentModel",
    "TripleModel",
    "ValidationReport",
    "VertexModel",
    "WarpModel",
]

SeverityName = Literal["error", "warning", "info"]


class _Model(BaseModel):
    model_config = ConfigDict(populate_by_name=True, ser_json_inf_nan="null")


class _Carrying(_Model):
    """A model that also carries, for renderers, what its JSON document does not (private
    attributes): two are equal when their documents are, as a model read back from JSON is."""

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, BaseModel):
            return NotImplemented
        return type(self) is type(other) and self.__dict__ == other.__dict__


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


class DiagnosticModel(_Carrying):
    code: str = Field(examples=["SDL201"])
    severity: SeverityName
    message: str
    range: Range
    hint: str | None = None
    related: list[RelatedLocation] = []
    where: str | None = Field(None, description="logical location: a node id, action:<name>, curve:<name>")
    url: str = Field(description="the rule's page, relative to the service")
    #: The message's template and arguments (``Rule.render``), for SARIF's message ``id`` and
    #: ``arguments``; not part of the JSON document (a model read back from JSON has none).
    _template: tuple[str, tuple[str, ...]] | None = PrivateAttr(None)


class Summary(_Model):
    errors: int
    warnings: int
    infos: int


class FileReport(_Carrying):
    path: str
    valid: bool
    summary: Summary
    diagnostics: list[DiagnosticModel]
    #: The file's text with its line index, for SARIF snippets; not part of the JSON document.
    _source: SourceMap | None = PrivateAttr(None)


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
    name: str | None = Field(
        default=None, description="the cv declaration the list names for it; null when written in place"
    )


class CurveModel(_Model):
    name: str
    degree: int | None
    knots: list[float | None] = Field(description="as written")
    cvs: Annotated[Sequence[CVModel], AS_WRITTEN]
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
    name: str | None = Field(
        default=None,
        description="the parameter_vertex declaration the list names for it; null when written in place",
    )


class ParameterCurveModel(_Model):
    kind: Literal["parameter_curve"] = "parameter_curve"
    name: str
    pre: str
    post: str
    vertices: Annotated[Sequence[VertexModel], AS_WRITTEN]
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


ActionModel = Annotated[ParameterCurveModel | MotionCurveModel | ScalarModel, Field(discriminator="kind")]
#: Reads one action back from its JSON (the item of the ``Written`` list of actions).
ACTION: TypeAdapter[ParameterCurveModel | MotionCurveModel | ScalarModel] = TypeAdapter(ActionModel)


class TripleModel(_Model):
    name: str
    value: list[float] | None


class WarpModel(_Model):
    """One time warp of a channel's action; a warp's own warps follow it in the flat list."""

    name: str
    axis: str | None


class ActionRefModel(_Model):
    name: str
    axis: str | None
    warps: list[WarpModel] = Field(
        description="every time warp, flattened in document order: A(W1(W2), W3) lists W1, W2, W3, "
        "and the last is applied first"
    )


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
    channels: Annotated[Sequence[ChannelModel], AS_WRITTEN]


class NodeModel(_Model):
    """One block of the hierarchy; the hierarchy lists every block, in document (pre-)order."""

    id: str = Field(examples=["0.2.0"])
    parent: str | None = Field(description="the parent's id; null at the top", examples=["0.2"])
    depth: int = Field(description="0 at the top")
    item_type: str | None = Field(description="null for an empty placeholder block")
    arguments: list[str | float | None]
    name: str | None
    channels: list[ChannelModel]
    children: list[str] = Field(description="the ids of the children, in order", examples=[["0.2.0"]])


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
    curves: Annotated[Sequence[CurveModel], AS_WRITTEN] = []
    actions: Annotated[Sequence[ActionModel], AS_WRITTEN] = []
    triples: Annotated[Sequence[TripleModel], AS_WRITTEN] = []
    ik: list[IKModel] = []
    hierarchy: Annotated[Sequence[NodeModel], AS_WRITTEN] = Field(
        [], description="every node, flat, in document (pre-)order; children and parent are ids"
    )
    skipped: Annotated[Sequence[SkippedModel], AS_WRITTEN] = []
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
