"""The HTTP API through httpx against the app: every endpoint and every error path."""

from __future__ import annotations

import json
import logging
from collections.abc import AsyncIterator
from pathlib import Path

import httpx
import pytest

from animsdl.app import create_app
from animsdl.sdl.catalogue import RULES
from animsdl.settings import Settings

from .conftest import FIXTURES
from .test_operations_cache import counted_reads

pytestmark = pytest.mark.anyio

CYLINDER = (FIXTURES / "valid" / "cylinder.sdl").read_bytes()
IK_MANUAL = (FIXTURES / "invalid" / "ik-manual.sdl").read_bytes()
TEXT = {"content-type": "text/plain"}


def client_for(settings: Settings) -> httpx.AsyncClient:
    return httpx.AsyncClient(
        transport=httpx.ASGITransport(app=create_app(settings)), base_url="http://animsdl.test"
    )


def assert_problem(response: httpx.Response, status: int, kind: str) -> dict[str, object]:
    assert response.status_code == status
    assert response.headers["content-type"] == "application/problem+json"
    problem = response.json()
    assert (problem["status"], problem["type"]) == (status, f"/problems/{kind}")
    assert {"title", "detail"} <= set(problem)
    assert problem["request_id"] == response.headers["x-request-id"]
    return problem


async def test_health_and_readiness(api: httpx.AsyncClient) -> None:
    assert (await api.get("/healthz")).json() == {"status": "ok"}
    assert (await api.get("/readyz")).json() == {"status": "ready"}


async def test_not_ready_before_startup() -> None:
    async with client_for(Settings()) as client:
        assert_problem(await client.get("/readyz"), 503, "unavailable")


async def test_not_ready_when_the_state_folder_is_gone(tmp_path: Path) -> None:
    """The spent delivery ids cannot be kept: readiness says so rather than every delivery."""
    folder = tmp_path / "state"
    app = create_app(Settings(state_dir=str(folder)))
    transport = httpx.ASGITransport(app=app)
    async with (
        app.router.lifespan_context(app),
        httpx.AsyncClient(transport=transport, base_url="http://t") as client,
    ):
        assert (await client.get("/readyz")).status_code == 200
        folder.rmdir()
        problem = assert_problem(await client.get("/readyz"), 503, "unavailable")
        assert "state folder" in str(problem["detail"])


async def test_validate_raw_text_names_it_with_filename(api: httpx.AsyncClient) -> None:
    response = await api.post("/v1/validate?filename=ik-manual.sdl", content=IK_MANUAL, headers=TEXT)
    report = response.json()
    assert response.status_code == 200 and report["valid"] is False
    (file,) = report["files"]
    assert file["path"] == "ik-manual.sdl"
    assert [(d["code"], d["range"]["start"]["line"], d["where"]) for d in file["diagnostics"]] == [
        ("SDL201", 27, "ik.1"),
        ("SDL201", 29, "ik.1"),
    ]


async def test_validate_octet_stream_and_no_content_type(api: httpx.AsyncClient) -> None:
    for headers in ({"content-type": "application/octet-stream"}, {}):
        response = await api.post("/v1/validate", content=CYLINDER, headers=headers)
        assert response.status_code == 200 and response.json()["files"][0]["path"] == "input.sdl"


async def test_a_windows_1252_body_is_read_as_text_with_one_warning(api: httpx.AsyncClient) -> None:
    body = (FIXTURES / "invalid" / "sdl003-windows-1252.sdl").read_bytes()
    for files in ({"content": body, "headers": TEXT}, {"files": [("file", ("w.sdl", body))]}):
        report = (await api.post("/v1/validate", **files)).json()
        (file,) = report["files"]
        assert report["valid"] is True
        assert [(d["code"], d["range"]["start"]["column"]) for d in file["diagnostics"]] == [("SDL003", 8)]


