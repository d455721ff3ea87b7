"""What the parser expected where a statement goes wrong: one fixed phrase per expectation.

SDL201 ("expected ..., found '...'") and SDL204 ("unexpected end of file ...: expected ...")
say what the parser was looking for. Each expectation is a variant of both rules, its phrase
fixed text with only the quoted name, keyword or component as fields (``'=' after the scalar
name '{name}'``), so that every value in the message stands in single quotes like everywhere
else (docs/semantics.md, SARIF2015) and no phrase is ever quoted inside another.

``EXPECTED`` maps the variant the parser names to its phrase; the catalogue makes the two
rules' templates from it. A phrase that starts with a quoted mark (``';'``, ``'('``) is an
expectation a single stray character can stand in for (``):`` for ``);``): ``mark`` gives it.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["EXPECTED", "mark"]

#: What a number is read for, by the variant's suffix (``number_degree``): ``Reader.number``.
_NUMBERS = {
    "type_argument": "a type-statement argument",
    "degree": "the degree",
    "scalar": "the scalar '{name}'",
    "vertex_time": "the vertex time",
    "vertex_value": "the vertex value",
    "cv_weight": "the CV's weight",
    "knot": "a knot",
    "triple": "component '{component}' of the triple '{name}'",
    "in_tangent": "component '{component}' of the in-tangent",
    "out_tangent": "component '{component}' of the out-tangent",
    "coordinates": "coordinate '{component}' of the CV",
}

#: The parenthesised groups of numbers, by the variant's suffix (``open_triple``):
#: ``Reader.components``; each of their numbers is the ``_NUMBERS`` entry of the same key.
_GROUPS = {
    "triple": ("the triple '{name}'", "component"),
    "in_tangent": ("the in-tangent", "component"),
    "out_tangent": ("the out-tangent", "component"),
    "coordinates": ("the CV's coordinates", "coordinate"),
}

#: The lists (``ListSpec.label`` in lower case) and what one of their items is called.
_LISTS = {"vertex": "vertex", "cv": "CV", "knot": "knot"}

_FIXED = {
    "declaration": "a declaration",
    "end_declaration": "';' after the '{keyword}' declaration",
    "declaration_name": "a name after '{keyword}'",
    "open_curve": "'(' after the curve name '{name}'",
    "open_parameter_curve": "'(' after the parameter_curve name '{name}'",
    "open_motion_curve": "'(' after the motion_curve name '{name}'",
    "path_curve": "the name of the curve the path follows",
    "scalar_equals": "'=' after the scalar name '{name}'",
    "triple_equals": "'=' after the triple name '{name}'",
    "component_name": "a component of '{name}' (kind '{kind}')",
    "component_equals": "'=' after '{component}'",
    "after_component": "',' or ')' after a component of '{name}' (kind '{kind}')",
    "after_value": "',' or ')' after the value of '{component}'",
    "extrapolation": "an extrapolation type such as '{example}' for '{component}'",
    "tangent_type": "a tangent type such as 'TAN_SMOOTH'",
    "vertex_item": "'parameter_vertex' (or 'pv'), or the name of one",
    "open_vertex": "'(' after parameter_vertex",
    "after_vertex_time": "',' after the vertex time",
    "after_vertex_value": "',' after the vertex value",
    "after_in_tangent_type": "',' after the in-tangent type",
    "after_in_tangent": "',' after the in-tangent",
    "after_out_tangent_type": "',' after the out-tangent type",
    "close_vertex": "')' to close the parameter_vertex",
    "cv_item": "'cv', or the name of one",
    "open_cv": "'(' after cv",
    "before_cv_weight": "',' before the CV's weight",
    "close_cv": "')' to close the cv",
    "paren": "'('",
    "statement": "a type or channel statement",
    "item_type": "the item type in double quotes after 'type'",
    "open_type": "'(' after the item type '{type}'",
    "close_type": "')' to close the type statement's arguments",
    "end_type": "';' after the type statement",
    "channel_name": "the channel name in double quotes after 'channel'",
    "open_channel": "'(' after the channel name '{channel}'",
    "close_action": "')' after the action '{name}'",
    "end_channel": "';' after the channel statement",
    "action_name": "the name of an action",
    "after_warp": "',' or ')' in the time warps of '{name}'",
    "axis": "an axis X, Y or Z",
    "close_axis": "']' to close the axis",
}


def _derived() -> dict[str, str]:
    phrases = {}
    for key, subject in _NUMBERS.items():
        phrases[f"number_{key}"] = f"a number for {subject}"
        phrases[f"close_expression_{key}"] = f"')' to close the expression for {subject}"
    for key, (group, part) in _GROUPS.items():
        phrases[f"open_{key}"] = f"'(' to open {group}"
        phrases[f"before_{key}"] = f"',' before {part} '{{component}}' of {group}"
        phrases[f"close_{key}"] = f"')' to close {group}"
    for key, item in _LISTS.items():
        phrases[f"open_{key}_list"] = f"'(' to open the {item} list"
        phrases[f"after_{key}_item"] = f"',' or ')' after the {item}"
    return phrases


def _expected() -> dict[str, str]:
    derived = _derived()
    if clash := derived.keys() & _FIXED.keys():
        raise ValueError(f"expectations named twice: {sorted(clash)}")
    return {**_FIXED, **derived}


#: Every expectation by the variant name the parser reports it with.
EXPECTED: Mapping[str, str] = _expected()


def mark(expected: str) -> str | None:
    """The quoted punctuation or keyword ``expected`` starts with (``"';'"``), if it does: the
    token a single stray character may be a slip for."""
    phrase = EXPECTED[expected]
    return phrase.split(" ")[0] if phrase.startswith("'") else None
