"""Tokens of Animation SDL (language reference §2).

``scan(src, pos)`` is a pure function that reads the token at or after ``pos``; lexical problems
come back inside the token instead of being raised, so the parser decides how to report them and a
look-ahead has no side effects. ``Lexer`` is the parser's cursor over ``scan``: it reports the
problems, records preprocessor lines and counts open parentheses for error recovery.
"""

from __future__ import annotations

import math
import re
from typing import Any, Final, NamedTuple

from ..diagnostics import DiagnosticSink
from ..model import Directive

__all__ = [
    "BAD",
    "DIRECTIVE",
    "EOF",
    "NAME",
    "NUMBER",
    "PUNCT",
    "SKIP",
    "STRING",
    "Lexer",
    "Problem",
    "Token",
    "describe_char",
    "scan",
    "scan_directives",
    "shortened",
    "source_text",
    "unexpected_characters",
]

NAME: Final = "name"
NUMBER: Final = "number"
STRING: Final = "string"
PUNCT: Final = "punct"
#: A run of characters that cannot start a token; the parser reports it (SDL101 or SDL201).
BAD: Final = "bad"
DIRECTIVE: Final = "directive"
EOF: Final = "eof"

#: White space and complete comments: what the lexer skips before a token (a pattern, for the
#: fast paths that read statements in one match to skip the same). Possessive: what it skipped
#: is never given back (a blank or a comment cannot start a token).
SKIP = r"(?:[ \t\n\r\f\v]++|//[^\r\n]*+|/\*[^*]*+\*++(?:[^/*][^*]*+\*++)*+/)*+"
#: White space and complete comments, then the token if it is an ordinary one: one match per
#: token. Anything else (end, unterminated string, directive, bad character) is looked at after.
#: What is glued to a number (``glued``: anything from its set) makes the number invalid.
#: Every quantifier is possessive (``*+``, ``++``, ``?+``): the token is optional, so the first,
#: greedy way through is always the match and nothing is ever given back, and saying so spares
#: the engine the states it would keep to give back (a third of the cost of a match).
_SKIP_TOKEN = re.compile(
    SKIP
    + r"""
       (?:(?P<name>[A-Za-z_][A-Za-z0-9_#.]*+)
         |(?P<number>(?:[0-9]++\.?+[0-9]*+|\.[0-9]++)(?:[eE][-+]?+[0-9]++)?+)(?P<glued>(?:[A-Za-z0-9_.#]|(?<=[eE])[-+])++)?+
         |(?P<punct>[(){}\[\],;=+\-*/])
         |(?P<string>"(?:[^"\\\r\n]|\\[^\r\n])*+"))?+""",
    re.VERBOSE,
)
_STRING_REST = re.compile(r'"(?:[^"\\\r\n]|\\[^\r\n])*\\?')
_ESCAPE = re.compile(r"\\([\"\\])")
#: Characters that start no token, nor a directive, string or number, after the first.
_NOT_TOKEN = r"[^A-Za-z0-9_(){}\[\],;=+\-*/\"#. \t\n\r\f\v]"
_BAD_RUN = re.compile(_NOT_TOKEN + "*")
#: A bad run as ``scan`` reads it (but one that starts with ``#``, which a directive may), then
#: what ``scan`` skips before the next token.
_BAD_STEP = re.compile(rf"((?:{_NOT_TOKEN}|\.(?![0-9])){_NOT_TOKEN}*)(?>{SKIP})")
_LINE_END = re.compile(r"[^\r\n]*")
_INCLUDE = re.compile(r'#[ \t]*include[ \t]*(?:"([^"\r\n]*)"|<([^>\r\n]*)>)')
_DIRECTIVE_NAME = re.compile(r"#[ \t]*([A-Za-z_][A-Za-z0-9_]*)")


class Problem(NamedTuple):
    """A lexical problem found while scanning, reported by the Lexer (never by ``scan``)."""

    code: str
    variant: str
    start: int
    end: int
    fields: tuple[tuple[str, str], ...] = ()


