"""The endpoints of the API (service contract §3), all answering with the shared documents."""

from __future__ import annotations

from collections.abc import Iterator
from enum import StrEnum
from typing import Annotated, Any

from fastapi import APIRouter, Query, Request
from fastapi.responses import Response, StreamingResponse

from .. import documents
from ..render import MEDIA_TYPES, REPORT_FORMATS, RenderContext
from ..render.samples import samples_csv, samples_json
from ..sdl.batch import Source, read_batch
from ..sdl.catalogue import RULES, Rule
from ..sdl.reading import Result
from ..sdl.sampling import SampleRequest, SampleRun, SamplingError, parse_times, prepare
from ..settings import Settings
from . import metrics
from .cache import ReadCache
from .inputs import Upload, read_uploads
from .params import JSON_REPORT, FailOn, Offload, ReportFormat, report_response
from .problems import ProblemError, problem_responses

__all__ = ["build_router", "find_rule"]

class SampleFormat(StrEnum):
    json = "json"
    csv = "csv"


_EXAMPLE = (
    'DEFINITION\nparameter_curve walk ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (\n'
    "  parameter_vertex(1, 0, TAN_FLAT, (-1, 0), TAN_FLAT, (1, 0)),\n"
    "  parameter_vertex(30, 10, TAN_FLAT, (-1, 0), TAN_FLAT, (1, 0)) ) );\n"
    'HIERARCHY\n{ type "Dag Node" ( box ); channel "X Translate" ( walk ); }\n'
)

_POSITION = {"line": 27, "column": 61, "offset": 1061}
_REPORT_EXAMPLE = {
    "valid": False,
    "files": [
        {
            "path": "ik-manual.sdl",
            "valid": False,
            "summary": {"errors": 1, "warnings": 0, "infos": 0},
            "diagnostics": [
                {
                    "code": "SDL201", "severity": "error",
                    "message": "expected ';' after the type statement, found ':'",
                    "range": {"start": _POSITION, "end": {**_POSITION, "column": 62, "offset": 1062}},
                    "hint": "replace ':' with ';'", "related": [], "where": "ik.1", "url": "/rules/SDL201",
                }
            ],
        }
    ],
}

#: The request body of the endpoints that take SDL: raw text or multipart ``file`` parts.
SDL_BODY: dict[str, Any] = {
    "requestBody": {
        "required": True,
        "description": "The SDL file itself (name it with `?filename=`), or `file` parts of a form.",
        "content": {
            "text/plain": {"schema": {"type": "string"}, "example": _EXAMPLE},
            "application/octet-stream": {"schema": {"type": "string", "format": "binary"}},
            "multipart/form-data": {
                "schema": {
                    "type": "object",
                    "properties": {"file": {"type": "array", "items": {"type": "string", "format": "binary"}}},
                    "required": ["file"],
                }
            },
        },
    }
}

Filename = Annotated[str | None, Query(description="names a raw body in reports (default `input.sdl`)", max_length=500)]


def _count(results: list[Result]) -> None:
    for result in results:
        metrics.FILES.labels("valid" if result.valid else "invalid").inc()
        for diagnostic in result.diagnostics:
            metrics.DIAGNOSTICS.labels(diagnostic.severity.value).inc()


def _one(uploads: list[Upload]) -> Upload:
    if len(uploads) != 1:
        raise ProblemError("malformed-request", f"this endpoint takes one file; {len(uploads)} were sent")
    return uploads[0]


#: Samples below which a response is made whole rather than streamed.
_WHOLE_BODY_SAMPLES = 200_000


def _batched(chunks: Iterator[str], size: int = 1 << 20) -> Iterator[str]:
    """The text of ``chunks`` in pieces of about ``size`` characters."""
    pending: list[str] = []
    length = 0
    for chunk in chunks:
        pending.append(chunk)
        length += len(chunk)
        if length >= size:
            yield "".join(pending)
            pending.clear()
            length = 0
    if pending:
        yield "".join(pending)


def _times(text: str | None) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        return parse_times(text)
    except SamplingError as error:
        raise ProblemError("unprocessable", str(error)) from error


