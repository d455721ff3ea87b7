"""Validate and parse: SDL files in, a report or the document model out (service §3)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import APIRouter, Query
from fastapi.responses import Response, StreamingResponse

from ... import operations
from ...documents import DocumentModel, ValidationReport, json_chunks, to_json
from ...operations import Source
from ..bodies import batched, report_body
from ..deps import DeadlineDep, ServicesDep, UploadsDep, count_files
from ..params import (
    JSON_REPORT,
    SDL_BODY,
    SDL_FILE_WITH_INCLUDES_BODY,
    FailOn,
    Filename,
    ReportFormat,
    report_content,
    report_response,
)
from ..problems import problem_responses
from ..routing import Route
from ..uploads import files_only, included, one

__all__ = ["router"]

router = APIRouter(tags=["check"], route_class=Route)

#: A parse document with more hierarchy nodes than this is streamed, not sent as one body.
_WHOLE_BODY_NODES = 100_000

_POSITION = {"line": 27, "column": 61, "offset": 1061}
_REPORT_EXAMPLE = {
    "valid": False,
    "files": [
        {
            "path": "ik-manual.sdl",
            "valid": False,
            "summary": {"errors": 1, "warnings": 0, "infos": 0},
            "diagnostics": [
                {
                    "code": "SDL201",
                    "severity": "error",
                    "message": "expected ';' after the type statement, found ':'",
                    "range": {"start": _POSITION, "end": {**_POSITION, "column": 62, "offset": 1062}},
                    "hint": "replace ':' with ';'",
                    "related": [],
                    "where": "ik.1",
                    "url": "/rules/SDL201",
                }
            ],
        }
    ],
}


@router.post(
    "/v1/validate",
    summary="Validate one or more files",
    description=(
        "Checks every file and answers with a validation report: per file its validity, counts by "
        "severity and diagnostics sorted by position. A document's problems are diagnostics in a 200 "
        "report; with `fail_on` a failing report is answered with 422 and the same body."
    ),
    response_model=ValidationReport,
    responses={
        200: {
            "description": "The report, in the requested format",
            "content": report_content("ValidationReport", _REPORT_EXAMPLE),
        },
        422: {
            "description": "With `fail_on`: the report fails (same body, same format), or the options are invalid",
            "content": report_content("ValidationReport"),
        },
        **problem_responses(400, 408, 413, 415, 503),
    },
    openapi_extra=SDL_BODY,
)
async def validate(
    services: ServicesDep,
    uploads: UploadsDep,
    deadline: DeadlineDep,
    filename: Filename = None,
    format: Annotated[ReportFormat, Query(description="the report's format")] = JSON_REPORT,
    fail_on: Annotated[
        FailOn | None, Query(description="answer 422 when anything is at or above this level")
    ] = None,
) -> Response:
    sources = [Source(u.name, u.data) for u in files_only(uploads)]

    def work() -> tuple[ValidationReport, str | Iterator[str]]:
        """Reading, the report and its rendering in one trip to the thread pool (or, for a few
        KB, on the loop): each trip costs a context switch that is a large part of a small
        file's whole answer."""
        report = operations.validate(sources, services.reading, deadline=deadline)
        count_files((f.valid, f.summary) for f in report.files)
        body = report_body(report, format.value, services.render_context, deadline)
        if deadline is not None:
            deadline.check()  # work that ran past it (on the loop, it could not be cancelled): a 503
        return report, body

    report, body = await services.off_loop(work, size=sum(len(s.data) for s in sources))
    return report_response(report, body, format, fail_on)


@router.post(
    "/v1/parse",
    summary="The document model of one file",
    description=(
        "Curves, actions, IK handles, the hierarchy with node ids, skipped declarations and the "
        "diagnostics. `include` parts beside the `file` are the other files of its batch: its "
        "`#include` lines resolve among them, as in `/v1/validate`. With `vertices=false` every "
        "parameter curve's `vertices` is an empty list: a big file's model is mostly its vertices, "
        "and the hierarchy and channels alone come in a fraction of the bytes."
    ),
    response_model=DocumentModel,
    responses=problem_responses(400, 408, 413, 415, 422, 503),
    openapi_extra=SDL_FILE_WITH_INCLUDES_BODY,
)
async def parse(
    services: ServicesDep,
    uploads: UploadsDep,
    deadline: DeadlineDep,
    filename: Filename = None,
    vertices: Annotated[
        bool, Query(description="the parameter curves' vertices; false leaves every list empty")
    ] = True,
) -> Response:
    upload = one(uploads, includes=True)
    includes = [Source(u.name, u.data) for u in included(uploads)]

    def work() -> tuple[DocumentModel, str | None]:
        model = operations.parse(
            Source(upload.name, upload.data),
            services.reading,
            includes=includes,
            deadline=deadline,
            vertices=vertices,
        )
        count_files([(model.valid, model.summary)])
        return model, to_json(model) if len(model.hierarchy) <= _WHOLE_BODY_NODES else None

    model, body = await services.off_loop(work)
    if body is not None:
        return Response(body, media_type="application/json")
    # The nodes' JSON is made while it is sent (many times the file for placeholder blocks).
    return StreamingResponse(
        batched(operations.until(deadline, json_chunks(model))), media_type="application/json"
    )
