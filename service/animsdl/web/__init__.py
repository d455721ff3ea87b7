"""The browser page and the human pages: ``/`` and its assets under ``/static``, ``/docs``, a page
per diagnostic (``/rules/{code}``, the ``helpUri`` of SARIF rules) and per problem type.

The page itself (``static/``, ES modules, no build step) talks to the API over HTTP only.
"""

from __future__ import annotations

from fastapi import FastAPI
from fastapi.staticfiles import StaticFiles

from .pages import STATIC, router

__all__ = ["install"]


def install(app: FastAPI) -> None:
    app.include_router(router)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
