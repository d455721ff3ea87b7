"""A rule: names derived from titles, and messages with the arguments they were made from."""

from __future__ import annotations

import pytest

from animsdl.sdl.rule import QUOTED_LIMIT, Severity, make_rule

#: A rule with a field used twice and text fields (the catalogue's SDL342).
SDL342 = make_rule(
    "SDL342",
    Severity.ERROR,
    "t",
    "'{name}' is a '{kind}', not a '{expected}': the cvs list of a '{owner}' takes '{expected}' items",
    "d",
    "h",
)


def test_a_name_is_derived_from_the_title_unless_given() -> None:
    derived = make_rule("SDL999", Severity.ERROR, "IK type on a list's CV / UTF-8 text", "m", "d", "h")
    assert derived.name == "IkTypeOnListCvUtf8Text"
    kept = make_rule("SDL999", Severity.ERROR, "a reworded title", "m", "d", "h", name="ExpectedTokenMissing")
    assert kept.name == "ExpectedTokenMissing"


def test_render_gives_the_message_and_each_field_as_the_message_shows_it() -> None:
    rule = make_rule(
        "SDL999", Severity.ERROR, "t", "byte '0x{byte:02X}' at '{offset}' of '{byte:d}'", "d", "h"
    )
    message, arguments = rule.render(byte=0xE7, offset=18)
    assert message == "byte '0xE7' at '18' of '231'"
    assert arguments == ("E7", "18", "231")
    assert rule.pieces() == ("byte '0x", 0, "' at '", 1, "' of '", 2, "'")


def test_a_field_used_twice_is_one_argument_and_text_fields_are_escaped() -> None:
    message, arguments = SDL342.render(name="a\x00b", kind="cv", expected="parameter_vertex", owner="curve")
    assert arguments == ("a\\x00b", "cv", "parameter_vertex", "curve")
    assert (
        message == "'a\\x00b' is a 'cv', not a 'parameter_vertex': the cvs list of a 'curve' takes "
        "'parameter_vertex' items"
    )


def test_a_long_text_field_is_quoted_up_to_the_limit_and_the_rest_counted() -> None:
    name = "\x00" + "n" * (3 * QUOTED_LIMIT)
    message, (argument, *_) = SDL342.render(name=name, kind="cv", expected="e", owner="o")
    assert argument == "\\x00" + "n" * (QUOTED_LIMIT - 1) + f"[... {2 * QUOTED_LIMIT + 1:,} more characters]"
    assert message.startswith(f"'{argument}' is a 'cv'")
    assert SDL342.render(name="n" * QUOTED_LIMIT, kind="cv", expected="e", owner="o")[1][0] == (
        "n" * QUOTED_LIMIT
    )


def test_a_template_with_anything_but_plain_fields_is_refused() -> None:
    with pytest.raises(ValueError, match="not a plain field"):
        make_rule("SDL999", Severity.ERROR, "t", "value {value!r}", "d", "h")
