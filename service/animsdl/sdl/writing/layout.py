"""``fmt``: the canonical layout of a valid file, made from its tokens (docs/semantics.md,
"The canonical layout").

Only white space moves: every token is written exactly as it was (numbers, keywords such as
``pc``, strings), every comment keeps its text and its place relative to the tokens around it,
skipped declarations, rendering sections and preprocessor lines are copied verbatim. So the
formatted file reads back to the same document model, and formatting it again changes nothing:
where a comment goes depends only on whether a line break was before and after it, and the
layout keeps both (a comment that ends a line still ends one, a comment alone on its line stays
alone).

The layout needs one thing the tokens do not say: which statements are skipped declarations
(kept as text), taken from the document read from the same text.
"""

from __future__ import annotations

import re
from typing import Final

from ..model import Document
from ..offsets import span_end, span_start
from ..syntax.lexer import DIRECTIVE, EOF, NAME, PUNCT, scan
from ..syntax.reader import SECTION_TITLES

__all__ = ["INDENT", "layout"]

#: One level of indentation.
INDENT: Final = "    "
#: Statements whose ``cvs = ( ... )`` list is written one item per line.
_LISTED: Final = frozenset({"curve", "parameter_curve", "pc"})
#: Keywords of a literal vertex or CV: written against their ``(``.
_ITEM_KEYWORDS: Final = frozenset({"cv", "parameter_vertex", "pv"})
_RENDERING: Final = frozenset({"ENVIRONMENT", "MODEL"})
_COMMENT = re.compile(r"//[^\r\n]*|/\*.*?\*/", re.DOTALL)
_LINE_BREAK = re.compile(r"\r\n|\r|\n")
_WS = r"[ \t\n\r\f\v]*+"
_NUM = rf"([-+]?){_WS}((?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?)"
_WORD = r"([A-Za-z_][A-Za-z0-9_#.]*)"
_PAIR = rf"\({_WS}{_NUM}{_WS},{_WS}{_NUM}{_WS}\)"
#: A vertex or CV written plainly (signed numbers and words, no comment): its canonical text is
#: made from the groups at once, as the token-by-token layout would write it (the fast path of
#: bulk lists).
_PLAIN_ITEM = re.compile(
    rf"(?:(parameter_vertex|pv){_WS}\({_WS}{_NUM}{_WS},{_WS}{_NUM}{_WS},{_WS}{_WORD}{_WS},{_WS}{_PAIR}"
    rf"{_WS},{_WS}{_WORD}{_WS},{_WS}{_PAIR}{_WS}\)"
    rf"|(cv){_WS}\({_WS}\({_WS}{_NUM}{_WS},{_WS}{_NUM}{_WS},{_WS}{_NUM}{_WS}\){_WS},{_WS}{_NUM}{_WS}\))"
)
_PLAIN_SEPARATOR = re.compile(rf"{_WS},{_WS}")
#: Tokens after which ``+`` and ``-`` are signs.
_BEFORE_SIGN: Final = frozenset("(,=[+-*/")


def _breaks(text: str) -> int:
    """Line breaks in white space (``\\r\\n`` counts once)."""
    return text.count("\n") + text.count("\r") - text.count("\r\n")


def _item_text(match: re.Match[str]) -> str:
    """A plain item's canonical text, from ``_PLAIN_ITEM``'s groups."""
    g = match.groups()
    if g[0] is not None:
        return (
            f"{g[0]}({g[1]}{g[2]}, {g[3]}{g[4]}, {g[5]}, ({g[6]}{g[7]}, {g[8]}{g[9]}), "
            f"{g[10]}, ({g[11]}{g[12]}, {g[13]}{g[14]}))"
        )
    return f"cv(({g[16]}{g[17]}, {g[18]}{g[19]}, {g[20]}{g[21]}), {g[22]}{g[23]})"


def line_break(text: str) -> str:
    """The file's own line break (its first one; ``\\n`` for a file of one line)."""
    found = _LINE_BREAK.search(text)
    return found.group() if found is not None else "\n"


def layout(text: str, document: Document, newline: str | None = None) -> str:
    """``text`` in the canonical layout. ``document`` is what ``text`` reads to, and must be
    valid (the layout of a file with errors is not defined). ``newline``: the line break to
    write; by default the file's own."""
    return _Layout(text, document, newline or line_break(text)).run()


