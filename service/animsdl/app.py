"""The application: the API and the page on one FastAPI app. ``create_app()`` is what uvicorn
serves (``--factory``); ``openapi`` writes the document it publishes."""

from __future__ import annotations

import gc
import os
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi.openapi.utils import get_openapi

from . import __version__, api, operations, web
from .api.problems import PROBLEM_JSON, Problem
from .settings import Settings, get_settings

__all__ = ["YOUNG_COLLECTION", "create_app"]

#: Objects allocated (less those freed) between two young collections while the app serves.
YOUNG_COLLECTION = 10_000

DESCRIPTION = """
Checks and evaluates Alias|Wavefront Animation SDL files.

Send the SDL text as the body (`text/plain` or `application/octet-stream`, named by `?filename=`)
or as `multipart/form-data` `file` parts. A document's own problems are diagnostics in a 200
report; request errors are RFC 9457 `application/problem+json`. Every diagnostic code has a
page at `/rules/{code}`.
"""


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        directory = os.environ.get("PROMETHEUS_MULTIPROC_DIR")
        if directory:
            os.makedirs(directory, exist_ok=True)
        if settings.kernels == "compiled":
            # Before the first request, so that none pays the compilation (numba's cache
            # makes it a load after the first start).
            operations.warm_up()
        # What is made by now (modules, the app, the compiled loops) lives as long as the app:
        # kept out of the collector's sight, a full collection walks only what requests made
        # since, not some 180,000 objects (tens of milliseconds: a request's p99, 5x its mean).
        # And a young collection waits for 10,000 objects, not 700: a small file's read makes a
        # few thousand that die with it, so a request no longer pays one collection (or more)
        # for nothing. Both are undone when the app stops (a test process runs many apps).
        gc.collect()
        gc.freeze()
        thresholds = gc.get_threshold()
        gc.set_threshold(YOUNG_COLLECTION, *thresholds[1:])
        app.state.ready = True
        try:
            yield
        finally:
            gc.set_threshold(*thresholds)
            gc.unfreeze()
            app.state.ready = False
            # The spent-delivery store holds a Redis connection pool (or nothing): let it go.
            app.state.services.deliveries.close()

    app = FastAPI(
        title="animsdl",
        version=__version__,
        description=DESCRIPTION,
        lifespan=lifespan,
        docs_url=None,
        redoc_url=None,
        openapi_tags=[
            {"name": "check", "description": "Validate files and read their document model."},
            {"name": "evaluate", "description": "Sample channels over time."},
            {"name": "format", "description": "A file in the canonical layout."},
            {"name": "diff", "description": "Compare two versions of a file."},
            {"name": "bake", "description": "Every channel as one plain parameter curve."},
            {"name": "rules", "description": "The diagnostic catalogue."},
            {"name": "operations", "description": "Health, readiness and metrics."},
        ],
    )
    app.state.ready = False
    api.install(app, settings)
    web.install(app)
    origins = [o.strip() for o in settings.cors_origins.split(",") if o.strip()]
    if origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=origins,
            allow_methods=["GET", "POST"],
            allow_headers=["*"],
            expose_headers=["X-Request-ID"],
        )
    app.openapi = lambda: _openapi(app)  # type: ignore[method-assign]
    return app


def _hoist_definitions(schema: dict[str, Any], schemas: dict[str, Any]) -> None:
    """Move the ``$defs`` of a request body's schema (pydantic's, for a body read by hand) to
    ``components/schemas``, where its ``$ref``s point."""
    for name, definition in schema.pop("$defs", {}).items():
        if schemas.setdefault(name, definition) != definition:
            raise ValueError(f"two different schemas are named {name!r}")


def _openapi(app: FastAPI) -> dict[str, Any]:
    """FastAPI's document, with the problem-details schema every error response refers to."""
    if app.openapi_schema is None:
        schema = get_openapi(
            title=app.title,
            version=app.version,
            description=app.description,
            routes=app.routes,
            tags=app.openapi_tags,
        )
        schemas = schema.setdefault("components", {}).setdefault("schemas", {})
        schemas["Problem"] = Problem.model_json_schema(ref_template="#/components/schemas/{model}")
        problem = {"schema": {"$ref": "#/components/schemas/Problem"}}
        for path in schema.get("paths", {}).values():
            for operation in path.values():
                for body in operation.get("requestBody", {}).get("content", {}).values():
                    _hoist_definitions(body.get("schema", {}), schemas)
                response = operation.get("responses", {}).get("422")
                if response is None:
                    continue
                content = response.setdefault("content", {})
                # FastAPI's own validation-error schema is replaced: those errors are problems too.
                if (
                    content.get("application/json", {})
                    .get("schema", {})
                    .get("$ref", "")
                    .endswith("HTTPValidationError")
                ):
                    del content["application/json"]
                    response["description"] = "Invalid request parameters"
                content[PROBLEM_JSON] = problem
        for unused in ("HTTPValidationError", "ValidationError"):
            schemas.pop(unused, None)
        app.openapi_schema = schema
    return app.openapi_schema
