"""The parser's shared state and its error handling: expectations, recovery, expressions.

Every grammar rule is a function taking a ``Reader``. A rule that cannot go on records one
diagnostic and raises ``Syntax``; whoever catches it resynchronises (``resync`` at statement level,
``skip_item`` inside a list), so one mistake gives one diagnostic and the rest of the file is
still read. Nothing here recurses: nesting is bounded by ``max_depth`` and handled with explicit
stacks, so no input can exhaust the interpreter's stack.
"""

from __future__ import annotations

import array
import math
import re
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any, NoReturn

from ..diagnostics import DiagnosticSink, SourceMap
from ..expectations import mark
from ..model import Declaration, Document, Scalar, location
from .buffers import Buffers
from .lexer import (
    BAD,
    EOF,
    NAME,
    NUMBER,
    PUNCT,
    Lexer,
    Token,
    describe_char,
    shortened,
    source_text,
    unexpected_characters,
)

__all__ = ["SECTION_TITLES", "Reader", "Syntax"]

SECTION_TITLES = frozenset({"DEFINITION", "IK", "HIERARCHY", "ENVIRONMENT", "MODEL"})

_CLOSERS = {")": "(", "]": "[", "}": "{"}
_PRECEDENCE = {"+": 1, "-": 1, "*": 2, "/": 2, "neg": 3, "pos": 3}
_OPERATORS = ("+", "-", "*", "/")
#: Stray ``;`` and ``}`` between declarations, with only white space between them.
_STRAY_RUN = re.compile(r"[;}](?:[ \t\n\r\f\v]*+[;}])*+")


def _where(where: str | Declaration | None) -> str | None:
    """A diagnostic's logical location; a declaration's is named only when one is listed."""
    if where is None or isinstance(where, str):
        return where
    return location(where)


#: The names an expectation quotes, by field (none for most).
Fields = Mapping[str, str]
_NO_FIELDS: Fields = MappingProxyType({})


class Syntax(Exception):
    """Abandons the construct being read; its diagnostic has already been recorded."""


