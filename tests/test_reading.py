"""Bytes to text (``sdl/reading.py``): UTF-8, Windows-1252 with SDL003, binary with SDL001."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from animsdl import read
from animsdl.documents import document_model, json_chunks
from animsdl.sdl.diagnostics import DiagnosticSink
from animsdl.sdl.reading import Limits, Result, decode

from .conftest import FIXTURES

_CURVE = (
    b"parameter_curve a ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (\n"
    b"    parameter_vertex(1, 0, TAN_FLAT, (-1.0, 0.0), TAN_FLAT, (1.0, 0.0)) ) );\n"
)


def test_text_in_a_code_page_is_read_as_windows_1252_with_one_warning() -> None:
    data = b"DEFINITION\n// \x93Fran\xe7ois\x94 \x80 \x81\n" + _CURVE + b"// \xe9\xe9\n"
    result = read(data, "a.sdl")
    assert [d.code for d in result.diagnostics] == ["SDL401", "SDL003"]
    windows = result.diagnostics[1]
    assert windows.severity.value == "warning" and windows.start == 14
    assert "byte '0x93' at byte offset '14'" in windows.message
    assert result.text.startswith("DEFINITION\n// \u201cFran\u00e7ois\u201d \u20ac \u0081\n")
    assert result.document is not None and "a" in result.document.declarations


def test_the_five_bytes_windows_1252_leaves_undefined_read_as_latin_1() -> None:
    text, ok = decode(b"// \x81\x8d\x8f\x90\x9d \x9f\n", DiagnosticSink())
    assert ok and text == "// \x81\x8d\x8f\x90\x9d \u0178\n"


def test_positions_after_a_code_page_byte_count_characters_not_bytes() -> None:
    """Every byte is one character: an error after ``é`` is one column further right than the
    UTF-8 bytes of ``é`` would put it, and its offset is in characters."""
    data = b"DEFINITION\n// caf\xe9\nscalar s = ;\n"
    result = read(data, "a.sdl")
    (missing,) = [d for d in result.diagnostics if d.code == "SDL201"]
    assert result.text[missing.start] == ";" and result.source.position(missing.start).line == 3
    assert result.source.position(missing.start).column == 12


def test_utf8_text_is_read_as_utf8() -> None:
    result = read("DEFINITION\n// caf\u00e9 \u201cquoted\u201d\n".encode() + _CURVE, "a.sdl")
    assert "SDL003" not in {d.code for d in result.diagnostics}
    assert "caf\u00e9 \u201cquoted\u201d" in result.text


def test_binary_bytes_stay_sdl001_whatever_the_encoding() -> None:
    for data, byte in (
        (b"DEFINITION\n\xe9\x00", "NUL byte"),
        (b"DEFINITION\n\xe9\x02", "control byte '0x02'"),
    ):
        (binary,) = read(data, "a.sdl").diagnostics
        assert binary.code == "SDL001" and byte in binary.message and "offset '12'" in binary.message


def test_tab_form_feed_and_line_breaks_are_not_binary() -> None:
    result = read(b"DEFINITION\t\f\v\r\n" + _CURVE, "a.sdl")
    assert [d.code for d in result.diagnostics] == ["SDL401"]


def test_a_binary_byte_anywhere_in_a_large_file_is_found_first_as_it_stands() -> None:
    """Binary bytes are looked for a slice at a time: one in any slice, at its ends too, is
    the first reported, and a file without one is text."""
    slice_size = 1 << 20
    for at, byte in ((0, 0x00), (slice_size - 1, 0x1F), (slice_size, 0x7F), (3 * slice_size + 5, 0x01)):
        data = bytearray(b"/" * (3 * slice_size + 10))
        data[at] = byte
        data[at + 3] = 0x02
        text, ok = decode(bytes(data), sink := DiagnosticSink())
        (binary,) = sink.finish(len(text))
        assert not ok and len(text) == at and binary.code == "SDL001" and f"offset '{at}'" in binary.message
    text, ok = decode(b"// " + b"\t\n\r\f\v x" * slice_size, DiagnosticSink())
    assert ok and len(text) == 3 + 7 * slice_size


def test_a_result_listing_fewer_counts_the_rest_and_says_why() -> None:
    text = "DEFINITION\n" + "@\n" * 30
    full = read(text, "many.sdl", Limits(max_diagnostics=20))
    assert full.diagnostics[-1].code == "SDL209" and len(full.diagnostics) == 21
    trimmed = full.listing_at_most(5, 99)
    assert trimmed.diagnostics[:5] == full.diagnostics[:5]
    closing = trimmed.diagnostics[-1]
    assert len(trimmed.diagnostics) == 6 and closing.code == "SDL209" and closing.variant == "report"
    unlisted = sum(full.unlisted.values()) + 15  # the file's own, and 15 more
    assert closing.arguments == (str(unlisted), "99") and "per report" in closing.message
    assert trimmed.counts() == full.counts() and trimmed.valid == full.valid
    assert sum(trimmed.unlisted.values()) == unlisted
    assert full.listing_at_most(20, 99) is full
    nothing = full.listing_at_most(0, 99)
    assert [d.code for d in nothing.diagnostics] == ["SDL209"] and nothing.counts() == full.counts()


def _without_diagnostics(result: Result) -> object:
    """The document model as JSON, less what the listing decides."""
    if result.document is None:
        return None
    model = json.loads("".join(json_chunks(document_model(result))))
    return {key: value for key, value in model.items() if key not in ("diagnostics", "summary")}


@pytest.mark.parametrize("path", sorted(FIXTURES.rglob("*.sdl")), ids=lambda p: str(p.relative_to(FIXTURES)))
def test_a_read_listing_nothing_counts_the_same_and_makes_the_same_document(path: Path) -> None:
    """What a batch relies on to read a file no report shows listing nothing: the limit only
    decides which diagnostics are listed, never what is counted or read."""
    data = path.read_bytes()
    listed, quiet = read(data, path.name), read(data, path.name, Limits(max_diagnostics=0))
    counts, closing = quiet.counts(), quiet.diagnostics[-1:]
    for d in closing:
        assert d.code == "SDL209" and d.arguments[0] == str(sum(listed.counts().values()))
        counts[d.severity] -= 1
    assert counts == listed.counts() and quiet.valid == listed.valid
    assert _without_diagnostics(quiet) == _without_diagnostics(listed)
