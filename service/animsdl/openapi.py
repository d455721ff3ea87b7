"""Writes the app's OpenAPI document: ``python -m animsdl.openapi > openapi/openapi.json``.

The repository keeps that file identical to what the app serves at ``/openapi.json``; a test
fails when they drift and names the command (``make openapi``) that writes it again.
"""

from __future__ import annotations

import json
import sys
from typing import Any

from .app import create_app
from .settings import Settings

__all__ = ["document", "main"]


def document() -> dict[str, Any]:
    return create_app(Settings()).openapi()


def _text() -> str:
    return json.dumps(document(), indent=2, ensure_ascii=False) + "\n"


def main() -> None:
    sys.stdout.write(_text())


if __name__ == "__main__":
    main()
