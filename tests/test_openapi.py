"""The committed OpenAPI document is the one the app serves."""

from __future__ import annotations

import json
from pathlib import Path

from animsdl.openapi import document

COMMITTED = Path(__file__).resolve().parent.parent / "openapi" / "openapi.json"


def test_committed_openapi_matches_the_app() -> None:
    committed = json.loads(COMMITTED.read_text())
    assert committed == document(), "openapi/openapi.json is out of date: run `make openapi` and commit it"


def test_every_operation_is_described_with_its_errors() -> None:
    spec = document()
    assert "Problem" in spec["components"]["schemas"]
    for path, operations in spec["paths"].items():
        for method, operation in operations.items():
            assert operation.get("summary"), (method, path)
            for status, response in operation["responses"].items():
                if status.startswith(("4", "5")):
                    assert "application/problem+json" in response["content"], (method, path, status)
    body = spec["paths"]["/v1/validate"]["post"]["requestBody"]["content"]
    assert set(body) == {"text/plain", "application/octet-stream", "multipart/form-data"}
    assert body["text/plain"]["example"].startswith("DEFINITION")
