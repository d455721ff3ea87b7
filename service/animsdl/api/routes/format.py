"""Format: one SDL file in, its canonical layout out (service §3, ``POST /v1/format``)."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import Response

from ... import operations
from ...documents import to_json
from ...operations import Source
from ..deps import DeadlineDep, ServicesDep, UploadsDep, count_files
from ..params import SDL_ONE_FILE_BODY, Filename
from ..problems import problem_responses
from ..routing import Route
from ..uploads import one

__all__ = ["router"]

router = APIRouter(tags=["format"], route_class=Route)

_FORMATTED_EXAMPLE = 'DEFINITION\nscalar speed = 2.5;\n\nHIERARCHY\n{\n    type "Dag Node" (box);\n    channel "X Translate" (speed);\n}\n'


@router.post(
    "/v1/format",
    summary="The canonical layout of one file",
    description=(
        "Answers the file rewritten in the canonical layout of `animsdl fmt` (one statement per line, "
        "one vertex or CV per line, the hierarchy indented by depth; numbers, keywords and comments "
        "kept as written). A file with errors has no canonical layout: 422 with its validation report."
    ),
    response_class=Response,
    responses={
        200: {
            "description": "The formatted file",
            "content": {"text/plain": {"schema": {"type": "string"}, "example": _FORMATTED_EXAMPLE}},
        },
        422: {
            "description": "The file has errors: its validation report",
            "content": {"application/json": {"schema": {"$ref": "#/components/schemas/ValidationReport"}}},
        },
        **problem_responses(400, 408, 413, 415, 503),
    },
    openapi_extra=SDL_ONE_FILE_BODY,
)
async def format_file(
    services: ServicesDep, uploads: UploadsDep, deadline: DeadlineDep, filename: Filename = None
) -> Response:
    upload = one(uploads)

    def work() -> tuple[str | None, str | None]:
        """The reading, the layout or the report's JSON, in one trip to the thread pool."""
        text, report = operations.format_source(
            Source(upload.name, upload.data), services.reading, deadline=deadline
        )
        count_files((f.valid, f.summary) for f in report.files)
        return text, None if text is not None else to_json(report)

    text, body = await services.off_loop(work)
    if text is None:
        return Response(body, status_code=422, media_type="application/json")
    return Response(text, media_type="text/plain; charset=utf-8")
