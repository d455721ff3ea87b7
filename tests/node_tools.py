"""Tools of others that the tests run with the machine's Node.js: the Khronos glTF-Validator.

The npm package is installed once into a cache folder (``ANIMSDL_TEST_CACHE``, else
``~/.cache/animsdl-tests``) at the version pinned here, and run as one ``node`` process per test
session that validates file after file (``validate.js``). Without ``node`` or ``npm``, or when
the registry cannot be reached, the tests that need it skip, unless ``ANIMSDL_REQUIRE_NODE_TOOLS``
is set (``.ci/run`` sets it): then they fail.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

VALIDATOR = "gltf-validator@2.0.0-dev.3.10"
_SCRIPT = Path(__file__).parent / "node" / "validate.js"


def _cache() -> Path:
    root = os.environ.get("ANIMSDL_TEST_CACHE")
    return (Path(root) if root else Path.home() / ".cache" / "animsdl-tests") / "node"


def _unavailable(message: str) -> None:
    if os.environ.get("ANIMSDL_REQUIRE_NODE_TOOLS"):
        pytest.fail(f"{message}, and ANIMSDL_REQUIRE_NODE_TOOLS is set")
    pytest.skip(message)


def _installed() -> Path:
    """The validator's package folder, installed when missing."""
    folder = _cache()
    package = folder / "node_modules" / "gltf-validator"
    marker = folder / f"{VALIDATOR}.installed"
    if marker.exists() and package.exists():
        return package
    npm = shutil.which("npm")
    if npm is None or shutil.which("node") is None:
        _unavailable("node and npm are needed for the Khronos glTF-Validator")
    folder.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(
        [str(npm), "install", "--prefix", str(folder), "--no-audit", "--no-fund", VALIDATOR],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    if done.returncode != 0 or not package.exists():
        _unavailable(f"npm could not install {VALIDATOR}: {done.stderr.strip()[-500:]}")
    marker.write_text("")
    return package


class GltfValidator:
    """The running validator: ``validate(data, name)`` gives the report's ``issues``."""

    def __init__(self, package: Path) -> None:
        self._process = subprocess.Popen(
            ["node", str(_SCRIPT), str(package)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )

    def validate(self, data: bytes, name: str) -> dict[str, Any]:
        assert self._process.stdin is not None and self._process.stdout is not None
        kind = "glb" if data[:4] == b"glTF" else "gltf"
        request = {"name": name, "format": kind, "data": base64.b64encode(data).decode("ascii")}
        self._process.stdin.write(json.dumps(request) + "\n")
        self._process.stdin.flush()
        answer: dict[str, Any] = json.loads(self._process.stdout.readline())
        assert "failure" not in answer, answer
        issues: dict[str, Any] = answer["issues"]
        return issues

    def close(self) -> None:
        assert self._process.stdin is not None and self._process.stdout is not None
        self._process.stdin.close()
        self._process.wait(timeout=60)
        self._process.stdout.close()


def validator_process() -> Iterator[GltfValidator]:
    """The validator running until the generator is closed (the session fixture in conftest)."""
    validator = GltfValidator(_installed())
    try:
        yield validator
    finally:
        validator.close()
