"""The API's endpoints, one router per area; ``ROUTERS`` is the order they are mounted in."""

from __future__ import annotations

from fastapi import APIRouter

from . import bake, check, diff, evaluate, export, format, health, rules, webhook

__all__ = ["ROUTERS"]

ROUTERS: tuple[APIRouter, ...] = (
    check.router,
    evaluate.router,
    format.router,
    diff.router,
    bake.router,
    export.router,
    rules.router,
    health.router,
    webhook.router,
)
