"""Prometheus metrics, correct with several worker processes.

When ``PROMETHEUS_MULTIPROC_DIR`` is set (``animsdl serve`` sets it to a fresh directory before
any worker starts), every worker writes its samples there and ``/metrics`` aggregates them all,
whichever worker answers; otherwise the process's own registry is served.
"""

from __future__ import annotations

import os
from collections.abc import Iterable

from prometheus_client import (
    CONTENT_TYPE_LATEST,
    REGISTRY,
    CollectorRegistry,
    Counter,
    Histogram,
    generate_latest,
    multiprocess,
)

from ..documents import Summary

__all__ = ["CONTENT_TYPE_LATEST", "DIAGNOSTICS", "FILES", "LATENCY", "REQUESTS", "count_files", "render"]

REQUESTS = Counter("animsdl_http_requests_total", "HTTP requests answered", ["method", "route", "status"])
LATENCY = Histogram(
    "animsdl_http_request_duration_seconds",
    "Time from the request's arrival to the end of its response",
    ["method", "route", "status"],
    buckets=(0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0),
)
FILES = Counter("animsdl_files_total", "SDL files checked", ["outcome"])
DIAGNOSTICS = Counter("animsdl_diagnostics_total", "Diagnostics reported", ["severity"])


def render() -> bytes:
    """The metrics in the Prometheus text format, aggregated over workers when there are several."""
    if os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
        registry = CollectorRegistry()
        multiprocess.MultiProcessCollector(registry)  # type: ignore[no-untyped-call]
        return generate_latest(registry)
    return generate_latest(REGISTRY)


def count_files(files: Iterable[tuple[bool, Summary]]) -> None:
    """Count checked files by outcome and their diagnostics by severity."""
    for valid, summary in files:
        FILES.labels("valid" if valid else "invalid").inc()
        for severity, count in (
            ("error", summary.errors),
            ("warning", summary.warnings),
            ("info", summary.infos),
        ):
            if count:
                DIAGNOSTICS.labels(severity).inc(count)
