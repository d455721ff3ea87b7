"""The export report: per channel how it went out and how far it is from the original, what was
left out and why, and with ``--onto`` which model node each block went to (service §2 ``export``).

``animsdl export --report FILE`` writes it, ``POST /v1/export?format=json`` answers it (with the
file itself); the CLI prints a summary of it on standard error. Built from the core's results
field by field.
"""

from __future__ import annotations

from collections.abc import Sequence

from pydantic import BaseModel, ConfigDict, Field

from ..sdl.exporting import ChannelExport, LeftOut, Plan

__all__ = [
    "ExportChannel",
    "ExportDocument",
    "ExportSummary",
    "LeftOutModel",
    "MatchedNode",
    "OntoModel",
    "UnmatchedNode",
    "export_document",
]


class _Model(BaseModel):
    model_config = ConfigDict(ser_json_inf_nan="null")


class ExportChannel(_Model):
    node: str = Field(examples=["0"])
    item: str | None = Field(description="the animated item's name, if it has one")
    channel: str = Field(examples=["X Translate"])
    target: str = Field(
        description=(
            "what holds it: the glTF node property (translation, rotation, scale, visibility), a "
            "camera's or a light's property as its KHR_animation_pointer JSON pointer "
            "(/cameras/0/perspective/yfov), or the USD op"
        ),
        examples=["translation"],
    )
    method: str = Field(
        description=(
            "exact (the channel's own curve), fitted (the bake's fitting, within tolerance on the "
            "check grid) or sampled (glTF rotations as quaternion keys; a jump as a steep segment)"
        ),
        examples=["exact"],
    )
    interpolation: str = Field(description="STEP, LINEAR or CUBICSPLINE (glTF), spline (USD)")
    keys: int = Field(description="keys of the sampler (glTF) or knots of the spline (USD)")
    max_error: float = Field(
        description=(
            "the largest difference from the original on the check grid: degrees of rotation for "
            "a glTF rotation, the channel's units otherwise (glTF: read back as 32-bit floats)"
        )
    )
    at_time: float = Field(description="the first time where max_error occurs")
    tolerance: float | None = Field(description="the tolerance it was fitted or sampled within")
    jumps: int = Field(description="jumps that became steep segments (glTF splines hold no jump)")


class LeftOutModel(_Model):
    node: str
    item: str | None
    channel: str | None
    reason: str


class MatchedNode(_Model):
    node: str = Field(description="the SDL node id")
    model_node: int = Field(description="the index of the model's node")
    model_name: str | None


class UnmatchedNode(_Model):
    node: str
    name: str | None
    reason: str


class OntoModel(_Model):
    match: str = Field(description="structure or names")
    root: int | None = Field(description="the model node the first block went to (structure)")
    matched: list[MatchedNode]
    unmatched: list[UnmatchedNode] = Field(description="SDL blocks with no model node")
    untouched: list[int] = Field(description="model nodes no block went to")
    notes: list[str]


class ExportSummary(_Model):
    exact: int
    fitted: int
    sampled: int
    left_out: int


class ExportDocument(_Model):
    path: str
    to: str = Field(description="gltf, glb or usda")
    fps: float
    start: float
    end: float
    step: float
    tolerance: float | None = Field(
        description="for fitted channels (absolute); null: 1e-6 of each channel's range"
    )
    rotation_tolerance: float | None = Field(description="degrees, for sampled glTF rotations; null for USD")
    check_times: int = Field(description="times of the check grid (ten per step)")
    summary: ExportSummary
    channels: list[ExportChannel]
    left_out: list[LeftOutModel] = Field(description="what the target does not hold, and why")
    onto: OntoModel | None = None


def export_document(
    path: str,
    to: str,
    plan: Plan,
    channels: Sequence[ChannelExport],
    left_out: Sequence[LeftOut],
    *,
    fps: float,
    rotation_tolerance: float | None,
    onto: OntoModel | None = None,
) -> ExportDocument:
    methods = [c.method for c in channels]
    return ExportDocument(
        path=path,
        to=to,
        fps=fps,
        start=plan.start,
        end=plan.end,
        step=plan.step,
        tolerance=plan.tolerance,
        rotation_tolerance=rotation_tolerance,
        check_times=len(plan.grid),
        summary=ExportSummary(
            exact=methods.count("exact"),
            fitted=methods.count("fitted"),
            sampled=methods.count("sampled"),
            left_out=len(left_out),
        ),
        channels=[
            ExportChannel(
                node=c.node,
                item=c.item,
                channel=c.channel,
                target=c.target,
                method=c.method,
                interpolation=c.interpolation,
                keys=c.keys,
                max_error=c.error,
                at_time=c.at,
                tolerance=c.tolerance,
                jumps=c.jumps,
            )
            for c in channels
        ],
        left_out=[
            LeftOutModel(node=x.node, item=x.item, channel=x.channel, reason=x.reason) for x in left_out
        ],
        onto=onto,
    )
