"""Export: one file's animation as glTF 2.0 or USD, alone or onto a glTF model (service §2 ``export``).

The operation reads the file as every operation does and refuses one with errors, as the bake
does. The core plans the export (``sdl.exporting``: which node gets which channel, each channel
exact or fitted, glTF's samplers with their errors); the writers make the file (``render.gltf``,
``render.usd``); the report says per channel how it went out and how far it is from the original,
what was left out, and with a model which of its nodes each block went to.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import PurePath

from .. import __version__
from ..documents import ValidationReport, validation_report
from ..documents.export import ExportDocument, MatchedNode, OntoModel, UnmatchedNode, export_document
from ..render.gltf import Model, ModelError, gltf_bytes, model_tree, read_model, rest_of
from ..sdl.baking import MAX_TIMES
from ..sdl.batch import Source
from ..sdl.exporting import (
    DEFAULT_FPS,
    DEFAULT_ROTATION_TOLERANCE,
    MATCH_MODES,
    VISIBILITY,
    ExportError,
    LeftOut,
    Matching,
    NoRoot,
    Plan,
    Rest,
    gltf_animation,
    match,
    plan,
    spline_report,
)
from ..sdl.reading import Result
from .deadline import Deadline
from .reading import Reading, read_files

__all__ = [
    "EXPORT_MEDIA_TYPES",
    "EXPORT_TARGETS",
    "ExportError",
    "ExportOptions",
    "Exporting",
    "export_source",
]

EXPORT_TARGETS = ("gltf", "glb", "usda")
EXPORT_MEDIA_TYPES = {"gltf": "model/gltf+json", "glb": "model/gltf-binary", "usda": "model/vnd.usda"}


@dataclass(frozen=True, slots=True)
class ExportOptions:
    to: str = "glb"
    start: float | None = None
    end: float | None = None
    step: float = 1.0
    tolerance: float | None = None
    fps: float = DEFAULT_FPS
    rotation_tolerance: float = DEFAULT_ROTATION_TOLERANCE
    match: str = "structure"
    root: str | None = None
    max_times: int = MAX_TIMES


@dataclass(frozen=True, slots=True)
class Exporting:
    """A file read and, when it has no error, exported."""

    result: Result
    validation: ValidationReport
    #: The exported file; None when the file has errors.
    content: bytes | None = None
    document: ExportDocument | None = None
    media_type: str = field(default="application/octet-stream")

    @property
    def valid(self) -> bool:
        return self.content is not None


def export_source(
    source: Source,
    reading: Reading,
    options: ExportOptions,
    *,
    model: bytes | None = None,
    deadline: Deadline | None = None,
) -> Exporting:
    """Export one file (see the module). A file with errors is not exported (``content`` is
    None, ``validation`` says why); options that cannot be met or a model that cannot be used
    raise ``ExportError`` (a ``SamplingError``)."""
    if options.to not in EXPORT_TARGETS:
        raise ExportError(f"unknown export target {options.to!r}: gltf, glb or usda")
    if options.match not in MATCH_MODES:
        raise ExportError(f"unknown matching {options.match!r}: structure or names")
    if model is not None and options.to == "usda":
        raise ExportError("a model (--onto) is a glTF file: export to gltf or glb with it")
    result = read_files([source], reading, deadline)[0]
    validation = validation_report([result])
    if not result.valid or result.document is None:
        return Exporting(result, validation)
    if deadline is not None:
        deadline.check()
    planned = plan(
        result.document,
        start=options.start,
        end=options.end,
        step=options.step,
        tolerance=options.tolerance,
        max_times=options.max_times,
    )
    name = PurePath(result.path).stem or "animation"
    if options.to == "usda":
        content, document = _usd(result.path, planned, name, options)
    else:
        content, document = _gltf(result.path, planned, name, options, model)
    return Exporting(result, validation, content, document, EXPORT_MEDIA_TYPES[options.to])


def _usd(path: str, planned: Plan, name: str, options: ExportOptions) -> tuple[bytes, ExportDocument]:
    # OpenUSD's library is imported when a USD file is written: importing it takes a quarter of
    # a second, which every command and server start would pay otherwise.
    from ..render.usd import USD_OPS, usda_text

    if not (options.fps > 0 and options.fps < float("inf")):
        raise ExportError(f"fps must be a positive number, not {options.fps}")
    text = usda_text(planned, name=name, fps=options.fps)
    targets = {c: f"xformOp:{op}" for c, (op, _) in USD_OPS.items()} | {VISIBILITY: "visibility"}
    channels = spline_report(planned, targets)
    left_out = [*planned.left_out, *_objects_left_out(planned, "the USD export writes no cameras or lights")]
    document = export_document(
        path, "usda", planned, channels, left_out, fps=options.fps, rotation_tolerance=None
    )
    return text.encode("utf-8"), document


def _gltf(
    path: str, planned: Plan, name: str, options: ExportOptions, model_bytes: bytes | None
) -> tuple[bytes, ExportDocument]:
    binary = options.to == "glb"
    generator = f"animsdl {__version__}"
    if model_bytes is None:
        animation = gltf_animation(planned, fps=options.fps, rotation_tolerance=options.rotation_tolerance)
        content = gltf_bytes(planned.nodes, animation, binary=binary, name=name, generator=generator)
        document = export_document(
            path,
            options.to,
            planned,
            animation.channels,
            planned.left_out,
            fps=options.fps,
            rotation_tolerance=options.rotation_tolerance,
        )
        return content, document
    try:
        model = read_model(model_bytes)
        tree = model_tree(model)
        matching = match(planned.nodes, tree, options.match, options.root)
    except (ModelError, NoRoot) as error:
        raise ExportError(f"the model cannot take the animation: {error}") from None
    node_of, rest, unmatched = _targets(planned, model, matching)
    animation = gltf_animation(
        planned, fps=options.fps, rotation_tolerance=options.rotation_tolerance, rest=rest, objects=False
    )
    try:
        content = gltf_bytes(
            planned.nodes,
            animation,
            binary=binary,
            name=name,
            generator=generator,
            model=model,
            node_of=node_of,
        )
    except ModelError as error:
        raise ExportError(f"the model cannot take the animation: {error}") from None
    index_of = {node.id: i for i, node in enumerate(planned.nodes)}
    kept = [c for c in animation.channels if index_of[c.node] in node_of]
    reasons = dict(unmatched)
    left_out = list(planned.left_out) + [
        LeftOut(t.ref.node, t.ref.name, t.ref.channel.name, f"its block has no model node: {reasons[t.node]}")
        for t in planned.tracks
        if t.node not in node_of
    ]
    left_out += _objects_left_out(planned, "onto a model the export adds no cameras or lights")
    onto = OntoModel(
        match=options.match,
        root=matching.root,
        matched=[
            MatchedNode(node=planned.nodes[i].id, model_node=m, model_name=tree.names[m])
            for i, m in sorted(node_of.items())
        ],
        unmatched=[
            UnmatchedNode(node=planned.nodes[i].id, name=planned.nodes[i].name, reason=why)
            for i, why in unmatched
        ],
        untouched=[m for m in range(len(model.nodes)) if m not in set(node_of.values())],
        notes=list(matching.notes),
    )
    document = export_document(
        path,
        options.to,
        planned,
        kept,
        left_out,
        fps=options.fps,
        rotation_tolerance=options.rotation_tolerance,
        onto=onto,
    )
    return content, document


def _objects_left_out(planned: Plan, reason: str) -> list[LeftOut]:
    """The camera and light channels a target that makes no camera or light leaves out."""
    return [LeftOut(t.ref.node, t.ref.name, t.ref.channel.name, reason) for t in planned.properties]


def _targets(
    planned: Plan, model: Model, matching: Matching
) -> tuple[dict[int, int], dict[int, Rest], list[tuple[int, str]]]:
    """The matched nodes an animation may target (not a node whose transform is a matrix), their
    rest transforms, and every unmatched block with the reason."""
    node_of: dict[int, int] = {}
    rest: dict[int, Rest] = {}
    unmatched = list(matching.unmatched)
    for block, target in matching.node_of.items():
        own = rest_of(model, target)
        if own is None:
            unmatched.append(
                (block, f"model node {target} has a matrix, which glTF lets no animation target")
            )
            continue
        node_of[block] = target
        rest[block] = own
    unmatched.sort()
    return node_of, rest, unmatched
