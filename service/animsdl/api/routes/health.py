"""Liveness, readiness and the Prometheus metrics: what an orchestrator and a scraper ask."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import Response

from .. import metrics
from ..deps import ServicesDep
from ..problems import ProblemError, problem_responses
from ..routing import Route

__all__ = ["router"]

router = APIRouter(tags=["operations"], route_class=Route)


@router.get("/healthz", summary="Liveness")
async def healthz() -> dict[str, str]:
    return {"status": "ok"}


@router.get("/readyz", summary="Readiness", responses=problem_responses(503))
async def readyz(request: Request, services: ServicesDep) -> dict[str, str]:
    """Ready when started and not stopping, and when the store of spent delivery ids (Redis,
    the state folder) answers: a webhook delivery could not be checked otherwise."""
    if not getattr(request.app.state, "ready", False):
        raise ProblemError("unavailable", "the service is starting or stopping")
    reason = await services.deliveries.unready()
    if reason is not None:
        raise ProblemError("unavailable", reason)
    return {"status": "ready"}


@router.get(
    "/metrics",
    summary="Prometheus metrics",
    response_class=Response,
    responses={
        200: {"content": {metrics.CONTENT_TYPE_LATEST: {}}, "description": "The text exposition format"}
    },
)
async def prometheus() -> Response:
    return Response(metrics.render(), media_type=metrics.CONTENT_TYPE_LATEST)
