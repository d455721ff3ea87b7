"""Parameters and helpers shared by the routers: report formats, levels, the CPU thread pool."""

from __future__ import annotations

from collections.abc import Callable
from enum import StrEnum
from typing import TypeVar

import anyio.to_thread
from anyio import CapacityLimiter

from ..render import REPORT_FORMATS

__all__ = ["JSON_REPORT", "FailOn", "Offload", "ReportFormat"]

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
