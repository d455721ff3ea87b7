"""Parameters and helpers shared by the routes: the SDL body, report formats, levels, the CPU pool."""

from __future__ import annotations

import asyncio
import contextvars
import sys
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from enum import StrEnum
from typing import Annotated, Any, TypeVar

from fastapi import Query
from fastapi.responses import Response, StreamingResponse

from ..documents import ValidationReport
from ..render import MEDIA_TYPES, REPORT_FORMATS

__all__ = [
    "JSON_REPORT",
    "SDL_BODY",
    "SDL_FILE_WITH_INCLUDES_BODY",
    "SDL_ONE_FILE_BODY",
    "FailOn",
    "Filename",
    "Offload",
    "ReportFormat",
    "report_content",
    "report_response",
]

T = TypeVar("T")

ReportFormat = StrEnum("ReportFormat", {name: name for name in REPORT_FORMATS})  # type: ignore[misc]
JSON_REPORT = ReportFormat("json")

_EXAMPLE = (
    "DEFINITION\nparameter_curve walk ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (\n"
    "  parameter_vertex(1, 0, TAN_FLAT, (-1, 0), TAN_FLAT, (1, 0)),\n"
    "  parameter_vertex(30, 10, TAN_FLAT, (-1, 0), TAN_FLAT, (1, 0)) ) );\n"
    'HIERARCHY\n{ type "Dag Node" ( box ); channel "X Translate" ( walk ); }\n'
)

_BINARY = {"type": "string", "format": "binary"}


def _sdl_body(
    file: dict[str, Any], description: str, include: dict[str, Any] | None = None
) -> dict[str, Any]:
    """The request body of an endpoint that takes SDL: raw text, or multipart ``file`` parts.

    Not required: an empty body is an empty file (SDL002), answered like any other.
    """
    return {
        "requestBody": {
            "required": False,
            "description": description,
            "content": {
                "text/plain": {"schema": {"type": "string"}, "example": _EXAMPLE},
                "application/octet-stream": {"schema": _BINARY},
                "multipart/form-data": {
                    "schema": {
                        "type": "object",
                        "properties": {"file": file, **({"include": include} if include else {})},
                        "required": ["file"],
                    }
                },
            },
        }
    }


#: The body of the endpoints that take several files: raw text, or one or more ``file`` parts.
SDL_BODY: dict[str, Any] = _sdl_body(
    {
        "description": "one part per file, named by its filename (at most ANIMSDL_MAX_FILES)",
        "anyOf": [_BINARY, {"type": "array", "items": _BINARY, "minItems": 1}],
    },
    "The SDL file itself (name it with `?filename=`; gzip with `Content-Encoding: gzip`), or one or "
    "more `file` parts of a form. An empty body is an empty file.",
)

#: The body of the endpoints that take one file: raw text, or exactly one ``file`` part.
SDL_ONE_FILE_BODY: dict[str, Any] = _sdl_body(
    {**_BINARY, "description": "the file, named by its filename; a second `file` part is a 400"},
    "The SDL file itself (name it with `?filename=`; gzip with `Content-Encoding: gzip`), or exactly "
    "one `file` part of a form. An empty body is an empty file.",
)

#: The body of parse and evaluate: one file, and the other files of its batch as ``include`` parts.
SDL_FILE_WITH_INCLUDES_BODY: dict[str, Any] = _sdl_body(
    {**_BINARY, "description": "the file, named by its filename; a second `file` part is a 400"},
    "The SDL file itself (name it with `?filename=`; gzip with `Content-Encoding: gzip`), or one "
    "`file` part of a form with, optionally, `include` parts: the other files of its batch, named "
    "by their paths, among which its `#include` lines resolve. An empty body is an empty file.",
    {
        "description": "another file of the batch, for the `#include` lines (not reported on)",
        "anyOf": [_BINARY, {"type": "array", "items": _BINARY}],
    },
)