class Token(NamedTuple):
    kind: str
    start: int
    end: int
    #: str for names, strings, punctuation and bad runs; float for numbers (None when invalid).
    value: str | float | None
    problem: Problem | None = None

    def punct_in(self, chars: str) -> bool:
        """Whether this is one of the punctuation marks in ``chars``."""
        return self.kind == PUNCT and isinstance(self.value, str) and self.value in chars


#: Makes a token from its five fields without the Python-level ``__new__`` of a NamedTuple
#: (the common tokens are made millions of times).
_token = tuple.__new__


_NAME_GROUP, _NUMBER_GROUP, _GLUED_GROUP, _PUNCT_GROUP = (
    _SKIP_TOKEN.groupindex[g] for g in ("name", "number", "glued", "punct")
)
_skip_token = _SKIP_TOKEN.match


def scan(src: str, pos: int) -> Token:
    """The token that starts at or after ``pos``, skipping white space and comments."""
    m = _skip_token(src, pos)
    assert m is not None
    group = m.lastindex
    if group is not None:
        # The token is the last of the match: its end is the match's (one call, no tuple).
        end = m.end()
        if group == _NAME_GROUP:
            value = m[group]
            return _token(Token, (NAME, end - len(value), end, value, None))
        if group == _PUNCT_GROUP:
            start = end - 1
            char = src[start]
            if char == "/" and src.startswith("/*", start):
                opening = shortened(src[start : _LINE_END.match(src, start).end()])  # type: ignore[union-attr]
                problem = Problem("SDL102", "default", start, start + 2, (("text", opening),))
                return Token(EOF, len(src), len(src), None, problem)
            return _token(Token, (PUNCT, start, end, char, None))
        if group == _NUMBER_GROUP:
            value = float(m[group])
            if value < math.inf:  # a plain number: nothing glued to it, not too large
                return _token(Token, (NUMBER, m.start(group), end, value, None))
            return _invalid_number(src, m.start(group), end, "overflow")
        if group == _GLUED_GROUP:
            return _invalid_number(src, m.start(_NUMBER_GROUP), end, "default")
        start = m.start(group)
        return Token(STRING, start, end, _ESCAPE.sub(r"\1", src[start + 1 : end - 1]))
    pos = m.end()
    if pos >= len(src):
        return Token(EOF, len(src), len(src), None)
    char = src[pos]
    if char == '"':
        end = _STRING_REST.match(src, pos).end()  # type: ignore[union-attr]
        problem = Problem("SDL103", "default", pos, pos + 1, (("text", shortened(src[pos:end])),))
        return Token(STRING, pos, end, _ESCAPE.sub(r"\1", src[pos + 1 : end]), problem)
    if char == "#" and _DIRECTIVE_NAME.match(src, pos) and _at_line_start(src, pos):
        return Token(DIRECTIVE, pos, _directive_end(src, pos), "#")
    end = max(_BAD_RUN.match(src, pos + 1).end(), pos + 1)  # type: ignore[union-attr]
    return Token(BAD, pos, end, src[pos:end])


def _invalid_number(src: str, start: int, end: int, variant: str) -> Token:
    """A number with something glued to it (``default``) or too large for a double (SDL104)."""
    problem = Problem("SDL104", variant, start, end, (("text", shortened(src[start:end])),))
    return Token(NUMBER, start, end, None, problem)


def shortened(text: str) -> str:
    """Text of the file as a message quotes it: a 400-digit number by its first 40 characters."""
    return text if len(text) <= 40 else text[:40] + "..."


def _at_line_start(src: str, pos: int) -> bool:
    line_start = max(src.rfind("\n", 0, pos), src.rfind("\r", 0, pos)) + 1
    if line_start == 0 and src.startswith("\ufeff"):
        line_start = 1  # the byte order mark is not part of the first line
    return not src[line_start:pos].strip(" \t\f\v")