async def test_validate_several_multipart_files(api: httpx.AsyncClient) -> None:
    files = [("file", ("cylinder.sdl", CYLINDER)), ("file", ("ik-manual.sdl", IK_MANUAL))]
    report = (await api.post("/v1/validate", files=files)).json()
    assert [(f["path"], f["valid"]) for f in report["files"]] == [
        ("cylinder.sdl", True),
        ("ik-manual.sdl", False),
    ]
    assert report["valid"] is False


async def test_validate_text_format(api: httpx.AsyncClient) -> None:
    response = await api.post("/v1/validate?format=text&filename=ik.sdl", content=IK_MANUAL, headers=TEXT)
    assert response.headers["content-type"].startswith("text/plain")
    assert response.text.splitlines()[0].startswith("ik.sdl:27:61: error: ")


@pytest.mark.parametrize(
    ("body", "fail_on", "status"),
    [
        (CYLINDER, "error", 200),
        (IK_MANUAL, "error", 422),
        (IK_MANUAL, "warning", 422),
        (IK_MANUAL, None, 200),
    ],
)
async def test_fail_on_answers_422_with_the_same_report(
    api: httpx.AsyncClient, body: bytes, fail_on: str | None, status: int
) -> None:
    query = f"?fail_on={fail_on}" if fail_on else ""
    response = await api.post(f"/v1/validate{query}", content=body, headers=TEXT)
    assert response.status_code == status
    assert response.headers["content-type"] == "application/json"
    assert "files" in response.json()


async def test_fail_on_warning_fails_on_warnings_only_when_asked(api: httpx.AsyncClient) -> None:
    warning = (FIXTURES / "invalid" / "sdl405-unknown-item-type.sdl").read_bytes()
    assert (await api.post("/v1/validate?fail_on=error", content=warning, headers=TEXT)).status_code == 200
    assert (await api.post("/v1/validate?fail_on=warning", content=warning, headers=TEXT)).status_code == 422


async def test_unsupported_media_type(api: httpx.AsyncClient) -> None:
    problem = assert_problem(
        await api.post("/v1/validate", content=b"{}", headers={"content-type": "application/json"}),
        415,
        "unsupported-media-type",
    )
    assert "text/plain" in str(problem["detail"])


async def test_body_over_the_limit_is_413_and_says_the_limit() -> None:
    async with client_for(Settings(max_body_bytes=1000)) as client:
        problem = assert_problem(
            await client.post("/v1/validate", content=CYLINDER, headers=TEXT), 413, "body-too-large"
        )
        assert "1000 bytes" in str(problem["detail"])
        assert problem["max_bytes"] == 1000


async def test_body_limit_stops_reading_a_stream_without_length() -> None:
    sent = 0

    async def endless() -> AsyncIterator[bytes]:
        nonlocal sent
        while sent < 1 << 30:
            sent += 1 << 16
            yield b" " * (1 << 16)

    async with client_for(Settings(max_body_bytes=1 << 20)) as client:
        response = await client.post("/v1/validate", content=endless(), headers=TEXT)
    assert_problem(response, 413, "body-too-large")
    assert sent <= (1 << 20) + 2 * (1 << 16)


async def test_malformed_multipart(api: httpx.AsyncClient) -> None:
    headers = {"content-type": "multipart/form-data; boundary=xyz"}
    assert_problem(
        await api.post("/v1/validate", content=b"--xyz\r\nbroken", headers=headers), 400, "malformed-request"
    )
    response = await api.post("/v1/validate", data={"note": "no file"}, files={"other": ("a.sdl", b"x")})
    assert_problem(response, 400, "malformed-request")


async def test_too_many_files() -> None:
    async with client_for(Settings(max_files=2)) as client:
        files = [("file", (f"f{i}.sdl", CYLINDER)) for i in range(3)]
        problem = assert_problem(await client.post("/v1/validate", files=files), 422, "unprocessable")
        assert "limit of 2" in str(problem["detail"])
        assert problem["max_files"] == 2


