"""One escaping for file text quoted in messages and for paths in outputs (``sdl.escapes``)."""

from __future__ import annotations

import pytest

from animsdl.documents import DocumentModel, document_model, to_json
from animsdl.sdl.escapes import escape_text
from animsdl.sdl.reading import read


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        ("plain.sdl", "plain.sdl"),
        ("a\x00b", "a\\x00b"),
        ("tab\there", "tab\\x09here"),
        ("line\u0085break", "line\\u0085break"),
        ("sep\u2028arator", "sep\\u2028arator"),
        ("bidi\u202eoverride", "bidi\\u202eoverride"),
        ("no\u00a0break", "no\\u00a0break"),
        ("lone\udce9surrogate", "lone\\udce9surrogate"),
        ("tag\U000e0001", "tag\\U000e0001"),
        ("C:\\scenes\\été “quoted”.sdl", "C:\\scenes\\été “quoted”.sdl"),
    ],
)
def test_every_character_that_is_not_printable_is_an_escape(text: str, shown: str) -> None:
    assert escape_text(text) == shown
    assert escape_text(shown) == shown  # an escaped text is printable: escaping twice changes nothing


def test_an_include_target_with_a_next_line_character_is_quoted_escaped() -> None:
    result = read('#include "a\u0085b.sdl"\nDEFINITION\nscalar s = 1;\n'.encode(), "scene.sdl")
    (unresolved,) = [d for d in result.diagnostics if d.code == "SDL106"]
    assert "'a\\u0085b.sdl'" in unresolved.message
    assert all(c.isprintable() for d in result.diagnostics for c in d.message + (d.hint or ""))


def test_a_channel_name_with_control_characters_is_quoted_escaped() -> None:
    text = 'DEFINITION\nscalar s = 1;\nHIERARCHY\n{ type "Dag Node" (); channel "X\x85Translate\u202e" ( s ); }\n'
    (wrong,) = [d for d in read(text).diagnostics if d.code == "SDL407"]
    assert wrong.message.startswith("'X\\u0085Translate\\u202e' is not a channel")


def test_lone_surrogates_in_text_are_read_like_undecodable_bytes() -> None:
    """U+DCE9 is how ``surrogateescape`` keeps the byte 0xE9: read as that byte would be, as
    Windows-1252 text (SDL003)."""
    text = "DEFINITION\nscalar s = 1; // caf\udce9\n"
    as_text, as_bytes = read(text, "a.sdl"), read(text.encode("utf-8", "surrogateescape"), "a.sdl")
    assert [(d.code, d.message, d.start) for d in as_text.diagnostics] == [
        (d.code, d.message, d.start) for d in as_bytes.diagnostics
    ]
    (_library, windows) = as_text.diagnostics
    assert windows.code == "SDL003" and "byte '0xE9' at byte offset '31'" in windows.message
    assert as_text.document is not None and as_text.text == "DEFINITION\nscalar s = 1; // caf\u00e9\n"


def test_a_surrogate_that_stands_for_no_byte_reads_as_its_utf8_bytes_would() -> None:
    """U+D800 stands for the bytes ED A0 80, which are not UTF-8: Windows-1252 text."""
    result = read("DEFINITION\n// \ud800\n", "a.sdl")
    windows = [d for d in result.diagnostics if d.code == "SDL003"]
    assert len(windows) == 1 and "byte '0xED' at byte offset '14'" in windows[0].message
    assert result.text == "DEFINITION\n// \u00ed\u00a0\u20ac\n"


def test_a_control_character_in_text_is_binary_as_in_a_file() -> None:
    (binary,) = read("DEFINITION\nscalar s = 1;\x01\n", "a.sdl").diagnostics
    assert binary.code == "SDL001" and "control byte '0x01' at byte offset '24'" in binary.message


def test_a_nul_in_text_is_binary_as_in_a_file() -> None:
    (binary,) = read("DEFINITION\n\x00", "a.sdl").diagnostics
    assert binary.code == "SDL001" and "NUL byte at byte offset '11'" in binary.message


def test_documents_of_text_or_paths_with_surrogates_read_back() -> None:
    """A JSON document holds no lone surrogate: pydantic (and any strict reader) reads it back."""
    for data, path in (
        ("DEFINITION\nscalar s = 1; // \udcff\n", "a.sdl"),
        (b"HIERARCHY\n{ }\n", "p\udce9.sdl"),
    ):
        model = document_model(read(data, path))
        encoded = to_json(model)
        assert DocumentModel.model_validate_json(encoded) == model
        encoded.encode("utf-8")
    assert document_model(read(b"HIERARCHY\n{ }\n", "p\udce9.sdl")).path == "p\\udce9.sdl"
