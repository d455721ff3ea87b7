"""Excerpts around a diagnostic (SARIF snippets and context regions): exact, escaped, bounded."""

from __future__ import annotations

from animsdl.sdl.diagnostics import SourceMap
from animsdl.sdl.excerpts import CONTEXT_MAX, SNIPPET_MAX, context, snippet

TEXT = "l1\nl2\r\nl3\rl4 bad\nl5\n\nl7\nl8\n"


def test_a_snippet_is_the_ranges_text() -> None:
    source = SourceMap(TEXT)
    start = TEXT.index("bad")
    assert snippet(source, start, start + 3) == "bad"
    assert snippet(source, start, start) == ""


def test_the_context_is_two_whole_lines_either_side_without_the_last_line_break() -> None:
    source = SourceMap(TEXT)
    start = TEXT.index("bad")
    around = context(source, start, start + 3)
    assert around is not None
    assert around.text == "l2\r\nl3\rl4 bad\nl5\n"
    assert (around.start.line, around.start.column) == (2, 1)
    assert (around.end.line, around.end.column) == (6, 1)
    assert TEXT[around.start.offset : around.end.offset] == around.text


def test_control_characters_are_escaped_but_tabs_and_line_breaks_kept() -> None:
    text = "a\x00b\tc\nd\u2028e"
    source = SourceMap(text)
    assert snippet(source, 0, len(text)) == "a\\x00b\tc\nd\\u2028e"


def test_a_region_that_is_the_whole_file_has_no_context() -> None:
    """SARIF wants a context larger than its region: there is none for the whole file."""
    assert context(SourceMap(""), 0, 0) is None
    assert context(SourceMap("  \n"), 0, 3) is None


def test_excerpts_of_a_16_mib_one_line_file_are_bounded() -> None:
    text = "x" * (16 << 20)
    source = SourceMap(text)
    middle = len(text) // 2
    assert len(snippet(source, 0, len(text))) == SNIPPET_MAX
    around = context(source, middle, middle + 10)
    assert around is not None and len(around.text) == CONTEXT_MAX
    assert around.start.offset < middle and around.end.offset > middle + 10
    assert context(source, 0, CONTEXT_MAX + 1) is None


def test_the_lines_a_caller_knows_give_the_same_context() -> None:
    source = SourceMap(TEXT)
    for start, end in [(0, 0), (4, 5), (TEXT.index("bad"), len(TEXT) - 3), (len(TEXT), len(TEXT))]:
        lines = (source.position(start).line, source.position(end).line)
        assert context(source, start, end, lines) == context(source, start, end)
