"""How file text and paths are quoted in messages and outputs: invisible characters as escapes.

A message quotes what a file says (a string, an ``#include`` target, a number as written) and an
output names the file by its path. Either may hold characters that break the output or hide
text: a NUL, a tab, a U+0085 NEXT LINE or U+2028 LINE SEPARATOR (a line break to many readers),
a bidirectional override, a no-break space, a lone surrogate (which no UTF-8 document can hold).
Every character that is not printable is therefore written as Python writes it in a string
literal: ``\\x00`` below U+0080, ``\\u0085`` up to U+FFFF, ``\\U000e0001`` above. Printable
text, the space and the backslash stay as written, so Windows paths and accented names read as
they are. This is the one escaping every message and every text output uses.
"""

from __future__ import annotations

__all__ = ["escape_excerpt", "escape_text"]


def escape_text(text: str) -> str:
    """``text`` with every character that is not printable written as an escape."""
    if text.isprintable():
        return text
    return "".join(char if char.isprintable() else _escape(char) for char in text)


def escape_excerpt(text: str) -> str:
    """Lines of a file shown as they are (SARIF snippets): like ``escape_text``, but the tab and
    the line breaks the reader counts (LF, CR) stay as written."""
    if text.translate(_LAYOUT_AS_SPACE).isprintable():
        return text
    return "".join(char if char.isprintable() or char in _LAYOUT else _escape(char) for char in text)


_LAYOUT = frozenset("\t\n\r")
_LAYOUT_AS_SPACE = str.maketrans(dict.fromkeys("\t\n\r", " "))


def _escape(char: str) -> str:
    code = ord(char)
    if code < 0x80:
        return f"\\x{code:02x}"
    if code <= 0xFFFF:
        return f"\\u{code:04x}"
    return f"\\U{code:08x}"
