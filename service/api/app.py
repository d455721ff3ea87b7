"""The FastAPI application."""

from __future__ import annotations

from fastapi import FastAPI, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import Response

from .. import documents
from ..sdl.reading import read
from ..settings import Settings, get_settings

__all__ = ["create_app"]


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()
    app = FastAPI(title="animsdl", version="0.1.0")

    @app.get("/healthz")
    def healthz() -> dict[str, str]:
        return {"status": "ok"}

    @app.post("/v1/validate", response_model=documents.ValidationReport)
    async def validate(request: Request, filename: str = "input.sdl") -> Response:
        body = await request.body()
        result = await run_in_threadpool(read, body, filename, settings.limits)
        report = documents.validation_report([result])
        return Response(documents.to_json(report), media_type="application/json")

    return app