class Reader:
    """Cursor, diagnostics and document under construction for one parse."""

    __slots__ = (
        "buffers",
        "doc",
        "fast_paths",
        "first_sections",
        "lex",
        "max_depth",
        "sink",
        "source",
        "src",
        "statement_depth",
        "undefined",
        "undefined_at",
        "where",
    )

    def __init__(
        self,
        src: str,
        sink: DiagnosticSink,
        max_depth: int,
        fast_paths: bool = True,
        source: SourceMap | None = None,
    ) -> None:
        self.src = src
        #: Fast paths read a few fixed levels of nesting at once; with a tiny depth limit
        #: everything goes the precise way so that SDL208 is reported exactly where it belongs.
        self.fast_paths = fast_paths and max_depth >= 8
        #: Lists located by the fast path, converted once the whole file is read.
        self.buffers = Buffers(src)
        self.sink = sink
        self.lex = Lexer(src, sink)
        self.doc = Document(src)
        self.max_depth = max_depth
        #: Names used in expressions before any declaration, reported once the file is read, and
        #: their start and end offsets (a file may use a million: no objects for the offsets).
        self.undefined: list[str] = []
        self.undefined_at = array.array("Q")
        #: The logical location being read (``ik.1``, ``action:x``), attached to diagnostics.
        self.where: str | Declaration | None = None
        #: Line numbers for messages that name another line ("first at line 3").
        self.source = source or SourceMap(src)
        #: Offset of the first occurrence of each section title.
        self.first_sections: dict[str, int] = {}
        #: Parenthesis depth where the statement being read began: where to resynchronise.
        self.statement_depth = 0

    def report(self, code: str, start: int, end: int, **fields: Any) -> None:
        """Record a diagnostic located in what is being read (unless ``where`` is given)."""
        sink = self.sink
        if sink.full:
            sink.count(code, fields.get("severity"))
            return
        if "where" not in fields:
            fields["where"] = _where(self.where)
        sink.add(code, start, end, **fields)

    # -- what is where ---------------------------------------------------------------------

    def at_boundary(self, token: Token) -> bool:
        """A brace, a section title or the end: where no statement can extend past."""
        if token.kind == PUNCT:
            return token.punct_in("{}")
        return token.kind == EOF or (token.kind == NAME and token.value in SECTION_TITLES)

    def at_end(self, token: Token) -> bool:
        """A token cut off by the end of the file: the SDL204 that follows explains it."""
        return token.end >= len(self.src)

    def on_new_line(self, token: Token) -> bool:
        between = self.src[self.lex.prev_end : token.start]
        return "\n" in between or "\r" in between

    # -- expectations ----------------------------------------------------------------------

    def fail(self, expected: str, fields: Fields = _NO_FIELDS) -> NoReturn:
        self.unexpected(expected, fields)
        raise Syntax

    def unexpected(self, expected: str, fields: Fields = _NO_FIELDS) -> None:
        """Report that ``expected`` (an ``EXPECTED`` variant, its names in ``fields``) is missing
        at the current token (SDL201/202/204)."""
        token = self.lex.token
        if self.lex.prev_problem and token.kind != EOF:
            return
        if token.kind == EOF:
            self.lex.flush()
            line = self.source.position(token.start).line
            self.report("SDL204", token.start, token.end, variant=expected, line=line, **fields)
        elif token.kind == PUNCT and token.value in _CLOSERS and self._is_stray(token):
            close = str(token.value)
            self.report("SDL202", token.start, token.end, variant="close", close=close, open=_CLOSERS[close])
        elif token.kind == BAD:
            self.bad(token, expected, fields)
        elif self.sink.full:
            self.sink.count("SDL201")
        else:
            found = source_text(token, self.lex.src)
            self.report("SDL201", token.start, token.end, variant=expected, found=found, **fields)

    def bad(self, token: Token, expected: str | None = None, fields: Fields = _NO_FIELDS) -> None:
        """Report a run of characters that start no token.

        Where one character stands in for an expected punctuation mark (``):`` for ``);``) it is
        reported as that mark missing (SDL201), with a hint to replace it; anywhere else it is
        an unexpected character (SDL101).
        """
        text = str(token.value)
        replaced = mark(expected) if expected is not None and len(text) == 1 else None
        if self.sink.full:  # only counted: nothing to describe
            self.sink.count("SDL201" if replaced else "SDL101")
            return
        if replaced:
            hint = f"replace {describe_char(text)} with {replaced}"
            self.report("SDL201", token.start, token.end, variant=expected, found=text, hint=hint, **fields)
        else:
            variant, described = unexpected_characters(text)
            self.report("SDL101", token.start, token.end, variant=variant, **described)

    def _is_stray(self, token: Token) -> bool:
        return token.value != "}" and self.lex.depth <= 0

    def expect(self, char: str, expected: str, fields: Fields = _NO_FIELDS) -> Token:
        """Consume punctuation ``char`` or fail with "expected ``expected``" (an ``EXPECTED``
        variant, the names it quotes in ``fields``: a mapping, so that no call that succeeds
        pays for one)."""
        lex = self.lex
        token = lex.token
        if token.kind != PUNCT or token.value != char:
            self.fail(expected, fields)
        return lex.advance()

    def open_paren(self, expected: str, fields: Fields = _NO_FIELDS) -> Token:
        """Consume ``(``, refusing to nest deeper than the limit (SDL208)."""
        lex = self.lex
        token = lex.token
        if token.kind != PUNCT or token.value != "(":
            self.fail(expected, fields)
        if lex.depth >= self.max_depth:
            self.report("SDL208", token.start, token.end, limit=self.max_depth)
            raise Syntax
        return lex.advance()

    def name(self, expected: str, fields: Fields = _NO_FIELDS) -> Token:
        if self.lex.kind != NAME:
            self.fail(expected, fields)
        return self.lex.advance()

    def terminator(self, expected: str, fields: Fields = _NO_FIELDS) -> None:
        """Consume the ``;`` ending a statement (``expected`` names which, ``end_type``),
        repairing the two common slips in place.

        A single stray character where the ``;`` belongs (``):`` for ``);``) is taken as the
        ``;``; a statement whose ``;`` is missing at the end of its line is taken as ended.
        Either way one SDL201 is reported and reading goes on without skipping anything.
        """
        lex = self.lex
        token = lex.token
        if token.kind == PUNCT and token.value == ";":
            lex.advance()
            return
        if token.kind == BAD and len(str(token.value)) == 1 and not self.on_new_line(token):
            self.unexpected(expected, fields)
            lex.advance()
            return
        if token.kind == EOF:
            self.unexpected(expected, fields)
            return
        if self.on_new_line(token) or self.at_boundary(token):
            self.report(
                "SDL201",
                lex.prev_end,
                lex.prev_end,
                variant=expected,
                found=source_text(token, lex.src),
                hint="insert ';' at the end of the statement",
                **fields,
            )
            return
        self.fail(expected, fields)

    # -- recovery --------------------------------------------------------------------------

    def resync(
        self,
        base_depth: int,
        starts_statement: Callable[[Token], bool],
        mentioned: set[str] | None = None,
    ) -> None:
        """Skip the rest of an abandoned statement.

        Stops after a ``;`` at the statement's own parenthesis depth, or after a deeper ``;``
        that is followed by something that starts a statement (the statement left a parenthesis
        open); stops before a brace, a section title or the end. Names skipped are added to
        ``mentioned`` so that an action named only by a broken channel is not reported unused.
        """
        lex = self.lex
        while True:
            token = lex.token
            if self.at_boundary(token):
                break
            if token.kind == PUNCT and token.value == ";":
                inside = lex.depth > base_depth
                lex.advance()
                following = lex.token
                if not inside or starts_statement(following) or self.at_boundary(following):
                    break
                continue
            if mentioned is not None and token.kind == NAME:
                mentioned.add(str(token.value))
            lex.advance()
        lex.depth = base_depth

    def skip_item(self, list_depth: int, starts_item: Callable[[Token], bool]) -> None:
        """After an error inside a list item, skip to the ``,`` or ``)`` that ends it.

        An item ends at a ``,`` at the list's depth that is followed by the start of an item, or
        at the list's ``)``. Unbalanced items are common in broken text, so a deeper ``,``
        followed by an item start ends an item left unclosed, and a ``)`` at the list's depth
        followed by ``,`` and an item start is taken as an extra ``)`` of the broken item.
        Gives up (raises ``Syntax`` for the statement to resynchronise) at a ``;``, a brace, a
        section title or the end.
        """
        lex = self.lex
        while True:
            token = lex.token
            if self.at_boundary(token) or (token.kind == PUNCT and token.value == ";"):
                raise Syntax
            if token.kind == PUNCT and token.value == ",":
                if lex.depth >= list_depth and starts_item(lex.peek()):
                    lex.depth = list_depth
                    return
            elif token.kind == PUNCT and token.value == ")" and lex.depth == list_depth:
                following = lex.peek()
                if not (
                    following.kind == PUNCT and following.value == "," and starts_item(lex.peek(following))
                ):
                    return
            lex.advance()
            lex.depth = max(lex.depth, list_depth)

    def extra_brace(self, at: int) -> None:
        """Report the ``}`` at ``at`` that closes nothing (SDL202)."""
        self.report("SDL202", at, at + 1, variant="close", close="}", open="{")

    def extra_braces(self, offsets: list[int]) -> None:
        """Report the ``}`` at each of ``offsets`` (in order) that closes nothing; past the
        diagnostic limit the rest are counted at once."""
        for done, at in enumerate(offsets):
            if self.sink.full:
                self.sink.count("SDL202", times=len(offsets) - done)
                return
            self.extra_brace(at)

    def stray_run(self) -> None:
        """A run of empty statements and braces that close nothing, in one match (a fast path).

        Each ``}`` is SDL202 as when read one by one; past the diagnostic limit the rest are only
        counted, so a file of a million of them costs a few string searches.
        """
        lex = self.lex
        match = _STRAY_RUN.match(self.src, lex.token.start)
        assert match is not None
        src, end = self.src, match.end()
        brace = src.find("}", match.start(), end)
        while brace >= 0 and not self.sink.full:
            self.extra_brace(brace)
            brace = src.find("}", brace + 1, end)
        if brace >= 0:
            self.sink.count("SDL202", times=src.count("}", brace, end))
        lex.jump(end)

    def skip_block(self) -> None:
        """Skip a brace block and all inside it (counting only; the reason is reported)."""
        lex = self.lex
        opening = lex.token
        depth = 0
        while lex.kind != EOF:
            if lex.is_punct("{"):
                depth += 1
            elif lex.is_punct("}"):
                depth -= 1
                if depth == 0:
                    lex.advance()
                    break
            lex.advance()
        else:
            self.report("SDL202", opening.start, opening.end, open="{")
        lex.depth = 0

    # -- expressions -----------------------------------------------------------------------

    def number(self, what: str, fields: Fields = _NO_FIELDS) -> float | None:
        """An arithmetic expression over numbers and scalars (language reference §3), read for
        ``what`` (an ``EXPECTED`` variant's suffix: ``number_<what>``, its names in ``fields``).

        Returns None when the value is unknown: the reason has been reported, or noted for a
        scalar that is itself broken. Operator precedence is evaluated with explicit stacks
        (shunting-yard), so deeply parenthesised input costs no Python recursion.
        """
        lex = self.lex
        token = lex.token
        start = token.start
        values: list[float | None] = []
        ops: list[str] = []
        open_parens = 0
        failed: list[str] = []
        operand = token.kind == NUMBER
        if operand:
            # Most expressions are a number alone: nothing to stack when no operator follows.
            values.append(token.value if isinstance(token.value, float) else None)
            lex.advance()
            following = lex.token
            if following.kind != PUNCT or following.value not in _OPERATORS:
                return self._finish(values[0], failed, start)
        while True:
            if operand:
                operand = False  # read above, an operator after it
            else:
                token = lex.token
                kind = token.kind
                if kind == NUMBER:
                    values.append(token.value if isinstance(token.value, float) else None)
                elif kind == NAME:
                    values.append(self._scalar_value(token))
                elif kind == PUNCT and token.value in ("-", "+"):
                    ops.append("neg" if token.value == "-" else "pos")
                    lex.advance()
                    continue
                elif kind == PUNCT and token.value == "(":
                    self.open_paren("paren")
                    ops.append("(")
                    open_parens += 1
                    continue
                else:
                    self.fail(f"number_{what}", fields)
                lex.advance()
            # After an operand: binary operators and closing parentheses.
            while True:
                token = lex.token
                if token.kind == PUNCT and token.value in _OPERATORS:
                    op = str(token.value)
                    while ops and ops[-1] != "(" and _PRECEDENCE[ops[-1]] >= _PRECEDENCE[op]:
                        self._apply(ops.pop(), values, failed)
                    ops.append(op)
                    lex.advance()
                    break
                if token.kind == PUNCT and token.value == ")" and open_parens:
                    while ops[-1] != "(":
                        self._apply(ops.pop(), values, failed)
                    ops.pop()
                    open_parens -= 1
                    lex.advance()
                    continue
                if open_parens:
                    self.fail(f"close_expression_{what}", fields)
                while ops:
                    self._apply(ops.pop(), values, failed)
                return self._finish(values[0], failed, start)

    def components(self, what: str, names: str = "xyz", fields: Fields = _NO_FIELDS) -> list[float | None]:
        """``( e, e, ... )``: one number per letter of ``names`` (a tangent, coordinates), read
        for ``what`` (the suffix of ``EXPECTED``'s ``open_<what>``, its names in ``fields``)."""
        lex = self.lex
        self.open_paren(f"open_{what}", fields)
        values: list[float | None] = []
        for index, name in enumerate(names):
            each = {"component": name, **fields} if fields else {"component": name}
            if index:
                if not lex.is_punct(","):  # the variant is named only when it is reported
                    self.fail(f"before_{what}", each)
                lex.advance()
            values.append(self.number(what, each))
        if not lex.is_punct(")"):
            self.fail(f"close_{what}", fields)
        lex.advance()
        return values

    def _finish(self, value: float | None, failed: list[str], start: int) -> float | None:
        end = self.lex.prev_end
        if "division" in failed:
            self.report("SDL341", start, end, expression=shortened(self.lex.src[start:end]))
            return None
        if value is not None and not math.isfinite(value):
            self.report("SDL341", start, end, variant="finite", expression=shortened(self.lex.src[start:end]))
            return None
        return value

    def _apply(self, op: str, values: list[float | None], failed: list[str]) -> None:
        right = values.pop()
        if op in ("neg", "pos"):
            values.append(None if right is None else (-right if op == "neg" else right))
            return
        left = values.pop()
        if left is None or right is None:
            values.append(None)
        elif op == "+":
            values.append(left + right)
        elif op == "-":
            values.append(left - right)
        elif op == "*":
            values.append(left * right)
        elif right == 0.0:
            failed.append("division")
            values.append(None)
        else:
            values.append(left / right)

    def _scalar_value(self, token: Token) -> float | None:
        name = str(token.value)
        declaration = self.doc.find(name)
        if declaration is None:
            # Kept once, here; marked used at the end only if it is declared later after all.
            self.undefined.append(name)
            self.undefined_at.extend((token.start, token.end))
            self.sink.note(["SDL302"])
            return None
        self.doc.mentioned.add(name)
        if isinstance(declaration, Scalar):
            if declaration.value is None:
                self.sink.note(declaration.errors)
            return declaration.value
        self.report("SDL341", token.start, token.end, variant="kind", name=name, kind=declaration.kind)
        return None
