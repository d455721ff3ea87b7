"""Diagnostics (``sdl.diagnostics``): positions from offsets, the sink's limit and counts."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from animsdl.sdl import diagnostics
from animsdl.sdl.catalogue import Severity
from animsdl.sdl.diagnostics import DiagnosticSink, SourceMap

_LINE_BREAK = re.compile(r"\r\n|\r|\n")


@pytest.mark.parametrize("chunk", [1, 2, 3, 7, 1 << 18])
@given(st.text(alphabet="a\r\né\U0001f600 \udce9", max_size=40))
def test_line_starts_follow_lf_crlf_and_cr_across_chunks(chunk: int, text: str) -> None:
    """The index is made a chunk at a time: a CRLF split between two chunks is one break."""
    original = diagnostics._LINES_CHUNK
    diagnostics._LINES_CHUNK = chunk
    try:
        starts = diagnostics._line_starts(text).tolist()
    finally:
        diagnostics._LINES_CHUNK = original
    assert starts == [0, *(m.end() for m in _LINE_BREAK.finditer(text))]


def test_positions_count_code_points_and_lines() -> None:
    source = SourceMap("ab\r\ncé\rd\n\U0001f600x")
    assert [(p.line, p.column) for p in map(source.position, (0, 3, 5, 7, 10, 99))] == [
        (1, 1),
        (1, 4),
        (2, 2),
        (3, 1),
        (4, 2),
        (4, 3),
    ]


def test_positions_of_many_offsets_are_each_offsets_position() -> None:
    text = "ab\r\ncé\rd\n\U0001f600x\r\n\n\r"
    source = SourceMap(text)
    offsets = np.arange(-2, len(text) + 3, dtype=np.int64)
    lines, columns = source.positions(offsets)
    expected = [(p.line, p.column) for p in (source.position(int(o)) for o in offsets)]
    assert list(zip(lines.tolist(), columns.tolist(), strict=True)) == expected


def test_past_the_limit_diagnostics_are_counted_by_severity() -> None:
    sink = DiagnosticSink(limit=2)
    for code in ("SDL101", "SDL105", "SDL101", "SDL105", "SDL340"):
        sink.add(code, 0, 1, char="@", directive="#if", keyword="light")
    sink.count("SDL202", times=3)
    assert len(sink.items) == 2 and sink.dropped == 6
    assert sink.unlisted == {Severity.ERROR: 4, Severity.WARNING: 1, Severity.INFO: 1}
    assert sink.errors_since(0) == {"SDL101", "SDL202"} and sink.mark() == 5
    assert sink.finish(10)[-1].message.startswith("'6' further diagnostics")


def test_a_hint_is_made_only_for_a_listed_diagnostic() -> None:
    made: list[str] = []

    def hint() -> str:
        made.append("made")
        return "did you mean 'x'?"

    sink = DiagnosticSink(limit=1)
    sink.add("SDL101", 0, 1, char="'@'", hint=hint)
    sink.add("SDL101", 1, 2, char="'@'", hint=hint)
    assert made == ["made"] and sink.items[0].hint == "did you mean 'x'?"
