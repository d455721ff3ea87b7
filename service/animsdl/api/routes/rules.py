"""The diagnostic catalogue as JSON (its human pages are the page's, in ``web``)."""

from __future__ import annotations

from fastapi import APIRouter

from ... import operations
from ...documents import RuleList, RuleModel
from ..problems import problem_responses
from ..routing import Route

__all__ = ["router"]

router = APIRouter(tags=["rules"], route_class=Route)


@router.get("/v1/rules", summary="The diagnostic catalogue", response_model=RuleList)
async def rules() -> RuleList:
    return operations.rules()


@router.get(
    "/v1/rules/{code}", summary="One diagnostic", response_model=RuleModel, responses=problem_responses(404)
)
async def rule(code: str) -> RuleModel:
    return operations.rule(code)
