"""What a diagnostic rule is: its code, severities, wording and help, and how a message is made.

A rule has a default severity, a short title (the catalogue table of the language reference),
message templates filled in with ``str.format`` fields by the code that detects the problem
(``"default"`` plus named variants where one problem reads differently in different places), a
description of why it matters and help on what to do. The rules themselves are the table of
``catalogue``.

A rule's ``name`` (a Pascal-case identifier, as SARIF's ``name`` wants) is derived once from its
title (``_pascal_name``) and is as stable as the code: ``tests/test_catalogue.py`` lists every
code's name, and a title reworded after publication keeps its old name by passing ``name=``.

A message is made from its template with ``Rule.render``, which also gives the *arguments*: each
field as formatted into the message, in the order the fields first appear. With ``Rule.pieces``
(the template as literal text and argument numbers) a consumer that fills in arguments itself
(SARIF's ``messageStrings``) gets exactly the message ``render`` wrote.
"""

from __future__ import annotations

import re
import string
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum

from .escapes import escape_text

__all__ = ["QUOTED_LIMIT", "Rule", "Severity", "make_rule"]


class Severity(StrEnum):
    ERROR = "error"
    WARNING = "warning"
    INFO = "info"


@dataclass(frozen=True, slots=True)
class Rule:
    code: str
    severity: Severity
    title: str
    messages: Mapping[str, str]
    description: str
    help: str
    #: Every severity the rule can be reported with (the default first).
    severities: tuple[Severity, ...] = ()
    #: The Pascal-case identifier of the rule (SARIF ``name``): stable like the code.
    name: str = ""
    #: Each template as literal text and argument numbers (``pieces``), made once.
    _pieces: Mapping[str, tuple[str | int, ...]] = field(default_factory=dict, repr=False, compare=False)
    #: Each template's fields with their format specs, in argument order.
    _fields: Mapping[str, tuple[tuple[str, str], ...]] = field(
        default_factory=dict, repr=False, compare=False
    )

    def message(self, variant: str = "default", **fields: object) -> str:
        """The message of ``variant``; text fields (which quote the file) are escaped."""
        return self.render(variant, **fields)[0]

    def render(self, variant: str = "default", **fields: object) -> tuple[str, tuple[str, ...]]:
        """The message of ``variant`` and its arguments (each field as the message shows it, as
        ``str.format`` would write it); the message is made from the arguments."""
        arguments = tuple(
            format(_quoted(value) if isinstance(value, str) else value, spec)
            for value, spec in ((fields[name], spec) for name, spec in self._fields[variant])
        )
        message = "".join(
            piece if isinstance(piece, str) else arguments[piece] for piece in self._pieces[variant]
        )
        return message, arguments

    def pieces(self, variant: str = "default") -> tuple[str | int, ...]:
        """The template of ``variant`` as literal text (braces as they read) and argument numbers:
        joining the text with ``arguments[n]`` for each number ``n`` gives ``render``'s message."""
        return self._pieces[variant]

    @property
    def all_severities(self) -> tuple[Severity, ...]:
        return self.severities or (self.severity,)


#: Characters of a file's text a message quotes at most; the rest is counted, not copied.
QUOTED_LIMIT = 120


def _quoted(text: str) -> str:
    """A text field as a message shows it: escaped (``escape_text``) and, past ``QUOTED_LIMIT``
    characters, cut with the count of the rest, so that a megabyte-long name makes a message of
    a line, not a copy of itself in every output (the range still covers all of it)."""
    if len(text) <= QUOTED_LIMIT:
        return escape_text(text)
    rest = len(text) - QUOTED_LIMIT
    return f"{escape_text(text[:QUOTED_LIMIT])}[... {rest:,} more characters]"


def make_rule(
    code: str,
    severity: Severity,
    title: str,
    messages: str | Mapping[str, str],
    description: str,
    help: str,
    severities: tuple[Severity, ...] = (),
    name: str | None = None,
) -> Rule:
    if isinstance(messages, str):
        messages = {"default": messages}
    parsed = {variant: _parse(template) for variant, template in messages.items()}
    return Rule(
        code,
        severity,
        title,
        messages,
        description,
        help,
        severities,
        name or _pascal_name(title),
        {variant: pieces for variant, (pieces, _) in parsed.items()},
        {variant: fields for variant, (_, fields) in parsed.items()},
    )


def _parse(template: str) -> tuple[tuple[str | int, ...], tuple[tuple[str, str], ...]]:
    """A template as pieces (literal text, argument numbers) and its fields in argument order;
    a field used twice is one argument. Only plain ``{name}`` and ``{name:spec}`` fields."""
    pieces: list[str | int] = []
    fields: list[tuple[str, str]] = []
    for literal, name, spec, conversion in string.Formatter().parse(template):
        if literal:
            pieces.append(literal)
        if name is None:
            continue
        if conversion or not name.isidentifier() or "{" in (spec or ""):
            raise ValueError(f"template field {name!r} of {template!r} is not a plain field")
        key = (name, spec or "")
        if key not in fields:
            fields.append(key)
        pieces.append(fields.index(key))
    return tuple(pieces), tuple(fields)


_WORD = re.compile(r"[A-Za-z0-9]+")


def _pascal_name(title: str) -> str:
    """``"not UTF-8 text / binary SDL"`` → ``"NotUtf8TextBinarySdl"``: each word capitalised and
    the rest of it lower case, a word of digits joined to the word before, one-letter words (the
    article "a", the "s" of "list's") left out, so the name is one Pascal-case identifier."""
    name = ""
    for word in _WORD.findall(title):
        if word.isdigit() and name:
            name += word
        elif len(word) > 1:
            name += word[0].upper() + word[1:].lower()
    return name
