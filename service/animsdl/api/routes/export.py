"""Export: one SDL file in, its animation as glTF, GLB or USDA out, alone or onto a model
(service §3, ``POST /v1/export``).

The body is the SDL text itself, or a form with one ``file`` part and an optional ``model`` part
(a ``.glb`` or an embedded ``.gltf``); both count against the body limit. A file with errors is
not exported: 422 with its validation report, as the bake answers. Options or a model that
cannot be used are a 422 problem.
"""

from __future__ import annotations

from enum import StrEnum
from pathlib import PurePath
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import Response

from ... import operations
from ...documents import to_json
from ...documents.export import ExportDocument
from ...operations import ExportOptions, Source
from ...settings import Settings
from ..deps import DeadlineDep, ServicesDep, count_files
from ..params import SDL_ONE_FILE_BODY
from ..problems import problem_responses
from ..routing import Route
from ..uploads import Upload, media_type, read_body, read_named_parts

__all__ = ["router"]

router = APIRouter(tags=["export"], route_class=Route)


class Target(StrEnum):
    gltf = "gltf"
    glb = "glb"
    usda = "usda"


class Match(StrEnum):
    structure = "structure"
    names = "names"


class ExportFormat(StrEnum):
    file = "file"
    report = "report"


_BINARY = {"type": "string", "format": "binary"}
_BODY: dict[str, Any] = {
    "requestBody": {
        "required": False,
        "description": (
            "The SDL text (`text/plain` or `application/octet-stream`, `?filename=` names it), or a "
            "form with one `file` part and an optional `model` part: a glTF model (.glb, or .gltf "
            "with embedded buffers) to apply the animation to."
        ),
        "content": {
            **SDL_ONE_FILE_BODY["requestBody"]["content"],
            "multipart/form-data": {
                "schema": {
                    "type": "object",
                    "properties": {
                        "file": {**_BINARY, "description": "the SDL file"},
                        "model": {**_BINARY, "description": "a glTF model (optional)"},
                    },
                    "required": ["file"],
                }
            },
        },
    }
}


async def _parts(request: Request) -> dict[str, Upload]:
    settings: Settings = request.app.state.services.settings
    limit = settings.max_body_bytes
    if media_type(request) == "multipart/form-data":
        return await read_named_parts(request, limit, ("file",), ("model",))
    body = await read_body(request, limit)
    return {"file": Upload(request.query_params.get("filename") or "input.sdl", body)}


PartsDep = Annotated[dict[str, Upload], Depends(_parts)]


@router.post(
    "/v1/export",
    summary="The animation as glTF 2.0 or USD, alone or onto a glTF model",
    description=(
        "Answers the exported file: `to=glb` (the default), `gltf` or `usda`. A Dag Node becomes a "
        "node (an Xform) with its translate, rotate and scale; curves go out exactly where the "
        "target holds them (glTF CUBICSPLINE or STEP, USD splines), fitted or sampled otherwise; "
        "frame f is f / fps seconds in glTF and time code f in USD. With a `model` part the "
        "animation is added to that glTF model, matched by brace structure (from `root`, else "
        "its scene's first node) or by names. `format=report` answers the report instead: per "
        "channel exact, fitted or sampled and its largest error, what was left out and why. A file "
        "with errors is not exported: 422 with its validation report."
    ),
    response_class=Response,
    responses={
        200: {
            "description": "The exported file, or its report",
            "content": {
                "model/gltf-binary": {"schema": _BINARY},
                "model/gltf+json": {"schema": {"type": "object"}},
                "model/vnd.usda": {"schema": {"type": "string"}},
                "application/json": {"schema": {"$ref": "#/components/schemas/ExportDocument"}},
            },
            "model": ExportDocument,
        },
        422: {
            "description": "The file has errors (its validation report), or the options or the model cannot be used",
            "content": {"application/json": {"schema": {"$ref": "#/components/schemas/ValidationReport"}}},
        },
        **problem_responses(400, 408, 413, 415, 503),
    },
    openapi_extra=_BODY,
)
async def export(
    services: ServicesDep,
    parts: PartsDep,
    deadline: DeadlineDep,
    to: Annotated[Target, Query(description="glb, gltf or usda")] = Target.glb,
    format: Annotated[
        ExportFormat, Query(description="file (the exported file) or report (JSON)")
    ] = ExportFormat.file,
    match: Annotated[Match, Query(description="how blocks find the model's nodes")] = Match.structure,
    root: Annotated[str | None, Query(description="the model node the first block goes to")] = None,
    fps: Annotated[float, Query(description="frames per second", gt=0, allow_inf_nan=False)] = 24.0,
    start: Annotated[
        float | None, Query(description="first frame (default: the file's range)", allow_inf_nan=False)
    ] = None,
    end: Annotated[
        float | None, Query(description="last frame (default: the file's range)", allow_inf_nan=False)
    ] = None,
    step: Annotated[
        float, Query(description="frame step; checked ten times per step", gt=0, allow_inf_nan=False)
    ] = 1.0,
    tolerance: Annotated[
        float | None,
        Query(
            description="for fitted channels (default: 1e-6 of each channel's range)",
            gt=0,
            allow_inf_nan=False,
        ),
    ] = None,
    rotation_tolerance: Annotated[
        float,
        Query(description="degrees, for glTF rotations sampled as quaternions", gt=0, allow_inf_nan=False),
    ] = 1e-3,
) -> Response:
    upload = parts["file"]
    model = parts.get("model")
    options = ExportOptions(
        to=to.value,
        start=start,
        end=end,
        step=step,
        tolerance=tolerance,
        fps=fps,
        rotation_tolerance=rotation_tolerance,
        match=match.value,
        root=root,
        max_times=services.settings.max_samples,
    )

    def work() -> tuple[int, bytes | str, str, str | None]:
        """Reading, planning and writing in one trip to the thread pool."""
        exporting = operations.export_source(
            Source(upload.name, upload.data),
            services.reading,
            options,
            model=None if model is None else model.data,
            deadline=deadline,
        )
        count_files((f.valid, f.summary) for f in exporting.validation.files)
        if exporting.content is None or exporting.document is None:
            return 422, to_json(exporting.validation), "application/json", None
        if format is ExportFormat.report:
            return 200, to_json(exporting.document), "application/json", None
        name = f"{PurePath(upload.name).stem or 'animation'}.{to.value}"
        return 200, exporting.content, exporting.media_type, name

    status, body, media, filename = await services.off_loop(work)
    headers = {"Content-Disposition": f'attachment; filename="{_quoted(filename)}"'} if filename else None
    return Response(body, status_code=status, media_type=media, headers=headers)


def _quoted(name: str) -> str:
    """A file name fit for a quoted header parameter (ASCII, no quote or backslash)."""
    return "".join(c if c.isascii() and c.isprintable() and c not in '"\\' else "_" for c in name)