async def test_invalid_parameters_are_problems(api: httpx.AsyncClient) -> None:
    problem = assert_problem(
        await api.post("/v1/validate?format=yaml", content=CYLINDER, headers=TEXT), 422, "unprocessable"
    )
    assert problem["errors"] and "format" in str(problem["detail"])
    assert_problem(
        await api.post("/v1/evaluate?start=abc", content=CYLINDER, headers=TEXT), 422, "unprocessable"
    )


async def test_parse_gives_the_document_model(api: httpx.AsyncClient) -> None:
    model = (await api.post("/v1/parse?filename=cylinder.sdl", content=CYLINDER, headers=TEXT)).json()
    assert model["path"] == "cylinder.sdl" and model["valid"] is True
    cv = model["hierarchy"][4]
    assert (cv["id"], cv["parent"], cv["depth"], cv["children"]) == ("0.2.0", "0.2", 2, [])
    assert model["curves"][0]["length"] == pytest.approx(9.922803609911758, rel=1e-12)


async def test_parse_without_vertices_leaves_only_the_vertices_out(api: httpx.AsyncClient) -> None:
    """The small first model the page asks for: the same document, every parameter curve's
    vertices empty."""
    whole = (await api.post("/v1/parse", content=CYLINDER, headers=TEXT)).json()
    light = (await api.post("/v1/parse?vertices=false", content=CYLINDER, headers=TEXT)).json()
    curves = [a for a in whole["actions"] if a["kind"] == "parameter_curve"]
    assert curves and all(a["vertices"] for a in curves)
    emptied = [{**a, "vertices": []} if a["kind"] == "parameter_curve" else a for a in whole["actions"]]
    assert light == {**whole, "actions": emptied}


async def test_parse_takes_one_file(api: httpx.AsyncClient) -> None:
    files = [("file", ("a.sdl", CYLINDER)), ("file", ("b.sdl", CYLINDER))]
    assert_problem(await api.post("/v1/parse", files=files), 400, "malformed-request")


INCLUDES = FIXTURES / "valid" / "include-resolution"


def _scene_with_its_includes(include: str) -> list[tuple[str, tuple[str, bytes]]]:
    return [
        ("file", ("scene.sdl", (INCLUDES / "scene.sdl").read_bytes())),
        (include, ("lib/walk.sdl", (INCLUDES / "lib" / "walk.sdl").read_bytes())),
        (include, ("lib/constants.sdl", (INCLUDES / "lib" / "constants.sdl").read_bytes())),
    ]


async def test_parse_and_evaluate_resolve_includes_among_include_parts(api: httpx.AsyncClient) -> None:
    alone = (await api.post("/v1/parse", files=_scene_with_its_includes("file")[:1])).json()
    assert alone["valid"] is False and {d["code"] for d in alone["diagnostics"]} >= {"SDL106"}
    model = (await api.post("/v1/parse", files=_scene_with_its_includes("include"))).json()
    assert (model["path"], model["valid"], model["diagnostics"]) == ("scene.sdl", True, [])
    samples = (await api.post("/v1/evaluate?times=1,10", files=_scene_with_its_includes("include"))).json()
    assert [(c["channel"], c["values"]) for c in samples["channels"]] == [
        ("X Translate", [0.0, 5.0]),
        ("Y Translate", [10.0, 10.0]),
    ]


@pytest.mark.parametrize("path", ["/v1/validate", "/v1/format", "/v1/bake"])
async def test_an_include_part_is_refused_where_it_is_not_read(api: httpx.AsyncClient, path: str) -> None:
    assert_problem(await api.post(path, files=_scene_with_its_includes("include")), 400, "malformed-request")


