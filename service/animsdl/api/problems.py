"""Request errors as RFC 9457 problem details (``application/problem+json``).

A document's own problems are never request errors: they are diagnostics in a 200 report. A
problem is raised as ``ProblemError`` anywhere in a request; the handlers installed by
``install`` turn it, FastAPI's validation errors and Starlette's HTTP errors into the same JSON
shape. An unexpected exception is answered in that shape too, by ``context.RequestContext``.
"""

from __future__ import annotations

from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field
from starlette.exceptions import HTTPException as StarletteHTTPException

from ..operations import DuplicatePath, ModelTooLarge, SamplingError, TooManySamples, UnknownRule
from ..operations.check import ID_CHARACTERS_AT_LEAST, ID_CHARACTERS_PER_BYTE

__all__ = [
    "PROBLEM_JSON",
    "TYPES",
    "Problem",
    "ProblemError",
    "install",
    "problem_response",
    "problem_responses",
]

PROBLEM_JSON = "application/problem+json"

#: Problem types: a slug each, documented at ``/problems/{slug}``.
TYPES: dict[str, tuple[int, str, str]] = {
    "malformed-request": (
        400,
        "Malformed request",
        "The request could not be read: a missing or broken body, form or parameter.",
    ),
    "bad-signature": (
        401,
        "Bad or missing signature",
        "The webhook body must carry a valid HMAC-SHA256 signature of the shared secret.",
    ),
    "not-found": (404, "Not found", "There is nothing at this address."),
    "method-not-allowed": (405, "Method not allowed", "This address does not take that method."),
    "replayed-delivery": (
        409,
        "Replayed delivery",
        "A webhook delivery id is spent by a 2xx answer, and refused again within five minutes.",
    ),
    "request-timeout": (
        408,
        "Request timeout",
        "The request body did not arrive in time: nothing came for ANIMSDL_BODY_TIMEOUT_SECONDS, "
        "or it was still arriving after ANIMSDL_MAX_REQUEST_SECONDS.",
    ),
    "body-too-large": (
        413,
        "Body too large",
        "The request body, or what it decodes to, is over the configured limit (ANIMSDL_MAX_BODY_BYTES).",
    ),
    "unsupported-media-type": (
        415,
        "Unsupported media type",
        "Send SDL as text/plain, application/octet-stream or multipart/form-data, with no content "
        "coding or gzip.",
    ),
    "unprocessable": (
        422,
        "Unprocessable request",
        "The request was read but its options cannot be carried out.",
    ),
    "internal-error": (
        500,
        "Internal error",
        "Something went wrong on the server; the request id identifies it in the logs.",
    ),
    "unavailable": (
        503,
        "Service unavailable",
        "The service cannot take this request now (for the webhook: no secret is configured, or "
        "the spent delivery ids cannot be consulted).",
    ),
    "deadline-exceeded": (
        503,
        "Deadline exceeded",
        "The request took longer than the server gives one (ANIMSDL_MAX_REQUEST_SECONDS) and was "
        "stopped; Retry-After says when the work that was holding the server has stopped too.",
    ),
}


class Problem(BaseModel):
    """RFC 9457 problem details, with extension members that programs read instead of ``detail``.

    An extension member is named for the limit or value it carries (``max_bytes`` on a 413,
    ``max_files`` when too many files were sent), so a client never parses the human message.
    """

    model_config = ConfigDict(extra="allow")

    type: str = Field(
        examples=["/problems/body-too-large"], description="a URI reference naming the problem type"
    )
    title: str = Field(examples=["Body too large"])
    status: int = Field(examples=[413])
    detail: str = Field(examples=["the body is over the limit of 16777216 bytes"])
    instance: str | None = Field(None, description="the request path")
    request_id: str | None = Field(None, description="echoed in the X-Request-ID header")
    errors: list[dict[str, Any]] | None = Field(None, description="what was invalid, for 400 and 422")
    max_bytes: int | None = Field(None, description="with a 413: the largest body accepted, in bytes")
    max_files: int | None = Field(None, description="when too many files were sent: how many are accepted")
    max_samples: int | None = Field(
        None, description="when too many samples were asked: how many are allowed"
    )
    path: str | None = Field(
        None, description="when two files of one request have the same path: that path, normalised"
    )
    max_id_characters: int | None = Field(
        None,
        description="when a document model would be out of proportion to its file: the characters "
        f"of node ids it may hold ({ID_CHARACTERS_PER_BYTE} a byte of the file, at least "
        f"{ID_CHARACTERS_AT_LEAST:,})",
    )
    max_request_seconds: float | None = Field(
        None, description="with a 503 or 408 past the deadline: the time a request may take, in seconds"
    )
    body_timeout_seconds: float | None = Field(
        None, description="with a 408: the longest wait for the next piece of the body, in seconds"
    )