def _directive_end(src: str, pos: int) -> int:
    """End of a preprocessor line, following backslash-newline continuations."""
    while True:
        end = _LINE_END.match(src, pos).end()  # type: ignore[union-attr]
        if not src[pos:end].endswith("\\") or end >= len(src):
            return end
        pos = end + (2 if src.startswith("\r\n", end) else 1)


def source_text(token: Token, src: str) -> str:
    """A token as a message quotes it: its text in the source, cut after 40 characters."""
    return shortened(src[token.start : token.end])


def unexpected_characters(text: str) -> tuple[str, dict[str, str]]:
    """The SDL101 variant and fields for a run of characters that start no token: the text (cut
    after 40 characters), and the code points of those that are not plain printable ASCII so
    invisible and look-alike characters show up (``'“x”' (code points 'U+201C U+201D')``)."""
    shown = text[:40]
    codes = [f"U+{ord(c):04X}" for c in shown if not (c.isascii() and c.isprintable())]
    if len(text) == 1:
        return ("code", {"char": shown, "codepoint": codes[0]}) if codes else ("default", {"char": shown})
    if codes:
        return "run_codes", {"chars": shown, "codepoints": " ".join(codes[:8])}
    return "run", {"chars": shown}


def describe_char(char: str) -> str:
    """``':'`` for ASCII, ``'“' (U+201C)`` for the rest so invisible characters show up."""
    if char.isascii() and char.isprintable():
        return f"'{char}'"
    shown = char if char.isprintable() else ""
    return f"'{shown}' (U+{ord(char):04X})" if shown else f"U+{ord(char):04X}"


class Lexer:
    """The parser's cursor: the current token, with its problems reported once it is consumed.

    A token's problem (an invalid number, an unterminated string) is reported when the parser
    moves past it, so it lands within the construct that holds the token. ``depth`` counts
    parentheses and brackets opened and not yet closed, which lets the parser resynchronise at a
    ``;`` that belongs to the statement it abandons. ``prev_end`` is where the last consumed token
    ended, for diagnostics about something missing after it.
    """

    __slots__ = ("depth", "directives", "prev_end", "prev_problem", "sink", "src", "token")

    def __init__(self, src: str, sink: DiagnosticSink) -> None:
        self.src = src
        self.sink = sink
        self.depth = 0
        self.prev_end = 0
        #: Whether the last consumed token had a lexical problem: what follows it is then likely
        #: garbled too, and is not reported again.
        self.prev_problem = False
        self.directives: list[Directive] = []
        self.token = Token(EOF, 0, 0, None)
        self.reset(1 if src.startswith("\ufeff") else 0)

    @property
    def kind(self) -> str:
        return self.token.kind

    def is_punct(self, char: str) -> bool:
        token = self.token
        return token.kind == PUNCT and token.value == char

    def is_name(self, word: str) -> bool:
        token = self.token
        return token.kind == NAME and token.value == word

    def advance(self) -> Token:
        """Consume the current token (reporting its problem) and return it."""
        current = self.token
        if current.kind == PUNCT:
            value = current.value
            if value == "(" or value == "[":
                self.depth += 1
            elif value == ")" or value == "]":
                self.depth -= 1
        if current.problem is not None:
            self.prev_problem = True
            self._report(current.problem)
        else:
            self.prev_problem = False
        end = self.prev_end = current.end
        token = scan(self.src, end)
        self.token = self._directives(token) if token.kind == DIRECTIVE else token
        return current

    def skip_bad(self) -> int:
        """Consume the current token, a bad run, and the bad runs that follow it with only white
        space and comments between: how many (one match each, no token: for a file of them
        past the diagnostic limit, where each is only counted)."""
        src, step = self.src, _BAD_STEP.match
        pos = end = self.token.start
        count = 0
        while (match := step(src, pos)) is not None:
            count += 1
            end, pos = match.end(1), match.end()
        if not count:  # a '#' that starts no directive
            self.advance()
            return 1
        self.jump(pos, end)
        return count

    def flush(self) -> None:
        """Report the current token's problem now (the end-of-file token is never consumed)."""
        problem = self.token.problem
        if problem is not None:
            self._report(problem)
            self.token = self.token._replace(problem=None)

    def _report(self, problem: Problem) -> None:
        if self.sink.full:
            self.sink.count(problem.code)
            return
        fields: dict[str, Any] = dict(problem.fields)
        self.sink.add(problem.code, problem.start, problem.end, variant=problem.variant, **fields)

    def peek(self, after: Token | None = None) -> Token:
        """The token after the current one (or after ``after``), without reporting anything."""
        token = scan(self.src, (after or self.token).end)
        while token.kind == DIRECTIVE:
            token = scan(self.src, token.end)
        return token

    def jump(self, pos: int, last: int | None = None) -> None:
        """Consume what a fast path read up to ``pos`` without tokens: none of it had a problem,
        the last of it ended at ``last`` (``pos`` unless given), the token at or after ``pos``
        is current."""
        self.prev_problem = False
        self.prev_end = pos if last is None else last
        self.reset(pos)

    def reset(self, pos: int) -> None:
        """Make the token at or after ``pos`` current (used after a fast path read ahead)."""
        token = scan(self.src, pos)
        self.token = self._directives(token) if token.kind == DIRECTIVE else token

    def _directives(self, token: Token) -> Token:
        """Record preprocessor lines from ``token`` on; the first other token."""
        while token.kind == DIRECTIVE:
            self.directives.append(_directive(self.src, token))
            token = scan(self.src, token.end)
        return token


