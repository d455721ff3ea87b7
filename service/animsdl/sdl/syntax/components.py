"""The components of a declaration, ``key = value, ...)`` after its ``(``, read precisely
(language reference §3): the curves', parameter curves' and motion curves' bodies.

A component's reader is the declaration's (``handlers``); this module reads the keys, reports
the unknown, repeated and missing ones, and recovers from a value with an error at the next
component, so that one bad value does not lose the rest of the declaration.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

from ..model import EXTRAPOLATION_WORDS, Declaration, Extrapolation, MotionCurve, ParameterCurve, location
from ..offsets import span_end, span_start
from ..suggest import did_you_mean
from .lexer import NAME, PUNCT, Token
from .reader import Reader, Syntax

__all__ = ["components", "extrapolation_of", "missing"]


def components(
    r: Reader,
    kind: str,
    name: str,
    handlers: dict[str, Callable[[], None]],
    positional: Callable[[], None] | None = None,
    given: tuple[str, ...] = (),
) -> set[str]:
    """Read ``key = value, ...)`` after the ``(``; returns the keys given.

    ``given`` names components a fast path has already read (the cursor is after them).
    Unknown keys are skipped with SDL303; a repeated key is skipped with SDL305 (the first value
    stands). A value with an error is skipped to the next component, so a single bad value does
    not lose the rest of the declaration.
    """
    lex = r.lex
    depth = lex.depth
    seen: set[str] = set(given)

    def starts_component(token: Token) -> bool:
        return token.kind == NAME

    if lex.is_punct(")"):
        lex.advance()
        return seen
    first = True
    while True:
        token = lex.token
        if positional is not None and first and token.kind == NAME and not _is_assignment(r):
            seen.add("curve")
            try:
                positional()
            except Syntax:
                r.skip_item(depth, starts_component)
        else:
            key = r.name("component_name", {"name": name, "kind": kind})
            word = str(key.value)
            r.expect("=", "component_equals", {"component": word})
            handler = handlers.get(word)
            if handler is None:
                hint = functools.partial(did_you_mean, word, list(handlers), key=str)
                r.report("SDL303", key.start, key.end, component=word, kind=kind, name=name, hint=hint)
                _skip_value(r, depth, starts_component, word)
            elif word in seen:
                r.report("SDL305", key.start, key.end, component=word, kind=kind, name=name)
                _skip_value(r, depth, starts_component, word)
            else:
                seen.add(word)
                try:
                    handler()
                except Syntax:
                    r.skip_item(depth, starts_component)
        first = False
        if lex.is_punct(","):
            lex.advance()
        elif lex.is_punct(")"):
            lex.advance()
            return seen
        else:
            r.fail("after_component", {"name": name, "kind": kind})


def _skip_value(r: Reader, depth: int, starts_component: Callable[[Token], bool], word: str) -> None:
    """Skip the value of a component that is not read; a value cut off is still an error."""
    try:
        r.skip_item(depth, starts_component)
    except Syntax:
        r.fail("after_value", {"component": word})


def _is_assignment(r: Reader) -> bool:
    following = r.lex.peek()
    return following.kind == PUNCT and following.value == "="


def extrapolation_of(r: Reader, target: ParameterCurve | MotionCurve, component: str) -> Callable[[], None]:
    """The reader of ``in`` or ``out``; IDENTITY on a motion path is SDL332 (used as CONSTANT)."""

    def read() -> None:
        token = r.lex.token
        value = _extrapolation(r, component)
        if value is Extrapolation.IDENTITY and isinstance(target, MotionCurve):
            r.report("SDL332", token.start, token.end, word=token.value, where=location(target))
        elif value is not None:
            setattr(target, "pre" if component == "in" else "post", value)

    return read


def _extrapolation(r: Reader, component: str) -> Extrapolation | None:
    prefix = "PRE" if component == "in" else "POST"
    token = r.name("extrapolation", {"example": f"{prefix}_CONSTANT", "component": component})
    word = str(token.value)
    found = EXTRAPOLATION_WORDS.get(word)
    if found is None and r.at_end(token):
        return None
    if found is None:
        choices = [w for w in EXTRAPOLATION_WORDS if w.startswith(prefix + "_")]
        r.report(
            "SDL330", token.start, token.end, word=word, hint=functools.partial(did_you_mean, word, choices)
        )
        return None
    given, value = found
    if given != prefix:
        hint = f"use {prefix}_{value.name}"
        r.report(
            "SDL331", token.start, token.end, word=word, prefix=f"{given}_", component=component, hint=hint
        )
        return None
    return value


def missing(r: Reader, declaration: Declaration, component: str) -> None:
    span = declaration.name_span
    r.report(
        "SDL304",
        span_start(span),
        span_end(span),
        kind=declaration.kind,
        name=declaration.name,
        component=component,
    )
