"""Diff: two versions of one file compared (service §3, ``POST /v1/diff``).

The body is a form with one ``old`` and one ``new`` part. A file with errors makes no diff: the
answer is 422 with both sides' validation reports (JSON, or text for the text formats).
"""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import Response

from ... import operations
from ...documents import DiffDocument, DiffRejection, to_json
from ...operations import CompareRequest, DiffOutcome, DiffSide, Source, TimeRange
from ...settings import Settings
from ..deps import DeadlineDep, ServicesDep, count_files
from ..problems import problem_responses
from ..routing import Route
from ..uploads import Upload, read_named_parts

__all__ = ["router"]

router = APIRouter(tags=["diff"], route_class=Route)

_MEDIA = {
    "json": "application/json",
    "markdown": "text/markdown; charset=utf-8",
    "text": "text/plain; charset=utf-8",
}


class DiffFormat(StrEnum):
    json = "json"
    markdown = "markdown"
    text = "text"


_BINARY = {"type": "string", "format": "binary"}
_BODY: dict[str, Any] = {
    "requestBody": {
        "required": True,
        "description": "A form with one `old` and one `new` part, each an SDL file named by its filename.",
        "content": {
            "multipart/form-data": {
                "schema": {
                    "type": "object",
                    "properties": {
                        "old": {**_BINARY, "description": "the old version"},
                        "new": {**_BINARY, "description": "the new version"},
                    },
                    "required": ["old", "new"],
                }
            }
        },
    }
}


async def _parts(request: Request) -> dict[str, Upload]:
    settings: Settings = request.app.state.services.settings
    return await read_named_parts(request, settings.max_body_bytes, ("old", "new"))


PartsDep = Annotated[dict[str, Upload], Depends(_parts)]


@router.post(
    "/v1/diff",
    summary="Compare two versions of one file",
    description=(
        "Actions, nodes and channels added, removed or changed, and for each channel on both sides "
        "the largest difference of its values over the union of both default ranges (or the range "
        "given), with the time where it occurs. `same` is true when nothing differs beyond the "
        "tolerance. A file with errors is answered 422 with both validation reports."
    ),
    response_model=DiffDocument,
    responses={
        200: {
            "description": "The diff, in the requested format",
            "content": {
                "application/json": {"schema": {"$ref": "#/components/schemas/DiffDocument"}},
                "text/markdown": {"schema": {"type": "string"}},
                "text/plain": {"schema": {"type": "string"}},
            },
        },
        422: {
            "description": "A file has errors (both validation reports), or the options are invalid",
            "content": {
                "application/json": {"schema": {"$ref": "#/components/schemas/DiffRejection"}},
                "text/plain": {"schema": {"type": "string"}},
            },
            "model": DiffRejection,
        },
        **problem_responses(400, 408, 413, 415, 503),
    },
    openapi_extra=_BODY,
)
async def diff(
    services: ServicesDep,
    parts: PartsDep,
    deadline: DeadlineDep,
    format: Annotated[DiffFormat, Query(description="json, markdown or text")] = DiffFormat.json,
    tolerance: Annotated[
        float, Query(description="differences up to this are none", ge=0, allow_inf_nan=False)
    ] = operations.DEFAULT_TOLERANCE,
    start: Annotated[float | None, Query(description="first time (default: both files' ranges)")] = None,
    end: Annotated[float | None, Query(description="last time (default: both files' ranges)")] = None,
    step: Annotated[float | None, Query(description="spacing of the times (default 1)", gt=0)] = None,
) -> Response:
    old, new = parts["old"], parts["new"]
    request = CompareRequest(TimeRange(start, end, step), tolerance, services.settings.max_samples)

    def work() -> tuple[DiffOutcome, str]:
        outcome = operations.diff(
            DiffSide(old.name, [Source(old.name, old.data)]),
            DiffSide(new.name, [Source(new.name, new.data)]),
            services.reading,
            request,
            deadline=deadline,
        )
        count_files((f.valid, f.summary) for r in (outcome.old_report, outcome.new_report) for f in r.files)
        if outcome.document is not None:
            return outcome, outcome.render(format.value)
        if format is DiffFormat.json:
            return outcome, to_json(outcome.rejection())
        return outcome, outcome.rejection_text(services.render_context)

    outcome, body = await services.off_loop(work)
    if outcome.document is None:
        media = _MEDIA["json"] if format is DiffFormat.json else _MEDIA["text"]
        return Response(body, status_code=422, media_type=media)
    return Response(body, media_type=_MEDIA[format.value])