#: What can hide a ``#`` from the lexer (comments, strings, a directive's own continued lines),
#: and a directive: a ``#`` and a name first on its line (after blanks, and the BOM on line 1).
_DIRECTIVE_SCAN = re.compile(
    r"""/\*(?:[^*]|\*(?!/))*(?:\*/|\Z)
       |//[^\r\n]*
       |"(?:[^"\\\r\n]|\\[^\r\n])*(?:"|\\?)
       |(?:(?<=[\r\n])|\A\ufeff?)[ \t\f\v]*(?P<directive>\#[ \t]*[A-Za-z_](?:[^\r\n\\]|\\(?:\r\n|[\r\n]|(?![\r\n])))*)""",
    re.VERBOSE,
)


def _maybe_directive(src: str) -> bool:
    """Whether a ``#`` stands first on a line (after blanks, and the BOM on line 1): without
    one a text has no directive (comments and strings only hide directives), and looking at
    each ``#`` is many times quicker than the scan."""
    at = src.find("#")
    while at >= 0:
        start = at
        while start > 0 and src[start - 1] in " \t\f\v":
            start -= 1
        if start == 0 or src[start - 1] in "\r\n" or (start == 1 and src[0] == "\ufeff"):
            return True
        at = src.find("#", at + 1)
    return False


def scan_directives(src: str) -> list[Directive]:
    """The preprocessor lines of a text, exactly those the parser finds, without parsing it.

    A ``#`` starts a directive only first on its line and outside comments and strings; nothing
    else the lexer reads spans a line break, so finding comments, strings and directives is
    enough. A batch uses this to learn what each file includes before reading any of them.
    """
    found: list[Directive] = []
    if not _maybe_directive(src):
        return found
    for match in _DIRECTIVE_SCAN.finditer(src):
        start = match.start("directive")
        if start >= 0:
            found.append(_directive(src, Token(DIRECTIVE, start, match.end("directive"), "#")))
    return found


def _directive(src: str, token: Token) -> Directive:
    text = src[token.start : token.end]
    include = _INCLUDE.match(text)
    if include is not None:
        target = include.group(1) if include.group(1) is not None else include.group(2)
        return Directive("include", token.start, token.end, target)
    named = _DIRECTIVE_NAME.match(text)
    return Directive(named.group(1) if named else "", token.start, token.end, None)
