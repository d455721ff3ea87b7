"""The signed CI webhook: a batch of files from a repository, one report back (service §3).

The raw body must carry ``X-Animsdl-Signature-256: sha256=<hex>`` (or GitHub's
``X-Hub-Signature-256``), the HMAC-SHA256 of the body with the shared secret, compared in
constant time before anything in the body is looked at. An ``X-Animsdl-Timestamp`` (Unix seconds)
more than five minutes off is refused, and a delivery id (``X-Animsdl-Delivery`` or
``X-GitHub-Delivery``) is accepted once within that window: several workers share that memory
through a folder (``ANIMSDL_STATE_DIR``; ``animsdl serve`` makes one), each id an exclusively
created file. File paths are labels: never opened, ``#include`` resolving among the batch only.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import hmac
import os
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Annotated

from fastapi import APIRouter, Query, Request
from fastapi.responses import Response
from pydantic import BaseModel, Field, ValidationError, model_validator

from .. import documents
from ..render import REPORT_FORMATS, RenderContext
from ..sdl.batch import Source, read_batch
from ..settings import Settings
from .inputs import media_type, read_body
from .params import JSON_REPORT, FailOn, Offload, ReportFormat, report_response
from .problems import ProblemError, problem_responses

__all__ = ["WINDOW_SECONDS", "BatchReport", "DeliveryLog", "WebhookBatch", "build_webhook", "sign"]

WINDOW_SECONDS = 300
SIGNATURE_HEADERS = ("x-animsdl-signature-256", "x-hub-signature-256")
DELIVERY_HEADERS = ("x-animsdl-delivery", "x-github-delivery")


class WebhookFile(BaseModel):
    path: str = Field(description="a label for reports and #include lines; never opened", examples=["scenes/walk.sdl"])
    content: str | None = Field(None, description="the file as text")
    content_base64: str | None = Field(None, description="the file's bytes, base64 (instead of content)")

    @model_validator(mode="after")
    def _one_content(self) -> WebhookFile:
        if (self.content is None) == (self.content_base64 is None):
            raise ValueError("give exactly one of content and content_base64")
        return self

    def data(self) -> bytes:
        if self.content is not None:
            return self.content.encode("utf-8")
        try:
            return base64.b64decode(self.content_base64 or "", validate=True)
        except (binascii.Error, ValueError) as error:
            raise ProblemError("malformed-request", f"content_base64 of {self.path!r} is not base64") from error


class WebhookBatch(BaseModel):
    repository: str = Field("", examples=["studio/shots"])
    commit: str = Field("", examples=["4f2c9e1"])
    files: list[WebhookFile]


class BatchReport(documents.ValidationReport):
    repository: str
    commit: str


def sign(secret: str, body: bytes) -> str:
    """The signature header's value for ``body``: ``sha256=<hex>``."""
    return "sha256=" + hmac.new(secret.encode(), body, hashlib.sha256).hexdigest()


