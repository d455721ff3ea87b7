"""The OpenAPI document says what the endpoints do: references, media types, bodies, schemas."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import jsonschema
import pytest

from animsdl.openapi import document

REPORT_TYPES = {"application/json", "text/plain", "application/sarif+json", "application/xml"}


@pytest.fixture(scope="module")
def spec() -> dict[str, Any]:
    return document()


def _refs(node: object) -> Iterator[str]:
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "$ref" and isinstance(value, str):
                yield value
            else:
                yield from _refs(value)
    elif isinstance(node, list):
        for value in node:
            yield from _refs(value)


def test_every_reference_resolves(spec: dict[str, Any]) -> None:
    refs = set(_refs(spec))
    assert "#/components/schemas/WebhookFile" in refs
    for ref in refs:
        node: Any = spec
        for part in ref.removeprefix("#/").split("/"):
            assert part in node, ref
            node = node[part]
    assert "$defs" not in str(spec)


@pytest.mark.parametrize("path", ["/v1/validate", "/v1/webhooks/ci"])
def test_reports_list_every_format_they_are_answered_in(spec: dict[str, Any], path: str) -> None:
    responses = spec["paths"][path]["post"]["responses"]
    assert set(responses["200"]["content"]) == REPORT_TYPES
    assert set(responses["422"]["content"]) == REPORT_TYPES | {"application/problem+json"}


def _form_file(spec: dict[str, Any], path: str) -> dict[str, Any]:
    body = spec["paths"][path]["post"]["requestBody"]
    schema = body["content"]["multipart/form-data"]["schema"]
    assert schema["required"] == ["file"]
    file: dict[str, Any] = schema["properties"]["file"]
    return file


@pytest.mark.parametrize("path", ["/v1/parse", "/v1/evaluate", "/v1/format"])
def test_parse_and_evaluate_take_exactly_one_file_part(spec: dict[str, Any], path: str) -> None:
    file = _form_file(spec, path)
    assert (file["type"], file["format"]) == ("string", "binary")
    jsonschema.validate("x", file)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(["x", "y"], file)


def test_validate_takes_one_or_more_file_parts(spec: dict[str, Any]) -> None:
    file = _form_file(spec, "/v1/validate")
    for value in ("x", ["x"], ["x", "y"]):
        jsonschema.validate(value, file)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate([], file)


def test_a_body_is_required_only_where_it_is(spec: dict[str, Any]) -> None:
    required = {
        path: ops["post"]["requestBody"]["required"] for path, ops in spec["paths"].items() if "post" in ops
    }
    assert required == {
        "/v1/validate": False,
        "/v1/parse": False,
        "/v1/evaluate": False,
        "/v1/format": False,
        "/v1/bake": False,
        "/v1/export": False,
        "/v1/diff": True,
        "/v1/webhooks/ci": True,
    }


@pytest.mark.parametrize(
    ("file", "valid"),
    [
        ({"path": "a.sdl", "content": "x"}, True),
        ({"path": "a.sdl", "content_base64": "eA=="}, True),
        ({"path": "a.sdl", "content": "x", "content_base64": None}, True),
        ({"path": "a.sdl", "content": None, "content_base64": "eA=="}, True),
        ({"path": "a.sdl", "content": "x", "content_base64": "eA=="}, False),
        ({"path": "a.sdl"}, False),
        ({"path": "a.sdl", "content": None, "content_base64": None}, False),
        ({"path": "a.sdl", "content_base64": "not base64!"}, False),
        ({"path": "a.sdl", "content_base64": "eA"}, False),
    ],
)
def test_the_webhook_file_schema_takes_exactly_one_content(
    spec: dict[str, Any], file: dict[str, Any], valid: bool
) -> None:
    """The schema agrees with the model that the server validates with."""
    from animsdl.api.problems import ProblemError
    from animsdl.api.routes.webhook import WebhookFile

    schema = {**spec["components"]["schemas"]["WebhookFile"], "components": spec["components"]}
    schema_says = jsonschema.Draft202012Validator(schema).is_valid(file)
    try:
        WebhookFile.model_validate(file).data()
        server_says = True
    except (ValueError, ProblemError):
        server_says = False
    assert (schema_says, server_says) == (valid, valid)


def test_sampling_options_say_their_bounds(spec: dict[str, Any]) -> None:
    parameters = {p["name"]: p["schema"] for p in spec["paths"]["/v1/evaluate"]["post"]["parameters"]}
    assert parameters["count"]["anyOf"][0]["minimum"] == 1
    assert parameters["step"]["anyOf"][0]["exclusiveMinimum"] == 0


def test_diff_takes_one_old_and_one_new_part(spec: dict[str, Any]) -> None:
    operation = spec["paths"]["/v1/diff"]["post"]
    schema = operation["requestBody"]["content"]["multipart/form-data"]["schema"]
    assert schema["required"] == ["old", "new"]
    assert set(operation["responses"]["200"]["content"]) == {
        "application/json",
        "text/markdown",
        "text/plain",
    }
    assert set(operation["responses"]["422"]["content"]) == {
        "application/json",
        "text/plain",
        "application/problem+json",
    }