def report_content(model: str, example: dict[str, Any] | None = None) -> dict[str, Any]:
    """The media types a validation report is answered in (``format=``), for OpenAPI ``content``."""
    content: dict[str, Any] = {}
    for name, media in MEDIA_TYPES.items():
        key = media.split(";", 1)[0]
        if name == "json":
            content[key] = {"schema": {"$ref": f"#/components/schemas/{model}"}}
            if example is not None:
                content[key]["example"] = example
        elif name == "sarif":
            content[key] = {"schema": {"type": "object", "description": "SARIF 2.1.0"}}
        else:
            content.setdefault(key, {"schema": {"type": "string"}})
    return content


Filename = Annotated[
    str | None, Query(description="names a raw body in reports (default `input.sdl`)", max_length=500)
]


class FailOn(StrEnum):
    error = "error"
    warning = "warning"


#: How long a read on the event loop may take before the loop stops lending itself to them for
#: ``_INLINE_PAUSE`` seconds: the interpreter's switch interval, the longest the loop waits for
#: the GIL behind a CPU thread anyway.
_INLINE_BUDGET = sys.getswitchinterval()
_INLINE_PAUSE = 1.0


class Offload:
    """Runs CPU-bound work off the event loop, in few threads, or a small piece of it on the loop.

    Many threads fighting over the GIL make every request (and ``/healthz``) wait on one
    another's time slices; a small pool per worker keeps latency even under load.

    A request cancelled while it waits (its deadline passed, see ``timeouts``) stops waiting at
    once: work still queued is dropped, and work already running (which no thread can be made to
    stop) keeps its thread until it ends or reaches its own deadline check, so the pool never
    runs more than ``threads`` at a time.

    Work whose caller gives its ``size`` (the bytes it reads) runs on the event loop itself when
    that is at most ``inline_bytes``: the trip to a thread and back (a queue, a thread woken, its
    answer posted back to the loop, the GIL handed over and back) costs about as much CPU as
    reading a file of a few KB, and the loop could not run meanwhile anyway (both need the GIL).
    Such work is bounded by its size, so the deadline stays honest: it cannot be cancelled while
    it runs, but it is checked before each file and at the next wait after it (a 503 past it,
    as from the pool). A small file full of errors may still take tens of milliseconds: when a
    read on the loop takes more CPU time than the switch interval, the next ``_INLINE_PAUSE``
    seconds' work goes to the pool, so a stream of such files holds the loop at most once a second.
    """

    __slots__ = ("_inline_bytes", "_paused_until", "_pool")

    def __init__(self, threads: int, inline_bytes: int = 0) -> None:
        self._pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="animsdl-cpu")
        self._inline_bytes = inline_bytes
        self._paused_until = 0.0

    async def __call__(self, function: Callable[[], T], *, size: int | None = None) -> T:
        if size is not None and size <= self._inline_bytes and time.monotonic() >= self._paused_until:
            # The loop's own CPU time: on a busy machine the wall clock also counts the time
            # the system gave to others, which says nothing of what the file costs.
            started = time.thread_time()
            try:
                return function()
            finally:
                if time.thread_time() - started > _INLINE_BUDGET:
                    self._paused_until = time.monotonic() + _INLINE_PAUSE
        context = contextvars.copy_context()
        return await asyncio.wrap_future(self._pool.submit(context.run, function))


def report_response(
    report: ValidationReport, body: str | Iterator[str], format: ReportFormat, fail_on: FailOn | None
) -> Response:
    """A rendered report, whole or in pieces sent as they come: 200, or 422 with the same body
    when ``fail_on`` is given and reached (decided by the report, before any of the body)."""
    status = 422 if fail_on is not None and report.fails(fail_on.value) else 200
    if isinstance(body, str):
        return Response(body, status_code=status, media_type=MEDIA_TYPES[format.value])
    return StreamingResponse(body, status_code=status, media_type=MEDIA_TYPES[format.value])