class DeliveryLog:
    """Delivery ids seen within the window: in a folder shared by workers, or in memory."""

    def __init__(self, folder: str | None, window: float = WINDOW_SECONDS, clock: Callable[[], float] = time.time) -> None:
        self.folder = Path(folder) if folder else None
        self.window = window
        self.clock = clock
        self._memory: dict[str, float] = {}
        self._lock = threading.Lock()
        if self.folder is not None:
            self.folder.mkdir(parents=True, exist_ok=True)

    def first_time(self, delivery: str) -> bool:
        """Record ``delivery``; False when it was already seen within the window."""
        now = self.clock()
        key = hashlib.sha256(delivery.encode()).hexdigest()
        if self.folder is None:
            with self._lock:
                self._memory = {k: t for k, t in self._memory.items() if now - t < self.window}
                if key in self._memory:
                    return False
                self._memory[key] = now
                return True
        self._prune(now)
        try:
            descriptor = os.open(self.folder / key, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return False
        os.close(descriptor)
        os.utime(self.folder / key, (now, now))  # the file's age is measured on the same clock
        return True

    def _prune(self, now: float) -> None:
        assert self.folder is not None
        for entry in self.folder.iterdir():
            try:
                if now - entry.stat().st_mtime >= self.window:
                    entry.unlink()
            except FileNotFoundError:
                pass


def _authenticate(request: Request, body: bytes, secret: str, deliveries: DeliveryLog) -> None:
    given = next((request.headers[h] for h in SIGNATURE_HEADERS if h in request.headers), None)
    if given is None:
        raise ProblemError("bad-signature", "the X-Animsdl-Signature-256 (or X-Hub-Signature-256) header is missing")
    if not hmac.compare_digest(given.strip().lower().encode(), sign(secret, body).encode()):
        raise ProblemError("bad-signature", "the signature does not match the body")
    stamp = request.headers.get("x-animsdl-timestamp")
    if stamp is not None:
        try:
            age = deliveries.clock() - float(stamp)
        except ValueError as error:
            raise ProblemError("bad-signature", "X-Animsdl-Timestamp must be Unix seconds") from error
        if abs(age) > WINDOW_SECONDS:
            raise ProblemError("bad-signature", f"the timestamp is {abs(age):.0f} s off; the window is {WINDOW_SECONDS} s")
    delivery = next((request.headers[h] for h in DELIVERY_HEADERS if h in request.headers), None)
    if delivery is not None and not deliveries.first_time(delivery):
        raise ProblemError("replayed-delivery", f"delivery {delivery!r} was already received")


def build_webhook(settings: Settings, off_loop: Offload) -> APIRouter:
    router = APIRouter()
    deliveries = DeliveryLog(settings.state_dir)
    context = RenderContext(settings.public_url.rstrip("/"))

    @router.post(
        "/v1/webhooks/ci",
        tags=["check"],
        summary="Signed CI hook: a batch of files, one report",
        description=(
            "For CI systems. The JSON body `{repository, commit, files: [{path, content | content_base64}]}` "
            "must be signed: `X-Animsdl-Signature-256: sha256=<HMAC-SHA256 of the raw body>` with the "
            "secret in ANIMSDL_WEBHOOK_SECRET. `#include` lines resolve among the batch's files only."
        ),
        response_model=BatchReport,
        responses={
            422: {"description": "With `fail_on`: the report fails (same body); or too many files", "model": BatchReport},
            **problem_responses(400, 401, 409, 413, 415, 503),
        },
        openapi_extra={
            "requestBody": {
                "required": True,
                "content": {"application/json": {"schema": WebhookBatch.model_json_schema(ref_template="#/components/schemas/{model}")}},
            }
        },
    )
    async def webhook(
        request: Request,
        format: Annotated[ReportFormat, Query(description="the report's format")] = JSON_REPORT,
        fail_on: Annotated[FailOn | None, Query(description="answer 422 when anything is at or above this level")] = None,
    ) -> Response:
        if not settings.webhook_secret:
            raise ProblemError("unavailable", "no webhook secret is configured (ANIMSDL_WEBHOOK_SECRET)")
        if media_type(request) not in ("application/json", ""):
            raise ProblemError("unsupported-media-type", "the webhook takes application/json")
        body = await read_body(request, settings.max_body_bytes)
        _authenticate(request, body, settings.webhook_secret, deliveries)
        try:
            batch = WebhookBatch.model_validate_json(body)
        except ValidationError as error:
            errors = [{"loc": list(e["loc"]), "msg": e["msg"], "type": e["type"]} for e in error.errors()]
            raise ProblemError("malformed-request", "the body is not a webhook batch", errors=errors) from error
        if len(batch.files) > settings.max_files:
            raise ProblemError(
                "unprocessable", f"{len(batch.files)} files; the limit is {settings.max_files} (ANIMSDL_MAX_FILES)",
                extensions={"max_files": settings.max_files},
            )
        sources = [Source(f.path, f.data()) for f in batch.files]

        def work() -> tuple[BatchReport, str]:
            files = documents.validation_report(read_batch(sources, settings.limits)).files
            valid = all(f.valid for f in files)
            report = BatchReport(repository=batch.repository, commit=batch.commit, valid=valid, files=files)
            return report, REPORT_FORMATS[format.value](report, context)

        report, text = await off_loop(work)
        return report_response(report, text, format, fail_on)

    return router
