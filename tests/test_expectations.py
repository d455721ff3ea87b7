"""What the parser expected: every variant it names exists, and a stray mark is recognised."""

from __future__ import annotations

import ast
from pathlib import Path

import animsdl.sdl.syntax
from animsdl.sdl.expectations import EXPECTED, mark
from animsdl.sdl.reading import read

SYNTAX = Path(animsdl.sdl.syntax.__file__).parent
#: The reader's methods that take an ``EXPECTED`` variant, and which positional argument it is.
_TAKES_VARIANT = {"fail": 0, "unexpected": 0, "name": 0, "open_paren": 0, "terminator": 0, "expect": 1}
#: Those taking the suffix of variants: ``number`` makes ``number_<what>`` (and the expression's
#: close), ``components`` ``open_<what>``, ``before_<what>``, ``close_<what>`` and the numbers.
_TAKES_SUFFIX = {
    "number": ("number_", "close_expression_"),
    "components": ("open_", "before_", "close_", "number_", "close_expression_"),
}


def _named_variants() -> set[str]:
    """Every variant the syntax modules name with a literal string, suffixes expanded."""
    named: set[str] = set()
    for path in SYNTAX.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)):
                continue
            method = node.func.attr
            position = _TAKES_VARIANT.get(method, 0)
            if (method not in _TAKES_VARIANT and method not in _TAKES_SUFFIX) or len(node.args) <= position:
                continue
            argument = node.args[position]
            if isinstance(argument, ast.Constant) and isinstance(argument.value, str):
                prefixes = _TAKES_SUFFIX.get(method, ("",))
                named |= {prefix + argument.value for prefix in prefixes}
    return named


def test_every_expectation_the_parser_names_is_a_variant_and_most_are_named() -> None:
    named = _named_variants()
    assert named - set(EXPECTED) == set()
    # The rest are made by f-strings: the lists' and the number groups' own variants.
    assert {
        variant for variant in set(EXPECTED) - named if "list" not in variant and "item" not in variant
    } <= {
        f"{prefix}{what}"
        for prefix in ("open_", "before_", "close_", "number_", "close_expression_")
        for what in ("triple", "in_tangent", "out_tangent", "coordinates", "scalar")
    }


def test_a_phrase_starting_with_a_quoted_mark_gives_that_mark() -> None:
    assert mark("end_type") == "';'"
    assert mark("open_curve") == "'('"
    assert mark("vertex_item") == "'parameter_vertex'"
    assert mark("declaration") is None


def _first_sdl201(src: str) -> str:
    return next(d.message for d in read(src.encode()).diagnostics if d.code == "SDL201")


def test_each_list_has_its_own_expectations() -> None:
    vertices = "DEFINITION\nparameter_curve p ( cvs = pv(0, 0, TAN_SMOOTH, (1, 0), TAN_SMOOTH, (1, 0)) );\n"
    knots = "DEFINITION\ncurve c ( degree = 1, knots = (0, 1 2), cvs = ( cv((0, 0, 0), 1), cv((1, 0, 0), 1) ) );\n"
    assert _first_sdl201(vertices) == "expected '(' to open the vertex list, found 'pv'"
    assert _first_sdl201(knots) == "expected ',' or ')' after the knot, found '2'"


def test_an_end_of_file_names_its_line_and_the_names_expected() -> None:
    result = read(b"DEFINITION\nscalar k =")
    assert [(d.code, d.message) for d in result.diagnostics if d.code == "SDL204"] == [
        ("SDL204", "unexpected end of file at line '2': expected a number for the scalar 'k'")
    ]