class _Layout:
    """One pass over the tokens; the state says where the next token goes.

    ``want`` is the indentation of the line the next token starts (None: it continues the
    current line, after a space when ``_space`` says so). ``glued``: a comment written first on
    the line wants the next token beside it, so the token stays there even where a new line
    was due.
    """

    def __init__(self, src: str, document: Document, newline: str) -> None:
        self.src = src
        self.newline = newline
        self.skipped = {span_start(s.span): span_end(s.span) for s in document.skipped}
        self.out: list[str] = []
        self.want: int | None = 0
        self.glued = False
        self.blank = False
        self.force_space = False
        #: Between statements (blank lines are kept there), and not right after a ``{``.
        self.boundary = True
        self.fresh = True
        self.empty_block = False
        self.depth = 0
        self.statement: str | None = None
        self.paren = 0
        self.list_paren = 0
        self.prev = ""
        self.prev_kind = ""
        self.prev2 = ""
        self.prev2_kind = ""
        self.prev_sign = False

    # -- output ----------------------------------------------------------------------------

    def _new_line(self, indent: int) -> None:
        if self.out:
            self.out.append(self.newline + self.newline if self.blank else self.newline)
        self.out.append(INDENT * indent)
        self.blank = False

    def _put(self, text: str, space: bool) -> None:
        if self.want is not None:
            self._new_line(self.want)
            self.want = None
        elif space or self.force_space:
            self.out.append(" ")
        self.out.append(text)
        self.glued = self.force_space = self.empty_block = self.fresh = False

    def _line(self, indent: int, blank: bool = False) -> None:
        """The next token starts a line at ``indent`` (unless a comment holds it on its own)."""
        if self.glued:
            self.force_space = True
            return
        self.want = indent
        if blank and self.boundary and not self.fresh:
            self.blank = True

    def _continuation(self) -> int:
        if self.statement is None:
            return self.depth
        return self.depth + (2 if self.list_paren else 1)

    # -- comments --------------------------------------------------------------------------

    def _gap(self, start: int, end: int, first: bool) -> bool:
        """Write the comments between two tokens; whether a blank line is right before the next
        token. ``first``: nothing came before (the file's start counts as a line break)."""
        src = self.src
        if "/" not in src[start:end]:
            return _breaks(src[start:end]) >= 2
        spans = [m.span() for m in _COMMENT.finditer(src, start, end)]
        last = start
        for index, (begin, finish) in enumerate(spans):
            before = _breaks(src[last:begin])
            after_end = spans[index + 1][0] if index + 1 < len(spans) else end
            after = _breaks(src[finish:after_end]) > 0 or src.startswith("//", begin) or after_end == len(src)
            self._comment(src[begin:finish], before > 0 or (first and index == 0), after, before >= 2)
            last = finish
        return _breaks(src[last:end]) >= 2

    def _comment(self, text: str, alone_before: bool, alone_after: bool, blank: bool) -> None:
        if alone_before and alone_after:
            indent = self.want if self.want is not None else self._continuation()
            if blank and self.boundary and not self.fresh and self.want is not None:
                self.blank = True
            self._new_line(indent)
            self.out.append(text)
            self.want = indent
            self.glued = self.force_space = self.empty_block = self.fresh = False
        elif alone_before:
            if self.want is not None and blank and self.boundary and not self.fresh:
                self.blank = True
            self._put(text, True)
            self.glued = self.force_space = True
        else:
            # After a token on its line: stays there, and ends the line when it did.
            self.out.append(" " + text)
            self.glued = self.empty_block = self.fresh = False
            if alone_after and self.want is None:
                self.want = self._continuation()
            elif self.want is None:
                self.force_space = True

    # -- tokens ----------------------------------------------------------------------------

    def run(self) -> str:
        src = self.src
        bom = src.startswith("\ufeff")
        pos = 1 if bom else 0
        first = True
        while True:
            token = scan(src, pos)
            blank = self._gap(pos, token.start, first) if token.start > pos else False
            first = False
            if token.kind == EOF:
                break
            pos = self._token(token.kind, token.start, token.end, blank)
        body = "".join(self.out)
        return ("\ufeff" if bom else "") + (body + self.newline if body else "")

    def _token(self, kind: str, start: int, end: int, blank: bool) -> int:
        src = self.src
        text = src[start:end]
        if kind == DIRECTIVE:
            self.glued = False
            self.want = 0
            if blank and self.boundary and not self.fresh:
                self.blank = True
            self._put(text, False)
            self.want = self._continuation()
            return end
        if (
            self.list_paren
            and self.paren == self.list_paren
            and self.want is not None
            and text in _ITEM_KEYWORDS
        ):
            plain = self._plain_items(start)
            if plain:
                return plain
        if self.statement is not None:
            ends = (kind == PUNCT and text in "{}") or (kind == NAME and text in SECTION_TITLES)
            if self.paren or not ends:
                self._in_statement(kind, text, end)
                return end
            self.statement = None  # a statement ended without its ';' (not in a valid file)
        if kind == NAME and text in SECTION_TITLES and self.depth == 0:
            self._line(0, blank)
            if text in _RENDERING:
                end = self._rendering_section(end)
                text = src[start:end]
            self._put(text, False)
            self.want = 0
            self.boundary = True
            return end
        if kind == PUNCT and text == "{":
            self._line(self.depth, blank)
            self._put("{", False)
            self.depth += 1
            self.want = self.depth
            self.fresh = self.empty_block = True
            return end
        if kind == PUNCT and text == "}":
            if self.empty_block:
                self.want = None
                self._put("}", True)
            else:
                self._line(self.depth - 1)
                self._put("}", False)
            self.depth = max(self.depth - 1, 0)
            self.want = self.depth
            return end
        self._line(self.depth, blank)
        skipped = self.skipped.get(start)
        if skipped is not None:
            self._put(src[start:skipped], False)
            self._begin("")
            return skipped
        if kind == PUNCT and text == ";":
            self._put(";", False)
            self.want = self.depth
            return end
        self._begin(text)
        self._in_statement(kind, text, end)
        return end

    def _begin(self, keyword: str) -> None:
        self.statement = keyword
        self.paren = self.list_paren = 0
        self.prev = self.prev_kind = self.prev2 = self.prev2_kind = ""
        self.prev_sign = False
        self.boundary = False

    def _plain_items(self, start: int) -> int:
        """The run of plainly written items from ``start`` on, each on its line; where the run
        ends (0 when the item at ``start`` is not plain). The comma after the run, if any, is
        the token layout's."""
        src = self.src
        match = _PLAIN_ITEM.match(src, start)
        if match is None:
            return 0
        texts: list[str] = []
        while True:
            texts.append(_item_text(match))
            end = match.end()
            comma = _PLAIN_SEPARATOR.match(src, end)
            following = _PLAIN_ITEM.match(src, comma.end()) if comma is not None else None
            if following is None:
                break
            match = following
        self._put(("," + self.newline + INDENT * (self.depth + 1)).join(texts), False)
        self.prev2, self.prev2_kind = ")", PUNCT
        self.prev, self.prev_kind, self.prev_sign = ")", PUNCT, False
        return end

    def _rendering_section(self, pos: int) -> int:
        """Where an ENVIRONMENT or MODEL section's text ends: its last token before the next
        section title outside braces (the section is copied as it is)."""
        src = self.src
        depth = 0
        last = pos
        while True:
            token = scan(src, pos)
            if token.kind == EOF or (token.kind == NAME and token.value in SECTION_TITLES and depth == 0):
                return last
            if token.kind == PUNCT:
                depth += 1 if token.value == "{" else -1 if token.value == "}" else 0
            last = pos = token.end

    def _in_statement(self, kind: str, text: str, end: int) -> None:
        prev, prev_kind = self.prev, self.prev_kind
        sign = False
        if kind == PUNCT:
            if text == ";" and not self.paren:
                self._put(";", False)
                self.statement = None
                self.want = self.depth
                self.boundary = True
                return
            if text == "(" or text == "[":
                self._put(text, self._space(kind, text))
                self.paren += 1
                if (
                    text == "("
                    and self.paren == 2
                    and not self.list_paren
                    and prev == "="
                    and self.prev2 == "cvs"
                    and self.statement in _LISTED
                ):
                    following = scan(self.src, end)
                    if not (following.kind == PUNCT and following.value == ")"):
                        self.list_paren = 2
                        self.want = self.depth + 1
            elif text == ")" or text == "]":
                if self.list_paren and self.paren == self.list_paren:
                    self.list_paren = 0
                    self._line(self.depth)
                self._put(text, False)
                self.paren -= 1
            elif text == "," and self.list_paren and self.paren == self.list_paren:
                self._put(",", False)
                self.want = self.depth + 1
            else:
                sign = text in "+-" and (prev_kind == "" or (prev_kind == PUNCT and prev in _BEFORE_SIGN))
                self._put(text, self._space(kind, text))
        else:
            self._put(text, self._space(kind, text))
        self.prev2, self.prev2_kind = prev, prev_kind
        self.prev, self.prev_kind, self.prev_sign = text, kind, sign

    def _space(self, kind: str, text: str) -> bool:
        """Whether a space goes between the previous token and this one on a line."""
        if kind == PUNCT and text in ",;)]":
            return False
        prev = self.prev
        if not self.prev_kind or self.prev_sign:
            return False
        if self.prev_kind == PUNCT and prev in "([":
            return False
        return not (
            text == "(" and self.prev_kind == NAME and prev in _ITEM_KEYWORDS and self.prev2_kind != NAME
        )
