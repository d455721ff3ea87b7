"""Schemathesis (``st run --checks all``) against a real server finds nothing.

A bounded run, part of ``make test``: deterministic generation (the same few hundred cases every
time), every phase but the stateful one (the API has no links), one worker. The webhook has a
secret and its requests are signed by ``schemathesis_hooks``, so its signed path is exercised
too. ``schemathesis.toml`` says where a schema-valid request may be 422 and why.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from .server import running_server

pytestmark = pytest.mark.server

ROOT = Path(__file__).resolve().parent.parent
ST = Path(sys.executable).with_name("st")
SECRET = "schemathesis-secret"


def test_schemathesis_finds_nothing() -> None:
    with running_server(env={"ANIMSDL_WEBHOOK_SECRET": SECRET}) as base:
        result = subprocess.run(
            [
                str(ST),
                "--config-file",
                str(ROOT / "tests" / "schemathesis.toml"),
                "run",
                f"{base}/openapi.json",
                "--checks",
                "all",
                "--max-examples",
                "30",
                "--generation-deterministic",
                "--workers",
                "1",
                "--request-timeout",
                "60",
                "--no-color",
            ],
            env={
                **os.environ,
                "ANIMSDL_WEBHOOK_SECRET": SECRET,
                "SCHEMATHESIS_HOOKS": "tests.schemathesis_hooks",
                "PYTHONPATH": str(ROOT),
            },
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=600,
            check=False,
        )
    report = result.stdout[-30000:] + result.stderr[-5000:]
    assert result.returncode == 0, report
    found = re.search(r"(\d+) generated, (\d+) passed", result.stdout)
    assert found and found[1] == found[2], report
    assert int(found[1]) >= 200, report
    assert "WARNINGS" not in result.stdout, report
