"""Parameters and helpers shared by the routers: report formats, levels, the CPU thread pool."""

from __future__ import annotations

from collections.abc import Callable
from enum import StrEnum
from typing import TypeVar

import anyio.to_thread
from anyio import CapacityLimiter
from fastapi.responses import Response

from ..documents import ValidationReport
from ..render import MEDIA_TYPES, REPORT_FORMATS

__all__ = ["JSON_REPORT", "FailOn", "Offload", "ReportFormat", "report_response"]

T = TypeVar("T")

ReportFormat = StrEnum("ReportFormat", {name: name for name in REPORT_FORMATS})  # type: ignore[misc]
JSON_REPORT = ReportFormat("json")


class FailOn(StrEnum):
    error = "error"
    warning = "warning"


class Offload:
    """Runs CPU-bound work off the event loop, in few threads.

    Many threads fighting over the GIL make every request (and ``/healthz``) wait on one
    another's time slices; a small pool per worker keeps latency even under load.
    """

    __slots__ = ("_limiter",)

    def __init__(self, threads: int) -> None:
        self._limiter = CapacityLimiter(threads)

    async def __call__(self, function: Callable[[], T]) -> T:
        return await anyio.to_thread.run_sync(function, limiter=self._limiter)


def report_response(report: ValidationReport, body: str, format: ReportFormat, fail_on: FailOn | None) -> Response:
    """A rendered report: 200, or 422 with the same body when ``fail_on`` is given and reached."""
    status = 422 if fail_on is not None and report.fails(fail_on.value) else 200
    return Response(body, status_code=status, media_type=MEDIA_TYPES[format.value])
