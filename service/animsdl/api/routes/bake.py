"""Bake: one SDL file in, every channel as one plain parameter curve out (service §3, ``POST /v1/bake``)."""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated

from fastapi import APIRouter, Query
from fastapi.responses import Response

from ... import operations
from ...documents import BakeDocument, to_json
from ...operations import Source
from ..deps import DeadlineDep, ServicesDep, UploadsDep, count_files
from ..params import SDL_ONE_FILE_BODY, Filename
from ..problems import problem_responses
from ..routing import Route
from ..uploads import one

__all__ = ["router"]

router = APIRouter(tags=["bake"], route_class=Route)


class BakeFormat(StrEnum):
    sdl = "sdl"
    json = "json"


@router.post(
    "/v1/bake",
    summary="Every channel as one plain parameter curve (Data Per Frame)",
    description=(
        "Answers the file baked: every channel driven by one parameter curve of its own, time warps "
        "and motion paths folded in, within the tolerance of the original at ten times per step over "
        "the range, the hierarchy unchanged. `format=sdl` (the default) answers the baked file, "
        "`format=json` the file with, per channel, its vertex count and largest error. A file with "
        "errors is not baked: 422 with its validation report."
    ),
    response_class=Response,
    responses={
        200: {
            "description": "The baked file, or the bake document",
            "content": {
                "text/plain": {"schema": {"type": "string"}},
                "application/json": {"schema": {"$ref": "#/components/schemas/BakeDocument"}},
            },
            "model": BakeDocument,
        },
        422: {
            "description": "The file has errors (its validation report), or the range or tolerance cannot be baked",
            "content": {"application/json": {"schema": {"$ref": "#/components/schemas/ValidationReport"}}},
        },
        **problem_responses(400, 408, 413, 415, 503),
    },
    openapi_extra=SDL_ONE_FILE_BODY,
)
async def bake(
    services: ServicesDep,
    uploads: UploadsDep,
    deadline: DeadlineDep,
    filename: Filename = None,
    format: Annotated[BakeFormat, Query(description="sdl or json")] = BakeFormat.sdl,
    start: Annotated[
        float | None, Query(description="first time (default: the file's range)", allow_inf_nan=False)
    ] = None,
    end: Annotated[
        float | None, Query(description="last time (default: the file's range)", allow_inf_nan=False)
    ] = None,
    step: Annotated[
        float, Query(description="frame step; checked ten times per step", gt=0, allow_inf_nan=False)
    ] = 1.0,
    tolerance: Annotated[
        float | None,
        Query(
            description="largest error allowed (default: 1e-6 of each channel's range)",
            gt=0,
            allow_inf_nan=False,
        ),
    ] = None,
) -> Response:
    upload = one(uploads)

    def work() -> tuple[int, str, str]:
        """Reading, baking and writing in one trip to the thread pool."""
        baking = operations.bake_source(
            Source(upload.name, upload.data),
            services.reading,
            start=start,
            end=end,
            step=step,
            tolerance=tolerance,
            max_times=services.settings.max_samples,
            deadline=deadline,
        )
        count_files((f.valid, f.summary) for f in baking.validation.files)
        if not baking.valid:
            return 422, to_json(baking.validation), "application/json"
        document = baking.document()
        if format is BakeFormat.json:
            return 200, to_json(document), "application/json"
        return 200, document.sdl, "text/plain; charset=utf-8"

    status, body, media = await services.off_loop(work)
    return Response(body, status_code=status, media_type=media)
