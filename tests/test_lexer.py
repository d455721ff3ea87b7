"""Tokens, positions and lexical problems (language reference §2)."""

from __future__ import annotations

import pytest

from animsdl.sdl.diagnostics import DiagnosticSink, SourceMap
from animsdl.sdl.syntax.lexer import (
    BAD,
    DIRECTIVE,
    EOF,
    NAME,
    NUMBER,
    PUNCT,
    STRING,
    Lexer,
    scan,
    scan_directives,
)


def tokens(src: str) -> list[tuple[str, object]]:
    result: list[tuple[str, object]] = []
    pos = 0
    while True:
        token = scan(src, pos)
        if token.kind == EOF:
            return result
        result.append((token.kind, token.value))
        pos = token.end


def test_every_token_kind() -> None:
    src = 'curve#2 param_curve.X_Scale 1 1. .5 -0.27852 1e-3 "X Translate" ( ) { } [ ] , ; = + - * / @'
    assert tokens(src) == [
        (NAME, "curve#2"),
        (NAME, "param_curve.X_Scale"),
        (NUMBER, 1.0),
        (NUMBER, 1.0),
        (NUMBER, 0.5),
        (PUNCT, "-"),
        (NUMBER, 0.27852),
        (NUMBER, 0.001),
        (STRING, "X Translate"),
        *[(PUNCT, c) for c in "(){}[],;=+-*/"],
        (BAD, "@"),
    ]


def test_both_comment_forms_are_skipped() -> None:
    assert tokens("a /* b\n c */ d // e\n f") == [(NAME, "a"), (NAME, "d"), (NAME, "f")]


def test_block_comments_do_not_nest() -> None:
    assert tokens("/* a /* b */ c */") == [(NAME, "c"), (PUNCT, "*"), (PUNCT, "/")]


def test_unterminated_comment_reports_its_opening() -> None:
    token = scan("a\n  /* never closed", 1)
    assert token.kind == EOF and token.problem is not None
    assert (token.problem.code, token.problem.start) == ("SDL102", 4)


def test_string_escapes() -> None:
    assert tokens(r'"say \"hi\" \\ there"') == [(STRING, 'say "hi" \\ there')]


def test_unterminated_string_stops_at_the_end_of_its_line() -> None:
    token = scan('"abc\nnext', 0)
    assert token.kind == STRING and token.problem is not None and token.problem.code == "SDL103"
    assert token.end == 4
    assert scan("x", 0).kind == NAME


@pytest.mark.parametrize("text", ["1.2.3", "12abc", "1e", "2e-", "3.x"])
def test_malformed_numbers_are_one_invalid_token(text: str) -> None:
    token = scan(text + " ;", 0)
    assert (token.kind, token.end, token.value) == (NUMBER, len(text), None)
    assert token.problem is not None and token.problem.code == "SDL104"


def test_number_overflow_is_invalid() -> None:
    token = scan("1e999", 0)
    assert token.value is None and token.problem is not None and token.problem.variant == "overflow"


def test_preprocessor_lines_only_at_line_start() -> None:
    assert scan('  #include "a.sdl"\n', 0).kind == DIRECTIVE
    assert scan("x #define", 1).kind == BAD


def test_directive_continues_after_backslash_newline() -> None:
    src = "#define LONG 1 \\\n  + 2\nname"
    token = scan(src, 0)
    assert token.kind == DIRECTIVE and src[token.end :].strip() == "name"


def test_directives_are_recorded_and_skipped_by_the_lexer() -> None:
    lexer = Lexer('#include "a.sdl"\n#define X 1\nname', DiagnosticSink())
    assert lexer.token.kind == NAME
    assert [(d.name, d.target) for d in lexer.directives] == [("include", "a.sdl"), ("define", None)]


def test_a_run_of_bad_characters_is_one_token() -> None:
    assert tokens("a ¤¤¤ b") == [(NAME, "a"), (BAD, "¤¤¤"), (NAME, "b")]


def test_no_break_space_is_not_white_space() -> None:
    assert tokens("a\u00a0b") == [(NAME, "a"), (BAD, "\u00a0"), (NAME, "b")]


def test_byte_order_mark_is_skipped() -> None:
    lexer = Lexer("\ufeffDEFINITION", DiagnosticSink())
    assert (lexer.token.kind, lexer.token.start) == (NAME, 1)


def test_peek_reports_nothing() -> None:
    sink = DiagnosticSink()
    lexer = Lexer("a 1.2.3", sink)
    assert lexer.peek().kind == NUMBER
    assert sink.items == []
    lexer.advance()
    lexer.advance()
    assert [d.code for d in sink.items] == ["SDL104"]


def test_depth_counts_open_parentheses_and_brackets() -> None:
    lexer = Lexer("( [ ( ) x", DiagnosticSink())
    depths = []
    while lexer.kind != EOF:
        lexer.advance()
        depths.append(lexer.depth)
    assert depths == [1, 2, 3, 2, 2]


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_positions_with_every_line_ending(newline: str) -> None:
    src = newline.join(["first", "second line", "third"])
    source = SourceMap(src)
    offset = src.index("line")
    assert (source.position(offset).line, source.position(offset).column) == (2, 8)
    assert source.position(src.index("third")).line == 3


def test_columns_count_code_points() -> None:
    src = "é😀 x"
    position = SourceMap(src).position(src.index("x"))
    assert (position.line, position.column, position.offset) == (1, 4, 3)


@pytest.mark.parametrize(
    "text",
    [
        '#include "a.sdl"\n',
        '\ufeff  #include "a.sdl"\n',
        "x = 1;\r  \t#define A\r",
        "x = 1;\n\f#pragma once\n",
        '/* a\n#include "hidden.sdl"\n */ x;\n#if 1\n',
    ],
)
def test_a_line_starting_with_a_hash_is_scanned_for_directives(text: str) -> None:
    """The quick look for a ``#`` first on a line lets every such text through to the scan,
    which finds what the lexer finds."""
    lexer = Lexer(text, DiagnosticSink())
    while lexer.kind != EOF:
        lexer.advance()
    assert lexer.directives
    assert scan_directives(text) == lexer.directives


def test_a_hash_inside_a_line_is_no_directive() -> None:
    assert scan_directives('x = "a#b"; y # 2;\n  z#\n') == []
