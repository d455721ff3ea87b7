"""Parameters and helpers shared by the routes: the SDL body, report formats, levels, the CPU pool."""

from __future__ import annotations

import asyncio
import contextvars
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from enum import StrEnum
from typing import Annotated, Any, TypeVar

from fastapi import Query
from fastapi.responses import Response

from ..documents import ValidationReport
from ..render import MEDIA_TYPES, REPORT_FORMATS

__all__ = ["JSON_REPORT", "SDL_BODY", "FailOn", "Filename", "Offload", "ReportFormat", "report_response"]

T = TypeVar("T")

ReportFormat = StrEnum("ReportFormat", {name: name for name in REPORT_FORMATS})  # type: ignore[misc]
JSON_REPORT = ReportFormat("json")

_EXAMPLE = (
    "DEFINITION\nparameter_curve walk ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (\n"
    "  parameter_vertex(1, 0, TAN_FLAT, (-1, 0), TAN_FLAT, (1, 0)),\n"
    "  parameter_vertex(30, 10, TAN_FLAT, (-1, 0), TAN_FLAT, (1, 0)) ) );\n"
    'HIERARCHY\n{ type "Dag Node" ( box ); channel "X Translate" ( walk ); }\n'
)

#: The request body of the endpoints that take SDL: raw text or multipart ``file`` parts.
SDL_BODY: dict[str, Any] = {
    "requestBody": {
        "required": True,
        "description": "The SDL file itself (name it with `?filename=`), or `file` parts of a form.",
        "content": {
            "text/plain": {"schema": {"type": "string"}, "example": _EXAMPLE},
            "application/octet-stream": {"schema": {"type": "string", "format": "binary"}},
            "multipart/form-data": {
                "schema": {
                    "type": "object",
                    "properties": {
                        "file": {"type": "array", "items": {"type": "string", "format": "binary"}}
                    },
                    "required": ["file"],
                }
            },
        },
    }
}

Filename = Annotated[
    str | None, Query(description="names a raw body in reports (default `input.sdl`)", max_length=500)
]


class FailOn(StrEnum):
    error = "error"
    warning = "warning"


class Offload:
    """Runs CPU-bound work off the event loop, in few threads.

    Many threads fighting over the GIL make every request (and ``/healthz``) wait on one
    another's time slices; a small pool per worker keeps latency even under load.

    A request cancelled while it waits (its deadline passed, see ``timeouts``) stops waiting at
    once: work still queued is dropped, and work already running (which no thread can be made to
    stop) keeps its thread until it ends or reaches its own deadline check, so the pool never
    runs more than ``threads`` at a time.
    """

    __slots__ = ("_pool",)

    def __init__(self, threads: int) -> None:
        self._pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="animsdl-cpu")

    async def __call__(self, function: Callable[[], T]) -> T:
        context = contextvars.copy_context()
        return await asyncio.wrap_future(self._pool.submit(context.run, function))


def report_response(
    report: ValidationReport, body: str, format: ReportFormat, fail_on: FailOn | None
) -> Response:
    """A rendered report: 200, or 422 with the same body when ``fail_on`` is given and reached."""
    status = 422 if fail_on is not None and report.fails(fail_on.value) else 200
    return Response(body, status_code=status, media_type=MEDIA_TYPES[format.value])
