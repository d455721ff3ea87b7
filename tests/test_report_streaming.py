"""A SARIF log is written in pieces as it is made, by the CLI and the API alike (issue #11).

A file of an error per line makes a log of about 1.5 KB a result, many times the file; a front
door that built the whole text held it on top of the report. What is pinned: the pieces join to
``render_sarif``'s text, the CLI's traced peak while writing stays well below the log, and the API
streams a log of many results (no ``content-length``) with the status decided before the body.
"""

from __future__ import annotations

import json
import sys
import tracemalloc
from pathlib import Path

import httpx
import pytest

from animsdl import cli, operations
from animsdl.api import bodies
from animsdl.documents import ValidationReport
from animsdl.operations import DEFAULT_LIMITS, Reading, Source
from animsdl.render import RenderContext, report_chunks
from animsdl.render.sarif import _BATCH, render_sarif, sarif_chunks
from animsdl.settings import get_settings

_VARIED = {
    "a.sdl": "DEFINITION\nscalar d = 1;\nscalar d = 2;\nscalar e = f;\nscalar g = 1 @;\n",
    "dir/b.sdl": 'HIERARCHY\n{ type "Dag Node" (); channel "X Translat" (act); }\n}\n',
    "clean.sdl": "DEFINITION\nscalar s = 1;\n",
}
_ERRORS = ("DEFINITION\n" + "scalar = ;\n" * 3000).encode()


def _report(files: dict[str, str]) -> ValidationReport:
    return operations.validate([Source(path, text.encode()) for path, text in files.items()], Reading())


@pytest.mark.parametrize("files", [_VARIED, {"clean.sdl": "DEFINITION\nscalar s = 1;\n"}])
def test_the_pieces_join_to_the_log(files: dict[str, str]) -> None:
    """Header, a piece per ``_BATCH`` results, the end: together ``render_sarif``'s text, to the
    byte."""
    report = _report(files)
    context = RenderContext(public_url="https://animsdl.example", source_root="/work")
    pieces = list(sarif_chunks(report, context))
    results = sum(len(file.diagnostics) for file in report.files)
    assert len(pieces) == (-(-results // _BATCH) + 2 if results else 1)
    assert "".join(pieces) == render_sarif(report, context)


def test_many_results_come_in_pieces_of_a_batch() -> None:
    """Results are written a batch at a time, across files: no piece holds more than a batch."""
    files = {f"f{n}.sdl": "DEFINITION\n" + "@\n" * (_BATCH + 5) for n in range(3)}
    report = _report(files)
    pieces = list(sarif_chunks(report, RenderContext()))
    full, rest = divmod(sum(len(file.diagnostics) for file in report.files), _BATCH)
    assert full >= 3 and rest > 0
    assert [piece.count('"ruleId"') for piece in pieces[1:-1]] == [_BATCH] * full + [rest]
    text = "".join(pieces)
    assert text == json.dumps(json.loads(text), indent=2) + "\n"


@pytest.mark.parametrize("format", ["text", "json", "sarif", "junit", "github"])
def test_every_format_joins_to_its_whole_rendering(format: str) -> None:
    report = _report(_VARIED)
    joined = "".join(report_chunks(report, format, RenderContext()))
    assert joined == operations.render_report(report, format, RenderContext())


class _Sink:
    """A stdout that counts what it is given and keeps none of it."""

    def __init__(self) -> None:
        self.size = 0
        self.last = ""

    def write(self, text: str) -> int:
        self.size += len(text)
        self.last = text[-1:] or self.last
        return len(text)

    def flush(self) -> None:
        pass


def test_the_cli_writes_the_log_without_holding_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """From the report made to the last byte written, the traced peak above the report is a
    small part of the log: the whole text (3,000 results listed, 4.5 MB) is never built."""
    path = tmp_path / "errors.sdl"
    path.write_bytes(_ERRORS)
    sink = _Sink()
    monkeypatch.setattr(sys, "stdout", sink)
    validate = operations.validate
    held = [0]

    def validated(*args: object, **options: object) -> ValidationReport:
        report = validate(*args, **options)
        tracemalloc.reset_peak()
        held[0] = tracemalloc.get_traced_memory()[0]
        return report

    monkeypatch.setattr(operations, "validate", validated)
    monkeypatch.setenv("ANIMSDL_MAX_DIAGNOSTICS", "3000")
    get_settings.cache_clear()
    tracemalloc.start()
    try:
        code = cli.main(["validate", "--format", "sarif", "--jobs", "1", str(path)])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
        get_settings.cache_clear()
    assert code == 1 and sink.last == "\n"
    assert sink.size > 3000 * 1000
    assert peak - held[0] < sink.size / 4


@pytest.mark.anyio
@pytest.mark.parametrize("fail_on", [None, "error"])
async def test_the_api_streams_a_log_of_many_results(
    api: httpx.AsyncClient, monkeypatch: pytest.MonkeyPatch, fail_on: str | None
) -> None:
    """Past ``_WHOLE_BODY_RESULTS`` results the log is sent in pieces (no ``content-length``),
    the same text as the whole body, with ``fail_on``'s 422 decided before it."""
    query = "/v1/validate?format=sarif&filename=errors.sdl" + (f"&fail_on={fail_on}" if fail_on else "")
    headers = {"content-type": "text/plain"}
    streamed = await api.post(query, content=_ERRORS, headers=headers)
    streaming_from = bodies._WHOLE_BODY_RESULTS
    monkeypatch.setattr(bodies, "_WHOLE_BODY_RESULTS", 10**9)
    whole = await api.post(query, content=_ERRORS, headers=headers)
    assert streamed.status_code == whole.status_code == (422 if fail_on else 200)
    assert "content-length" not in streamed.headers and "content-length" in whole.headers
    assert streamed.headers["content-type"].startswith("application/sarif+json")
    assert streamed.text == whole.text
    results = json.loads(streamed.text)["runs"][0]["results"]
    assert len(results) == DEFAULT_LIMITS.max_diagnostics + 1 > streaming_from
