"""The signed CI webhook: signatures, timestamps, replays, batches and their limits."""

from __future__ import annotations

import base64
import json
import time
from collections.abc import AsyncIterator
from pathlib import Path

import httpx
import pytest

from animsdl.api.signing import DeliveryLog, sign
from animsdl.app import create_app
from animsdl.settings import Settings

from .conftest import FIXTURES

pytestmark = pytest.mark.anyio

SECRET = "s3cret-for-tests"
CYLINDER = (FIXTURES / "valid" / "cylinder.sdl").read_text()
IK_MANUAL = (FIXTURES / "invalid" / "ik-manual.sdl").read_text()


@pytest.fixture
def anyio_backend() -> str:
    return "asyncio"


def batch(*files: tuple[str, str], **extra: object) -> bytes:
    body = {
        "repository": "studio/shots",
        "commit": "4f2c9e1",
        "files": [{"path": p, "content": c} for p, c in files],
        **extra,
    }
    return json.dumps(body).encode()


def client(**settings: object) -> httpx.AsyncClient:
    app = create_app(Settings(webhook_secret=SECRET, **settings))
    return httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://animsdl.test")


async def post(
    api: httpx.AsyncClient,
    body: bytes,
    *,
    query: str = "",
    headers: dict[str, str] | None = None,
    secret: str = SECRET,
) -> httpx.Response:
    base = {"content-type": "application/json", "x-animsdl-signature-256": sign(secret, body)}
    return await api.post(f"/v1/webhooks/ci{query}", content=body, headers={**base, **(headers or {})})


@pytest.fixture
async def api() -> AsyncIterator[httpx.AsyncClient]:
    async with client() as api:
        yield api


async def test_a_signed_batch_gets_one_report(api: httpx.AsyncClient) -> None:
    response = await post(api, batch(("scenes/cylinder.sdl", CYLINDER), ("scenes/ik.sdl", IK_MANUAL)))
    report = response.json()
    assert response.status_code == 200
    assert (report["repository"], report["commit"], report["valid"]) == ("studio/shots", "4f2c9e1", False)
    assert [(f["path"], f["valid"]) for f in report["files"]] == [
        ("scenes/cylinder.sdl", True),
        ("scenes/ik.sdl", False),
    ]


