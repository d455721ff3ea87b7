"""The HTTP API, through httpx against the app."""

from __future__ import annotations

from fastapi.testclient import TestClient

from service.api.app import create_app

from .conftest import FIXTURES


def client() -> TestClient:
    return TestClient(create_app())


def test_healthz() -> None:
    response = client().get("/healthz")
    assert response.status_code == 200 and response.json() == {"status": "ok"}


def test_validate_a_raw_body() -> None:
    body = (FIXTURES / "invalid" / "ik-manual.sdl").read_bytes()
    response = client().post("/v1/validate?filename=ik-manual.sdl", content=body, headers={"content-type": "text/plain"})
    assert response.status_code == 200
    report = response.json()
    assert report["valid"] is False
    assert [d["range"]["start"]["line"] for d in report["files"][0]["diagnostics"]] == [27, 29]
    assert report["files"][0]["path"] == "ik-manual.sdl"