def build_router(settings: Settings, off_loop: Offload) -> APIRouter:
    router = APIRouter()
    limits = settings.limits
    cache = ReadCache(settings.cache_entries)
    render_context = RenderContext(settings.public_url.rstrip("/"))

    def _read_uploads(uploads: list[Upload]) -> list[Result]:
        """One file alone comes from the cache; several are read together (their #include lines
        resolve against one another)."""
        if len(uploads) == 1:
            return [cache.read(uploads[0].data, uploads[0].name, limits)]
        return read_batch([Source(u.name, u.data) for u in uploads], limits)

    async def uploads_of(request: Request) -> list[Upload]:
        return await read_uploads(request, settings.max_body_bytes, settings.max_files, "input.sdl")

    @router.post(
        "/v1/validate",
        tags=["check"],
        summary="Validate one or more files",
        description=(
            "Checks every file and answers with a validation report: per file its validity, counts by "
            "severity and diagnostics sorted by position. A document's problems are diagnostics in a 200 "
            "report; with `fail_on` a failing report is answered with 422 and the same body."
        ),
        response_model=documents.ValidationReport,
        responses={
            200: {
                "description": "The report, in the requested format",
                "content": {
                    "application/json": {"example": _REPORT_EXAMPLE},
                    **{m.split(";")[0]: {} for m in sorted(set(MEDIA_TYPES.values()) - {"application/json"})},
                },
            },
            422: {"description": "With `fail_on`: the report fails (same body), or the options are invalid", "model": documents.ValidationReport},
            **problem_responses(400, 413, 415),
        },
        openapi_extra=SDL_BODY,
    )
    async def validate(
        request: Request,
        filename: Filename = None,
        format: Annotated[ReportFormat, Query(description="the report's format")] = JSON_REPORT,
        fail_on: Annotated[FailOn | None, Query(description="answer 422 when anything is at or above this level")] = None,
    ) -> Response:
        uploads = await uploads_of(request)

        def work() -> tuple[documents.ValidationReport, str]:
            """Reading, the report and its rendering in one trip to the thread pool: each trip
            costs a context switch that is a large part of a small file's whole answer."""
            results = _read_uploads(uploads)
            _count(results)
            report = documents.validation_report(results)
            return report, REPORT_FORMATS[format.value](report, render_context)

        report, body = await off_loop(work)
        return report_response(report, body, format, fail_on)

    @router.post(
        "/v1/parse",
        tags=["check"],
        summary="The document model of one file",
        description="Curves, actions, IK handles, the hierarchy with node ids, skipped declarations and the diagnostics.",
        response_model=documents.DocumentModel,
        responses=problem_responses(400, 413, 415),
        openapi_extra=SDL_BODY,
    )
    async def parse(request: Request, filename: Filename = None) -> Response:
        upload = _one(await uploads_of(request))

        def work() -> str:
            result = cache.read(upload.data, upload.name, limits)
            _count([result])
            return documents.to_json(documents.document_model(result))

        return Response(await off_loop(work), media_type="application/json")

    @router.post(
        "/v1/evaluate",
        tags=["evaluate"],
        summary="Sample the channels of one file",
        description=(
            "Values of every channel (and, on request, of every parameter curve on its own) at explicit "
            "times or over a range. Without times or range: the file's range, step 1. A channel whose "
            "actions are broken has `values: null` and the codes explaining why."
        ),
        response_model=documents.SamplesModel,
        responses={200: {"content": {"text/csv": {}}}, **problem_responses(400, 413, 415, 422)},
        openapi_extra=SDL_BODY,
    )
    async def evaluate(
        request: Request,
        filename: Filename = None,
        times: Annotated[str | None, Query(description="explicit times, comma-separated", examples=["1,2.5,7"])] = None,
        start: Annotated[float | None, Query(description="first time of a range")] = None,
        end: Annotated[float | None, Query(description="last time of a range (included when on the grid)")] = None,
        step: Annotated[float | None, Query(description="spacing of a range (default 1)")] = None,
        count: Annotated[int | None, Query(description="number of times from start to end, instead of step")] = None,
        node: Annotated[list[str] | None, Query(description="only these node ids (repeatable)")] = None,
        channel: Annotated[list[str] | None, Query(description="only these channels (repeatable)")] = None,
        actions: Annotated[bool, Query(description="also each parameter curve on its own")] = False,
        format: Annotated[SampleFormat, Query(description="json or csv")] = SampleFormat.json,
    ) -> Response:
        upload = _one(await uploads_of(request))
        sample = SampleRequest(
            times=_times(times), start=start, end=end, step=step, count=count,
            nodes=tuple(node or ()), channels=tuple(channel or ()), actions=actions,
        )

        def work() -> tuple[Result, SampleRun]:
            result = cache.read(upload.data, upload.name, limits)
            _count([result])
            try:
                return result, prepare(result, sample, max_times=settings.max_samples)
            except SamplingError as error:
                raise ProblemError("unprocessable", str(error)) from error

        result, run = await off_loop(work)
        if run.count > settings.max_samples:
            columns = len(run.channels) + len(run.actions)
            raise ProblemError(
                "unprocessable",
                f"{len(run.times)} times x {columns} channels = {run.count} samples is over the limit of "
                f"{settings.max_samples} (ANIMSDL_MAX_SAMPLES)",
            )
        chunks: Iterator[str] = samples_csv(run) if format is SampleFormat.csv else samples_json(run, result.source)
        media = "text/csv; charset=utf-8" if format is SampleFormat.csv else "application/json"
        if run.count <= _WHOLE_BODY_SAMPLES:
            return Response(await off_loop(lambda: "".join(chunks)), media_type=media)
        # Each chunk of a streamed body crosses to the thread pool and back: send big ones.
        return StreamingResponse(_batched(chunks), media_type=media)

    @router.get("/v1/rules", tags=["rules"], summary="The diagnostic catalogue", response_model=documents.RuleList)
    async def rules() -> documents.RuleList:
        return documents.RuleList(rules=documents.all_rules())

    @router.get(
        "/v1/rules/{code}", tags=["rules"], summary="One diagnostic", response_model=documents.RuleModel,
        responses=problem_responses(404),
    )
    async def rule(code: str) -> documents.RuleModel:
        return documents.rule_model(find_rule(code))

    @router.get("/healthz", tags=["operations"], summary="Liveness")
    async def healthz() -> dict[str, str]:
        return {"status": "ok"}

    @router.get("/readyz", tags=["operations"], summary="Readiness", responses=problem_responses(503))
    async def readyz(request: Request) -> dict[str, str]:
        if not getattr(request.app.state, "ready", False):
            raise ProblemError("unavailable", "the service is starting or stopping")
        return {"status": "ready"}

    @router.get(
        "/metrics", tags=["operations"], summary="Prometheus metrics", response_class=Response,
        responses={200: {"content": {metrics.CONTENT_TYPE_LATEST: {}}, "description": "The text exposition format"}},
    )
    async def prometheus() -> Response:
        return Response(metrics.render(), media_type=metrics.CONTENT_TYPE_LATEST)

    return router


def find_rule(code: str) -> Rule:
    rule = RULES.get(code.upper())
    if rule is None:
        raise ProblemError("not-found", f"no diagnostic {code!r}: codes are SDL001 to SDL421, listed at /v1/rules")
    return rule
