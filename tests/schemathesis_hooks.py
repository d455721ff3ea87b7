"""Schemathesis hooks for ``test_schemathesis``: the webhook's requests are signed, and glTF
JSON answers (``model/gltf+json``, ``POST /v1/export?to=gltf``) are read as the JSON they are,
so their schema is checked too.

An ``include`` part of ``/v1/parse`` and ``/v1/evaluate`` is "one part or an array of parts"
(``anyOf``: multipart cannot tell one part from an array of one). Negating the array branch,
Schemathesis makes a single part and calls it schema-violating although the other branch takes
it (ST201 "was array, became string", or ``null``): on the wire any such value is one text part,
which a part of bytes is too. ``filter_body`` leaves out exactly those bodies, an ``include`` that
is neither bytes nor a list of bytes, and every other case still runs.

Schemathesis cannot compute an HMAC of the body it sends, so a ``before_call`` hook hands
``requests`` an auth object that signs the prepared body, exactly the bytes that go out. Loaded
by ``st run`` through ``SCHEMATHESIS_HOOKS``; the secret comes from ``ANIMSDL_WEBHOOK_SECRET``,
the same variable the server reads.
"""

from __future__ import annotations

import json
import os
from typing import Any

import schemathesis
from requests import PreparedRequest
from requests.auth import AuthBase

from animsdl.api.signing import sign

WEBHOOK = "/v1/webhooks/ci"


class Signed(AuthBase):
    def __init__(self, secret: str) -> None:
        self.secret = secret

    def __call__(self, request: PreparedRequest) -> PreparedRequest:
        body = request.body or b""
        request.headers["X-Animsdl-Signature-256"] = sign(
            self.secret, body.encode() if isinstance(body, str) else body
        )
        return request


@schemathesis.hook
def before_call(context: Any, case: Any, kwargs: dict[str, Any]) -> None:
    secret = os.environ.get("ANIMSDL_WEBHOOK_SECRET")
    if secret and case.operation.path == WEBHOOK:
        kwargs["auth"] = Signed(secret)


@schemathesis.deserializer("model/gltf+json")
def gltf_json(context: Any, response: Any) -> Any:
    return json.loads(response.content)


@schemathesis.hook
def filter_body(context: Any, body: Any) -> bool:
    if not isinstance(body, dict) or "include" not in body:
        return True
    parts = body["include"]
    return isinstance(parts, bytes) or (isinstance(parts, list) and all(isinstance(p, bytes) for p in parts))