async def test_evaluate_json_and_csv(api: httpx.AsyncClient) -> None:
    samples = (
        await api.post(
            "/v1/evaluate?times=1,15.5,40&channel=X%20Scale&actions=true", content=CYLINDER, headers=TEXT
        )
    ).json()
    assert samples["channels"][0]["values"] == [1.0, 2.5, 4.0]
    assert len(samples["actions"]) == 7
    response = await api.post(
        "/v1/evaluate?start=1&end=2&step=0.5&node=0.0&format=csv", content=CYLINDER, headers=TEXT
    )
    assert response.headers["content-type"].startswith("text/csv")
    rows = [line.split(",") for line in response.text.splitlines()]
    as_json = (
        await api.post("/v1/evaluate?start=1&end=2&step=0.5&node=0.0", content=CYLINDER, headers=TEXT)
    ).json()
    assert rows[0] == ["time", "0.0/Z Rotate"]
    assert [[float(v) for v in row] for row in rows[1:]] == [
        list(p) for p in zip(as_json["times"], as_json["channels"][0]["values"], strict=True)
    ]


async def test_evaluate_refuses_absurd_requests(api: httpx.AsyncClient) -> None:
    for query in ("step=0", "start=5&end=1", "times=1,x", "node=9.9", "count=0", "step=1&count=3"):
        assert_problem(
            await api.post(f"/v1/evaluate?{query}", content=CYLINDER, headers=TEXT), 422, "unprocessable"
        )


async def test_evaluate_sample_limit_names_the_numbers() -> None:
    async with client_for(Settings(max_samples=100)) as client:
        problem = assert_problem(
            await client.post("/v1/evaluate?start=0&end=99", content=CYLINDER, headers=TEXT),
            422,
            "unprocessable",
        )
    assert str(problem["detail"]).startswith("100 times x 8 channels = 800 samples is over the limit of 100")
    assert problem["max_samples"] == 100


async def test_evaluate_sample_limit_refuses_a_long_range_before_making_its_times() -> None:
    """50 million times would be 400 MB made only to be refused: the limit is applied first."""
    async with client_for(Settings(max_samples=100)) as client:
        for query in ("start=0&end=50000000", "count=50000000", "times=" + ",".join(["1"] * 101)):
            response = await client.post(f"/v1/evaluate?{query}", content=CYLINDER, headers=TEXT)
            assert "more than 100" in str(assert_problem(response, 422, "unprocessable")["detail"])


async def test_rules_catalogue(api: httpx.AsyncClient) -> None:
    rules = (await api.get("/v1/rules")).json()["rules"]
    assert [r["code"] for r in rules] == list(RULES) and rules[0]["code"] == "SDL001"
    one = (await api.get("/v1/rules/sdl324")).json()
    assert (one["code"], one["severity"], one["url"]) == ("SDL324", "warning", "/rules/SDL324")
    assert_problem(await api.get("/v1/rules/SDL999"), 404, "not-found")


async def test_rule_and_problem_pages(api: httpx.AsyncClient) -> None:
    page = await api.get("/rules/SDL201")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert "expected token missing" in page.text and "<h1>SDL201" in page.text
    assert (await api.get("/problems/body-too-large")).status_code == 200
    assert_problem(await api.get("/problems/nothing"), 404, "not-found")


async def test_unknown_paths_and_methods_are_problems(api: httpx.AsyncClient) -> None:
    assert_problem(await api.get("/v2/anything"), 404, "not-found")
    assert_problem(await api.get("/v1/validate"), 405, "method-not-allowed")


async def test_request_id_is_echoed_or_made(api: httpx.AsyncClient) -> None:
    given = await api.get("/healthz", headers={"x-request-id": "build-42.step-7"})
    assert given.headers["x-request-id"] == "build-42.step-7"
    made = await api.get("/healthz", headers={"x-request-id": "bad id with spaces"})
    assert len(made.headers["x-request-id"]) == 32


