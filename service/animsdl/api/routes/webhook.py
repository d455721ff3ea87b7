"""The signed CI webhook: a batch of files from a repository, one report back (service §3).

The raw body must carry ``X-Animsdl-Signature-256: sha256=<hex>`` (or GitHub's
``X-Hub-Signature-256``), the HMAC-SHA256 of the body with the shared secret (``signing``). File
paths are labels: never opened, ``#include`` resolving among the batch only. A delivery id is
refused when already spent, before any work, and spent only once the answer is a 2xx
(``deliveries``): a rejected delivery can be sent again with the same id.
"""

from __future__ import annotations

import base64
import binascii
import dataclasses
import time
from collections.abc import Iterator
from typing import Annotated

from fastapi import APIRouter, Query, Request
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ... import operations
from ...documents import ValidationReport
from ...operations import Reading, Source
from ..bodies import report_body
from ..deps import DeadlineDep, ServicesDep
from ..params import JSON_REPORT, FailOn, ReportFormat, report_content, report_response
from ..problems import ProblemError, problem_responses
from ..routing import Route
from ..signing import authenticate
from ..uploads import media_type, read_body

__all__ = ["BatchReport", "WebhookBatch", "router"]

router = APIRouter(route_class=Route)


class WebhookFile(BaseModel):
    # Exactly one of the two is a string (the other absent or null), as ``_one_content`` checks.
    model_config = ConfigDict(
        json_schema_extra={
            "oneOf": [
                {"properties": {"content": {"type": "string"}}, "required": ["content"]},
                {"properties": {"content_base64": {"type": "string"}}, "required": ["content_base64"]},
            ]
        }
    )

    path: str = Field(
        description="a label for reports and #include lines; never opened", examples=["scenes/walk.sdl"]
    )
    content: str | None = Field(None, description="the file as text")
    content_base64: str | None = Field(
        None,
        description="the file's bytes, base64 (instead of content)",
        # What ``base64.b64decode(validate=True)`` takes: the standard alphabet, padded.
        json_schema_extra={
            "contentEncoding": "base64",
            "pattern": "^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/]{2}==|[A-Za-z0-9+/]{3}=)?$",
        },
    )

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
            raise ProblemError(
                "malformed-request", f"content_base64 of {self.path!r} is not base64"
            ) from error


class WebhookBatch(BaseModel):
    repository: str = Field("", examples=["studio/shots"])
    commit: str = Field("", examples=["4f2c9e1"])
    files: list[WebhookFile]


class BatchReport(ValidationReport):
    repository: str
    commit: str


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
        200: {"description": "The report, in the requested format", "content": report_content("BatchReport")},
        422: {
            "description": "With `fail_on`: the report fails (same body, same format); or too many files",
            "content": report_content("BatchReport"),
        },
        **problem_responses(400, 401, 408, 409, 413, 415, 503),
    },
    openapi_extra={
        "requestBody": {
            "required": True,
            "content": {
                "application/json": {
                    "schema": WebhookBatch.model_json_schema(ref_template="#/components/schemas/{model}")
                }
            },
        }
    },
)
async def webhook(
    request: Request,
    services: ServicesDep,
    deadline: DeadlineDep,
    format: Annotated[ReportFormat, Query(description="the report's format")] = JSON_REPORT,
    fail_on: Annotated[
        FailOn | None, Query(description="answer 422 when anything is at or above this level")
    ] = None,
) -> Response:
    settings = services.settings
    if not settings.webhook_secret:
        raise ProblemError("unavailable", "no webhook secret is configured (ANIMSDL_WEBHOOK_SECRET)")
    if media_type(request) not in ("application/json", ""):
        raise ProblemError("unsupported-media-type", "the webhook takes application/json")
    body = await read_body(request, settings.max_body_bytes)
    delivery = authenticate(request, body, settings.webhook_secret, time.time())
    await services.deliveries.refuse_replay(delivery)
    try:
        batch = WebhookBatch.model_validate_json(body)
    except ValidationError as error:
        errors = [{"loc": list(e["loc"]), "msg": e["msg"], "type": e["type"]} for e in error.errors()]
        raise ProblemError("malformed-request", "the body is not a webhook batch", errors=errors) from error
    if len(batch.files) > settings.max_files:
        raise ProblemError(
            "unprocessable",
            f"{len(batch.files)} files; the limit is {settings.max_files} (ANIMSDL_MAX_FILES)",
            extensions={"max_files": settings.max_files},
        )
    sources = [Source(f.path, f.data()) for f in batch.files]

    def work() -> tuple[BatchReport, str | Iterator[str]]:
        """Files sent together are read together, never from the cache: paths are labels."""
        checked = operations.validate(sources, Reading(settings.limits), deadline=deadline)
        report = BatchReport(
            repository=batch.repository, commit=batch.commit, valid=checked.valid, files=checked.files
        )
        provenance = operations.webhook_provenance(batch.repository, batch.commit)
        context = dataclasses.replace(services.render_context, provenance=provenance)
        return report, report_body(report, format.value, context, deadline)

    report, text = await services.off_loop(work)
    response = report_response(report, text, format, fail_on)
    if 200 <= response.status_code < 300:
        await services.deliveries.spend(delivery)
    return response