class ProblemError(Exception):
    """Raise to answer with a problem; ``kind`` is a key of ``TYPES``."""

    def __init__(
        self,
        kind: str,
        detail: str,
        *,
        errors: list[dict[str, Any]] | None = None,
        headers: dict[str, str] | None = None,
        extensions: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(detail)
        self.kind = kind
        self.detail = detail
        self.errors = errors
        self.headers = headers or {}
        self.extensions = extensions or {}


def _kind_for(status: int) -> str:
    return next(
        (k for k, (s, _, _) in TYPES.items() if s == status),
        "malformed-request" if status < 500 else "internal-error",
    )


def problem_response(
    request: Request,
    kind: str,
    detail: str,
    *,
    errors: list[dict[str, Any]] | None = None,
    headers: dict[str, str] | None = None,
    extensions: dict[str, Any] | None = None,
) -> JSONResponse:
    status, title, _ = TYPES[kind]
    body = Problem(
        type=f"/problems/{kind}",
        title=title,
        status=status,
        detail=detail,
        instance=request.url.path,
        request_id=getattr(request.state, "request_id", None),
        errors=errors,
        **(extensions or {}),
    )
    return JSONResponse(
        body.model_dump(exclude_none=True), status_code=status, media_type=PROBLEM_JSON, headers=headers
    )


def install(app: FastAPI) -> None:
    @app.exception_handler(ProblemError)
    async def _problem(request: Request, error: ProblemError) -> JSONResponse:
        return problem_response(
            request,
            error.kind,
            error.detail,
            errors=error.errors,
            headers=error.headers,
            extensions=error.extensions,
        )

    @app.exception_handler(SamplingError)
    async def _sampling(request: Request, error: SamplingError) -> JSONResponse:
        if isinstance(error, TooManySamples):
            return problem_response(
                request,
                "unprocessable",
                f"{error} (ANIMSDL_MAX_SAMPLES)",
                extensions={"max_samples": error.limit},
            )
        return problem_response(request, "unprocessable", str(error))

    @app.exception_handler(ModelTooLarge)
    async def _model_too_large(request: Request, error: ModelTooLarge) -> JSONResponse:
        return problem_response(
            request, "unprocessable", str(error), extensions={"max_id_characters": error.limit}
        )

    @app.exception_handler(DuplicatePath)
    async def _duplicate_path(request: Request, error: DuplicatePath) -> JSONResponse:
        return problem_response(request, "malformed-request", str(error), extensions={"path": error.path})

    @app.exception_handler(UnknownRule)
    async def _unknown_rule(request: Request, error: UnknownRule) -> JSONResponse:
        return problem_response(request, "not-found", str(error))

    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, error: RequestValidationError) -> JSONResponse:
        errors = [
            {"loc": list(e.get("loc", ())), "msg": str(e.get("msg", "")), "type": str(e.get("type", ""))}
            for e in error.errors()
        ]
        where = ", ".join(".".join(str(p) for p in e["loc"]) for e in errors)
        kind = "unprocessable" if all(e["loc"][:1] == ["query"] for e in errors) else "malformed-request"
        return problem_response(request, kind, f"invalid request parameters: {where}", errors=errors)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, error: StarletteHTTPException) -> JSONResponse:
        detail = error.detail if isinstance(error.detail, str) else HTTPStatus(error.status_code).phrase
        return problem_response(
            request, _kind_for(error.status_code), detail, headers=dict(error.headers or {})
        )


def problem_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` entries for the problems an endpoint can answer with."""
    result: dict[int | str, dict[str, Any]] = {}
    for status in statuses:
        kind = _kind_for(status)
        result[status] = {
            "description": TYPES[kind][1],
            "content": {PROBLEM_JSON: {"schema": {"$ref": "#/components/schemas/Problem"}}},
        }
    return result