async def test_github_signature_header_is_accepted(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    response = await api.post(
        "/v1/webhooks/ci",
        content=body,
        headers={"content-type": "application/json", "x-hub-signature-256": sign(SECRET, body)},
    )
    assert response.status_code == 200


def _problem(response: httpx.Response, status: int, kind: str) -> str:
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/problem+json"
    assert response.json()["type"] == f"/problems/{kind}"
    return str(response.json()["detail"])


async def test_unsigned_and_wrongly_signed_calls_are_401(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    missing = await api.post("/v1/webhooks/ci", content=body, headers={"content-type": "application/json"})
    assert "missing" in _problem(missing, 401, "bad-signature")
    assert "does not match" in _problem(await post(api, body, secret="not-the-secret"), 401, "bad-signature")
    tampered = await api.post(
        "/v1/webhooks/ci",
        content=body + b" ",
        headers={"content-type": "application/json", "x-animsdl-signature-256": sign(SECRET, body)},
    )
    _problem(tampered, 401, "bad-signature")
    garbage = await api.post(
        "/v1/webhooks/ci",
        content=body,
        headers={"content-type": "application/json", "x-animsdl-signature-256": "md5=abc"},
    )
    _problem(garbage, 401, "bad-signature")


async def test_stale_and_future_timestamps_are_refused(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    now = time.time()
    assert (await post(api, body, headers={"x-animsdl-timestamp": str(int(now - 60))})).status_code == 200
    assert "off" in _problem(
        await post(api, body, headers={"x-animsdl-timestamp": str(int(now - 301))}), 401, "bad-signature"
    )
    _problem(
        await post(api, body, headers={"x-animsdl-timestamp": str(int(now + 600))}), 401, "bad-signature"
    )
    _problem(await post(api, body, headers={"x-animsdl-timestamp": "yesterday"}), 401, "bad-signature")


async def test_a_delivery_is_accepted_once(api: httpx.AsyncClient) -> None:
    body = batch(("a.sdl", CYLINDER))
    assert (await post(api, body, headers={"x-animsdl-delivery": "d-1"})).status_code == 200
    _problem(await post(api, body, headers={"x-animsdl-delivery": "d-1"}), 409, "replayed-delivery")
    _problem(await post(api, body, headers={"x-github-delivery": "d-1"}), 409, "replayed-delivery")
    assert (await post(api, body, headers={"x-github-delivery": "d-2"})).status_code == 200


def test_delivery_ids_are_shared_through_a_folder_and_expire(tmp_path: Path) -> None:
    clock = [1000.0]
    first, second = (
        DeliveryLog(str(tmp_path), clock=lambda: clock[0]),
        DeliveryLog(str(tmp_path), clock=lambda: clock[0]),
    )
    assert first.first_time("x") and not second.first_time("x")
    clock[0] += 301
    assert second.first_time("x")
    memory = DeliveryLog(None, clock=lambda: clock[0])
    assert memory.first_time("y") and not memory.first_time("y")
    clock[0] += 301
    assert memory.first_time("y")


async def test_no_secret_configured_is_503() -> None:
    app = create_app(Settings(webhook_secret=None))
    async with httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://t") as api:
        body = batch(("a.sdl", CYLINDER))
        _problem(await post(api, body), 503, "unavailable")


async def test_formats_and_fail_on(api: httpx.AsyncClient) -> None:
    body = batch(("scenes/ik.sdl", IK_MANUAL))
    sarif = await post(api, body, query="?format=sarif")
    assert sarif.headers["content-type"].startswith("application/sarif+json")
    assert json.loads(sarif.text)["runs"][0]["results"][0]["ruleId"] == "SDL201"
    junit = await post(api, body, query="?format=junit")
    assert junit.text.lstrip().startswith("<?xml")
    github = await post(api, body, query="?format=github&fail_on=error")
    assert github.status_code == 422 and github.text.startswith("::error file=scenes/ik.sdl,line=27,col=61")
    assert (await post(api, batch(("a.sdl", CYLINDER)), query="?fail_on=warning")).status_code == 200


async def test_includes_resolve_among_the_batch_only(api: httpx.AsyncClient) -> None:
    library = "DEFINITION\nscalar stride = 5;\n"
    scene = '#include "lib/constants.sdl"\nDEFINITION\nHIERARCHY\n{ type "Dag Node" (); channel "X Translate" ( stride ); }\n'
    report = (await post(api, batch(("shot/scene.sdl", scene), ("shot/lib/constants.sdl", library)))).json()
    assert [d["code"] for d in report["files"][0]["diagnostics"]] == []
    alone = (await post(api, batch(("shot/scene.sdl", scene)))).json()
    assert [d["code"] for d in alone["files"][0]["diagnostics"]] == ["SDL106", "SDL302"]


async def test_include_cycles_are_reported(api: httpx.AsyncClient) -> None:
    a = '#include "b.sdl"\nDEFINITION\nscalar a = 1;\n'
    b = '#include "a.sdl"\nDEFINITION\nscalar b = 1;\n'
    report = (await post(api, batch(("a.sdl", a), ("b.sdl", b)))).json()
    codes = {f["path"]: [d["code"] for d in f["diagnostics"]] for f in report["files"]}
    assert "SDL107" in codes["b.sdl"] and "SDL107" not in codes["a.sdl"]


async def test_paths_are_labels_never_followed(api: httpx.AsyncClient) -> None:
    escape = '#include "../../etc/passwd"\n#include "/etc/shadow"\nDEFINITION\nscalar s = 1;\nHIERARCHY\n{ type "Dag Node" (); channel "X Translate" ( s ); }\n'
    report = (await post(api, batch(("/abs/shot.sdl", escape), ("../up.sdl", CYLINDER)))).json()
    first, second = report["files"]
    assert [d["code"] for d in first["diagnostics"]] == ["SDL108", "SDL106", "SDL106"]
    assert "not followed" in first["diagnostics"][1]["message"]
    assert [d["code"] for d in second["diagnostics"]] == ["SDL108"]


async def test_raw_bytes_in_base64(api: httpx.AsyncClient) -> None:
    files = [{"path": "binary.sdl", "content_base64": base64.b64encode(b"\x00\x01binary").decode()}]
    report = (await post(api, json.dumps({"files": files}).encode())).json()
    assert report["files"][0]["diagnostics"][0]["code"] == "SDL001"
    both = json.dumps({"files": [{"path": "x.sdl", "content": "a", "content_base64": "YQ=="}]}).encode()
    _problem(await post(api, both), 400, "malformed-request")
    wrong = json.dumps({"files": [{"path": "x.sdl", "content_base64": "***"}]}).encode()
    _problem(await post(api, wrong), 400, "malformed-request")


async def test_malformed_bodies_and_media_types(api: httpx.AsyncClient) -> None:
    _problem(await post(api, b"{not json"), 400, "malformed-request")
    _problem(await post(api, b'{"files": "none"}'), 400, "malformed-request")
    body = batch(("a.sdl", CYLINDER))
    _problem(await post(api, body, headers={"content-type": "text/plain"}), 415, "unsupported-media-type")


async def test_a_batch_at_and_over_the_limits() -> None:
    async with client(max_files=3) as api:
        at = await post(api, batch(*[(f"f{i}.sdl", CYLINDER) for i in range(3)]))
        assert at.status_code == 200 and len(at.json()["files"]) == 3
        assert "limit is 3" in _problem(
            await post(api, batch(*[(f"f{i}.sdl", CYLINDER) for i in range(4)])), 422, "unprocessable"
        )
    body = batch(("a.sdl", CYLINDER))
    async with client(max_body_bytes=len(body)) as api:
        assert (await post(api, body)).status_code == 200
        _problem(await post(api, batch(("a.sdl", CYLINDER + " "))), 413, "body-too-large")