async def test_unexpected_errors_are_500_problems_without_traceback(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    def explode(*args: object, **kwargs: object) -> None:
        raise RuntimeError("secret internals")

    monkeypatch.setattr("animsdl.operations.cache.read", explode)
    with caplog.at_level(logging.ERROR, logger="animsdl.api"):
        async with client_for(Settings()) as api:
            response = await api.post("/v1/validate", content=CYLINDER, headers=TEXT)
    problem = assert_problem(response, 500, "internal-error")
    assert "secret" not in response.text and "Traceback" not in response.text
    (record,) = [r for r in caplog.records if r.name == "animsdl.api"]
    assert record.request_id == problem["request_id"] and record.exc_info is not None  # type: ignore[attr-defined]


async def test_each_request_is_logged_as_one_line(
    api: httpx.AsyncClient, caplog: pytest.LogCaptureFixture
) -> None:
    from animsdl.api.logs import JsonFormatter

    with caplog.at_level(logging.INFO, logger="animsdl.access"):
        response = await api.post("/v1/validate", content=CYLINDER, headers=TEXT)
    (record,) = [r for r in caplog.records if r.name == "animsdl.access"]
    line = json.loads(JsonFormatter().format(record))
    assert line["request_id"] == response.headers["x-request-id"]
    assert (line["route"], line["status"], line["method"]) == ("/v1/validate", 200, "POST")
    assert line["duration_ms"] >= 0


async def test_metrics_count_requests_files_and_diagnostics(api: httpx.AsyncClient) -> None:
    def value(text: str, prefix: str) -> float:
        return sum(float(line.rsplit(" ", 1)[1]) for line in text.splitlines() if line.startswith(prefix))

    before = (await api.get("/metrics")).text
    await api.post("/v1/validate", content=IK_MANUAL, headers=TEXT)
    after = (await api.get("/metrics")).text
    requests = 'animsdl_http_requests_total{method="POST",route="/v1/validate",status="200"}'
    assert value(after, requests) == value(before, requests) + 1
    errors = 'animsdl_diagnostics_total{severity="error"}'
    assert value(after, errors) == value(before, errors) + 2
    assert (
        value(after, 'animsdl_files_total{outcome="invalid"}')
        == value(before, 'animsdl_files_total{outcome="invalid"}') + 1
    )
    assert "animsdl_http_request_duration_seconds_bucket" in after


async def test_cors_origins_are_configurable() -> None:
    async with client_for(Settings(cors_origins="https://studio.example")) as client:
        allowed = await client.options(
            "/v1/validate",
            headers={"origin": "https://studio.example", "access-control-request-method": "POST"},
        )
        assert allowed.headers["access-control-allow-origin"] == "https://studio.example"
        other = await client.get("/healthz", headers={"origin": "https://elsewhere.example"})
        assert "access-control-allow-origin" not in other.headers


async def test_the_same_file_is_read_once(monkeypatch: pytest.MonkeyPatch) -> None:
    reads = counted_reads(monkeypatch)
    async with client_for(Settings()) as client:
        first = await client.post("/v1/validate?filename=a.sdl", content=IK_MANUAL, headers=TEXT)
        second = await client.post("/v1/validate?filename=a.sdl", content=IK_MANUAL, headers=TEXT)
        renamed = await client.post("/v1/validate?filename=b.sdl", content=IK_MANUAL, headers=TEXT)
    assert first.json() == second.json() and renamed.json()["files"][0]["path"] == "b.sdl"
    assert reads == ["a.sdl", "b.sdl"]
    async with client_for(Settings(cache_entries=0)) as client:
        await client.post("/v1/validate?filename=a.sdl", content=IK_MANUAL, headers=TEXT)
        await client.post("/v1/validate?filename=a.sdl", content=IK_MANUAL, headers=TEXT)
    assert reads == ["a.sdl", "b.sdl", "a.sdl", "a.sdl"]


async def test_a_big_file_is_read_once_for_the_pages_three_requests(monkeypatch: pytest.MonkeyPatch) -> None:
    """validate, parse, evaluate of the same 600 KB, as the page sends them: one read; none
    kept with ANIMSDL_CACHE_BYTES=0."""
    from bench.sdlgen import generate

    reads = counted_reads(monkeypatch)
    big = generate(600_000).encode()
    for settings, expected in ((Settings(), 1), (Settings(cache_bytes=0), 3)):
        reads.clear()
        async with client_for(settings) as client:
            for path in ("/v1/validate", "/v1/parse", "/v1/evaluate?count=3"):
                answer = await client.post(path, files={"file": ("big.sdl", big)})
                assert answer.status_code == 200
        assert reads == ["big.sdl"] * expected


@pytest.mark.parametrize(
    ("path", "query", "name"),
    [
        ("/v1/validate", "format=json&format=text", "format"),
        ("/v1/validate", "fail_on=error&fail_on=error", "fail_on"),
        ("/v1/evaluate", "start=1&start=2", "start"),
        ("/v1/parse", "filename=a.sdl&filename=b.sdl", "filename"),
    ],
)
async def test_a_single_valued_parameter_given_twice_is_a_422(
    api: httpx.AsyncClient, path: str, query: str, name: str
) -> None:
    problem = assert_problem(
        await api.post(f"{path}?{query}", content=CYLINDER, headers=TEXT), 422, "unprocessable"
    )
    assert problem["errors"] == [
        {"loc": ["query", name], "msg": "given 2 times; it takes one value", "type": "repeated_parameter"}
    ]


async def test_repeatable_parameters_may_repeat(api: httpx.AsyncClient) -> None:
    response = await api.post(
        "/v1/evaluate?times=1&channel=X%20Scale&channel=Y%20Translate&node=0&node=0.0",
        content=CYLINDER,
        headers=TEXT,
    )
    assert [c["channel"] for c in response.json()["channels"]] == ["Y Translate", "X Scale"]


async def test_a_missing_body_is_an_empty_file(api: httpx.AsyncClient) -> None:
    report = (await api.post("/v1/validate")).json()
    assert [d["code"] for d in report["files"][0]["diagnostics"]] == ["SDL002"]


async def test_format_answers_the_canonical_layout_as_text(api: httpx.AsyncClient) -> None:
    body = b'DEFINITION scalar  a=1;\nHIERARCHY {type "Dag Node"(n);channel "X Translate"(a);}'
    response = await api.post("/v1/format?filename=a.sdl", content=body, headers=TEXT)
    assert response.status_code == 200
    assert response.headers["content-type"] == "text/plain; charset=utf-8"
    assert response.text == (
        'DEFINITION\nscalar a = 1;\nHIERARCHY\n{\n    type "Dag Node" (n);\n    channel "X Translate" (a);\n}\n'
    )
    multipart = await api.post("/v1/format", files=[("file", ("a.sdl", body))])
    assert multipart.text == response.text
    again = await api.post("/v1/format", content=response.content, headers=TEXT)
    assert again.text == response.text


async def test_format_of_a_file_with_errors_is_422_with_its_report(api: httpx.AsyncClient) -> None:
    response = await api.post("/v1/format?filename=ik-manual.sdl", content=IK_MANUAL, headers=TEXT)
    assert response.status_code == 422 and response.headers["content-type"] == "application/json"
    report = response.json()
    assert report["valid"] is False and report["files"][0]["path"] == "ik-manual.sdl"
    assert report["files"][0]["diagnostics"][0]["code"] == "SDL201"


async def test_format_takes_one_file_within_the_limits(api: httpx.AsyncClient) -> None:
    files = [("file", ("a.sdl", CYLINDER)), ("file", ("b.sdl", CYLINDER))]
    assert_problem(await api.post("/v1/format", files=files), 400, "malformed-request")
    async with client_for(Settings(max_body_bytes=1000)) as client:
        assert_problem(await client.post("/v1/format", content=CYLINDER, headers=TEXT), 413, "body-too-large")
