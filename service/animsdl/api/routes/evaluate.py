"""Evaluate: the samples of one file's channels over time, as JSON or CSV (service §3)."""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated

from fastapi import APIRouter, Query
from fastapi.responses import Response, StreamingResponse

from ... import operations
from ...documents import SamplesModel
from ...operations import SampleRequest, Sampling, Source
from ..bodies import batched
from ..deps import DeadlineDep, ServicesDep, UploadsDep, count_files
from ..params import SDL_FILE_WITH_INCLUDES_BODY, Filename
from ..problems import problem_responses
from ..routing import Route
from ..uploads import included, one

__all__ = ["router"]

router = APIRouter(tags=["evaluate"], route_class=Route)


class SampleFormat(StrEnum):
    json = "json"
    csv = "csv"


#: Samples below which a response is made whole rather than streamed.
_WHOLE_BODY_SAMPLES = 200_000


@router.post(
    "/v1/evaluate",
    summary="Sample the channels of one file",
    description=(
        "Values of every channel (and, on request, of every parameter curve on its own) at explicit "
        "times or over a range. Without times or range: the file's range, step 1. A channel whose "
        "actions are broken has `values: null` and the codes explaining why. `include` parts beside "
        "the `file` are the other files of its batch, among which its `#include` lines resolve."
    ),
    response_model=SamplesModel,
    responses={
        200: {"content": {"text/csv": {"schema": {"type": "string"}}}},
        **problem_responses(400, 408, 413, 415, 422, 503),
    },
    openapi_extra=SDL_FILE_WITH_INCLUDES_BODY,
)
async def evaluate(
    services: ServicesDep,
    uploads: UploadsDep,
    deadline: DeadlineDep,
    filename: Filename = None,
    times: Annotated[
        str | None, Query(description="explicit times, comma-separated", examples=["1,2.5,7"])
    ] = None,
    start: Annotated[float | None, Query(description="first time of a range")] = None,
    end: Annotated[
        float | None, Query(description="last time of a range (included when on the grid)")
    ] = None,
    step: Annotated[float | None, Query(description="spacing of a range (default 1)", gt=0)] = None,
    count: Annotated[
        int | None, Query(description="number of times from start to end, instead of step", ge=1)
    ] = None,
    node: Annotated[list[str] | None, Query(description="only these node ids (repeatable)")] = None,
    channel: Annotated[list[str] | None, Query(description="only these channels (repeatable)")] = None,
    actions: Annotated[bool, Query(description="also each parameter curve on its own")] = False,
    format: Annotated[SampleFormat, Query(description="json or csv")] = SampleFormat.json,
) -> Response:
    upload = one(uploads, includes=True)
    includes = [Source(u.name, u.data) for u in included(uploads)]
    sample = SampleRequest(
        times=operations.parse_times(times) if times is not None else None,
        start=start,
        end=end,
        step=step,
        count=count,
        nodes=tuple(node or ()),
        channels=tuple(channel or ()),
        actions=actions,
    )
    max_samples = services.settings.max_samples

    def work() -> Sampling:
        sampling = operations.evaluate(
            Source(upload.name, upload.data),
            services.reading,
            sample,
            includes=includes,
            max_samples=max_samples,
            deadline=deadline,
        )
        count_files([(sampling.valid, sampling.summary)])
        return sampling

    sampling = await services.off_loop(work)
    chunks = sampling.csv_chunks() if format is SampleFormat.csv else sampling.json_chunks()
    media = "text/csv; charset=utf-8" if format is SampleFormat.csv else "application/json"
    if sampling.run.count <= _WHOLE_BODY_SAMPLES:
        return Response(await services.off_loop(lambda: "".join(chunks)), media_type=media)
    return StreamingResponse(batched(chunks), media_type=media)
