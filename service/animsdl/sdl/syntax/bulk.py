"""The compiled fast path of bulk lists: a run of plain items matched and its numbers converted
in one pass over the text's bytes, with the regular expressions of ``buffers`` as the reference.

The regular expressions locate a run, then its text is split and converted by numpy: three passes
over the bytes and a Python string per number, which bound the read of a large file at about
15 MB/s. This loop, compiled by numba, walks the same grammar (``buffers.VERTEX_ITEM``,
``CV_ITEM``, ``KNOT_ITEM`` and ``run_pattern``: the same items, the same end of a run, the tests
compare both on any text) and converts each number as it passes it. ``Scanner.curves`` reads
whole parameter curves written plainly one after another (``declarations._CURVE_HEAD``, a run of
vertices, ``_CURVE_END``) in one call, so a file of thousands of short curves costs a Python
object per curve, not three matches and a call.

Conversion is exactly Python's ``float`` (correctly rounded): a number whose (at most 17
significant) digits make an integer ``m <= 2**53`` and whose power of ten ``e`` is within
``[-22, 22]`` is ``m * 10**e`` or
``m / 10**-e``, one operation on two exact doubles and so correctly rounded by IEEE arithmetic;
any other number (more digits, larger exponents, denormals) is handed back by its offsets, and
the caller converts it with ``float``. The grammar only admits numbers that are finite (see
``buffers``), so nothing here can overflow; an overflowing number is read and reported (SDL104)
by the precise parser, as without this loop.

Positions are characters of the text: a character outside ASCII becomes one ``?`` byte
(``encode("ascii", "replace")``), which no item contains, so the bytes line up with the text.

When: used only after ``warm_up()`` (the server at start, the command line on large inputs,
``ANIMSDL_KERNELS=numpy`` says no), as the curve loops of ``evaluate.kernels``; otherwise the
regular expressions and numpy do it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..compiling import Compile, compiler, rebound
from ..model import TANGENT_WORDS, Extrapolation

__all__ = [
    "CHUNK",
    "CURVE_COLUMNS",
    "CV",
    "KNOT",
    "VERTEX",
    "Scanner",
    "active",
    "compiled",
    "most",
    "text_bytes",
    "warm_up",
]

#: The most items of one run (``buffers.run_pattern``'s bound too).
CHUNK = 4096
#: The kinds of item the loop reads (``Layout.kind`` of ``buffers``).
VERTEX, CV, KNOT = 0, 1, 2
#: A plainly written parameter curve in ``Scanner.curves``'s table: where it starts, its name's
#: start and end, its PRE_ and POST_ kinds (``Extrapolation``), where its ``cvs`` list opens, its
#: run of vertices' start, end and count, where its list and itself close (after the ``)``),
#: where it ends (after the ``;``).
CURVE_COLUMNS = 12

#: Program steps: a literal byte is itself (>= 0); these are the other tokens.
_NUMBER, _TANGENT, _VERTEX_WORD, _CV_WORD = -1, -2, -3, -4

# One item, token by token, as ``buffers`` writes its pattern (white space between tokens).
# fmt: off
_VERTEX_PROGRAM = [
    _VERTEX_WORD, ord("("), _NUMBER, ord(","), _NUMBER, ord(","), _TANGENT, ord(","),
    ord("("), _NUMBER, ord(","), _NUMBER, ord(")"), ord(","), _TANGENT, ord(","),
    ord("("), _NUMBER, ord(","), _NUMBER, ord(")"), ord(")"),
]
_CV_PROGRAM = [_CV_WORD, ord("("), ord("("), _NUMBER, ord(","), _NUMBER, ord(","), _NUMBER, ord(")"),
               ord(","), _NUMBER, ord(")")]
# fmt: on
_KNOT_PROGRAM = [_NUMBER]


def _programs() -> np.ndarray:
    table = np.full((3, 24), 0, dtype=np.int64)
    for kind, program in enumerate((_VERTEX_PROGRAM, _CV_PROGRAM, _KNOT_PROGRAM)):
        table[kind, 0] = len(program)
        table[kind, 1 : 1 + len(program)] = program
    return table


_PROGRAMS = _programs()
#: Numbers per item, by kind.
WIDTHS = (6, 4, 1)


def _table(words: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Words as rows of letters (zero-padded) and their lengths, for ``_one_of``."""
    letters = np.zeros((len(words), max(len(word) for word in words)), dtype=np.uint8)
    for row, word in enumerate(words):
        letters[row, : len(word)] = np.frombuffer(word.encode(), dtype=np.uint8)
    return letters, np.array([len(word) for word in words], dtype=np.int64)


def _bytes(word: str) -> np.ndarray:
    return np.frombuffer(word.encode(), dtype=np.uint8).copy()


_TANGENT_NAMES = sorted(TANGENT_WORDS)
_TANGENT_LETTERS, _TANGENT_LENGTHS = _table(_TANGENT_NAMES)
_TANGENT_CODES = np.array([int(TANGENT_WORDS[word]) for word in _TANGENT_NAMES], dtype=np.int8)
#: Extrapolation kinds in ``Extrapolation``'s order: the table ``curves`` fills gives their value.
_EXTRAPOLATION_LETTERS, _EXTRAPOLATION_LENGTHS = _table([kind.name for kind in Extrapolation])
_PARAMETER_CURVE, _PC, _IN, _OUT, _CVS = (_bytes(w) for w in ("parameter_curve", "pc", "in", "out", "cvs"))
_PRE, _POST = _bytes("PRE_"), _bytes("POST_")
_VERTEX_LONG = _bytes("parameter_vertex")


def _shortest(program: list[int]) -> int:
    """The fewest characters an item of ``program`` is written in: a number is at least one
    digit, a tangent type its shortest word, an item's keyword two letters (``pv``, ``cv``)."""
    sizes = {_NUMBER: 1, _TANGENT: int(_TANGENT_LENGTHS.min()), _VERTEX_WORD: 2, _CV_WORD: 2}
    return sum(sizes.get(step, 1) for step in program)


#: Characters an item takes at least, with the ``,`` before the next one, by kind: ``k`` items of
#: a run take at least ``k * step - 1``, so a text leaves room for few items where it ends.
_STEPS = tuple(_shortest(program) + 1 for program in (_VERTEX_PROGRAM, _CV_PROGRAM, _KNOT_PROGRAM))
_VERTEX_STEP = _STEPS[VERTEX]


def most(kind: int, length: int) -> int:
    """The most items of ``kind`` one run in ``length`` characters can hold (``CHUNK`` at most):
    what the rows the loop fills must have room for. A small file's rows stay small, not the
    ``CHUNK`` rows a large file's runs need (their allocation cost more than reading it)."""
    return min(CHUNK, (length + 1) // _STEPS[kind])


#: 10**0 to 10**22: every one an exact double.
_POWERS = np.array([10.0**k for k in range(23)])
#: The largest mantissa converted here: every integer up to it is an exact double.
_EXACT = 2**53


def text_bytes(text: str) -> np.ndarray:
    """The text as one byte per character (what is not ASCII as ``?``), for ``Scanner.scan``."""
    return np.frombuffer(text.encode("ascii", "replace"), dtype=np.uint8)


def _blank(c: int) -> bool:
    return c == 32 or 9 <= c <= 13


def _skip(buf: Any, p: int) -> int:
    n = len(buf)
    while p < n and _blank(buf[p]):
        p += 1
    return p


def _digits(buf: Any, p: int, most: int) -> int:
    """How many digits start at ``p``, at most ``most``."""
    n = len(buf)
    k = 0
    while k < most and p + k < n and 48 <= buf[p + k] <= 57:
        k += 1
    return k


def _followed(buf: Any, p: int, first: int, second: int) -> bool:
    q = _skip(buf, p)
    return q < len(buf) and (buf[q] == first or buf[q] == second)


def _number(buf: Any, p: int, first: int, second: int) -> tuple[int, float, bool]:
    """``(end, value, exact)`` of the number at ``p`` as ``buffers._NUM`` reads it followed by
    blanks and ``first`` or ``second``; end -1 when it is not. ``exact``: the value is one
    operation on exact doubles, else ``float`` must convert the text (the value is then 0).

    Of the pattern's two alternatives at most one can be so followed (the second's third
    exponent digit stops the first), so trying them in order is what the regular expression's
    backtracking does."""
    n = len(buf)
    negative = p < n and buf[p] == 45  # -
    if negative:
        p += 1
    # The first alternative: up to 200 digits, a fraction, an exponent of up to 2 digits (or 3
    # when negative). Digits are gathered as they pass: ``mantissa * 10**scale``.
    mantissa = 0
    significant = 0
    scale = 0
    q = p
    whole = 0
    while whole < 200 and q < n and 48 <= buf[q] <= 57:
        digit = buf[q] - 48
        if significant > 0 or digit != 0:
            significant += 1
            if significant <= 17:
                mantissa = mantissa * 10 + digit
        q += 1
        whole += 1
    ok = whole > 0 or (q + 1 < n and buf[q] == 46 and 48 <= buf[q + 1] <= 57)
    if ok and q < n and buf[q] == 46:  # .
        q += 1
        while q < n and 48 <= buf[q] <= 57:
            digit = buf[q] - 48
            if significant > 0 or digit != 0:
                significant += 1
                if significant <= 17:
                    mantissa = mantissa * 10 + digit
            scale -= 1
            q += 1
    if ok:
        if q < n and (buf[q] == 101 or buf[q] == 69):  # e E
            r = q + 1
            sign = 1
            if r < n and buf[r] == 45:
                sign = -1
                r += 1
                k = _digits(buf, r, 3)
            else:
                if r < n and buf[r] == 43:  # +
                    r += 1
                k = _digits(buf, r, 2)
            if k > 0:
                exponent = 0
                for at in range(r, r + k):
                    exponent = exponent * 10 + (buf[at] - 48)
                scale += sign * exponent
                q = r + k
        if _followed(buf, q, first, second):
            if significant == 0:
                return q, (-0.0 if negative else 0.0), True
            if significant > 17 or mantissa > _EXACT or scale > 22 or scale < -22:
                return q, 0.0, False
            value = float(mantissa)
            value = value * _POWERS[scale] if scale >= 0 else value / _POWERS[-scale]
            return q, (-value if negative else value), True
    # The second: one digit, a fraction, an exponent of 100 to 307 (never exact here).
    q = p
    if not (q < n and 48 <= buf[q] <= 57):
        return -1, 0.0, False
    q += 1
    if q < n and buf[q] == 46:
        q += 1
        q += _digits(buf, q, n)
    if not (q < n and (buf[q] == 101 or buf[q] == 69)):
        return -1, 0.0, False
    q += 1
    if q < n and buf[q] == 43:
        q += 1
    if q + 3 > n or _digits(buf, q, 3) != 3:
        return -1, 0.0, False
    high, middle, low = buf[q] - 48, buf[q + 1] - 48, buf[q + 2] - 48
    if not (high == 1 or high == 2 or (high == 3 and middle == 0 and low <= 7)):
        return -1, 0.0, False
    q += 3
    return (q if _followed(buf, q, first, second) else -1), 0.0, False


def _literal(buf: Any, p: int, word: Any) -> int:
    """End of ``word`` written at ``p``, or -1."""
    if p + len(word) > len(buf):
        return -1
    for k in range(len(word)):
        if buf[p + k] != word[k]:
            return -1
    return p + len(word)


def _one_of(buf: Any, p: int, letters: Any, lengths: Any) -> tuple[int, int]:
    """``(end, row)`` of the table's word written at ``p``, or ``(-1, 0)``. No word of these
    tables is the start of another, so the one that matches is the pattern's."""
    for row in range(len(lengths)):
        end = _literal(buf, p, letters[row, : lengths[row]])
        if end >= 0:
            return end, row
    return -1, 0


def _word(buf: Any, p: int, step: int) -> int:
    """End of the item's keyword at ``p`` (``parameter_vertex``, ``pv`` or ``cv``), or -1."""
    n = len(buf)
    if step == -3:
        end = _literal(buf, p, _VERTEX_LONG)
        if end >= 0:
            return end
        return p + 2 if p + 2 <= n and buf[p] == 112 and buf[p + 1] == 118 else -1
    return p + 2 if p + 2 <= n and buf[p] == 99 and buf[p + 1] == 118 else -1


def _item(
    buf: Any,
    p: int,
    kind: int,
    numbers: Any,
    row: int,
    words: Any,
    fallback: Any,
    handed: int,
) -> tuple[int, int]:
    """Read one item at ``p`` into row ``row``: ``(end, hand-backs)``, end -1 when none."""
    steps = _PROGRAMS[kind, 0]
    width = 6 if kind == 0 else (4 if kind == 1 else 1)
    column = 0
    word = 0
    for index in range(steps):
        step = _PROGRAMS[kind, 1 + index]
        if index > 0:
            p = _skip(buf, p)
        if step >= 0:
            if p >= len(buf) or buf[p] != step:
                return -1, handed
            p += 1
        elif step == -1:
            if index + 1 < steps:
                first = second = _PROGRAMS[kind, 2 + index]
            else:
                first, second = 44, 41  # a knot: a , or )
            end, value, exact = _number(buf, p, first, second)
            if end < 0:
                return -1, handed
            at = row * width + column
            numbers[at] = value
            if not exact:
                fallback[handed, 0] = at
                fallback[handed, 1] = p
                fallback[handed, 2] = end
                handed += 1
            column += 1
            p = end
        elif step == -2:
            end, which = _one_of(buf, p, _TANGENT_LETTERS, _TANGENT_LENGTHS)
            if end < 0:
                return -1, handed
            words[row * 2 + word] = _TANGENT_CODES[which]
            word += 1
            p = end
        else:
            p = _word(buf, p, step)
            if p < 0:
                return -1, handed
    return p, handed


def _run(
    buf: Any, pos: int, kind: int, limit: int, numbers: Any, words: Any, fallback: Any, row: int, handed: int
) -> tuple[int, int, int]:
    """``run_pattern``'s match at ``pos``: ``(end, items, hand-backs)``, rows from ``row`` on
    and hand-backs from ``handed`` on (``(pos, 0, handed)`` when no item starts there). At most
    ``limit`` items: with ``limit`` 0 (no item fits in what is left of the text: the rows are
    sized by it) nothing is read, since an item writes its numbers as it goes and the loop does
    not check its bounds (a truncated list at the end of a file wrote past the rows)."""
    if limit <= 0:
        return pos, 0, handed
    end, handed = _item(buf, pos, kind, numbers, row, words, fallback, handed)
    if end < 0:
        return pos, 0, handed
    count = 1
    while count < limit:
        p = _skip(buf, end)
        if p >= len(buf) or buf[p] != 44:
            break
        after, more = _item(buf, _skip(buf, p + 1), kind, numbers, row + count, words, fallback, handed)
        if after < 0:
            break
        end, handed = after, more
        count += 1
    return end, count, handed


def _name_start(c: int) -> bool:
    return 65 <= c <= 90 or 97 <= c <= 122 or c == 95


def _name_part(c: int) -> bool:
    return _name_start(c) or 48 <= c <= 57 or c == 35 or c == 46


def _expect(buf: Any, p: int, char: int) -> int:
    """After blanks, the end of ``char`` at ``p``, or -1."""
    p = _skip(buf, p)
    return p + 1 if p < len(buf) and buf[p] == char else -1


def _extrapolation(buf: Any, p: int, prefix: Any) -> tuple[int, int]:
    """``PRE_KIND`` or ``POST_KIND`` at ``p`` not followed by a name's character:
    ``(end, kind)``, or ``(-1, 0)``."""
    p = _literal(buf, p, prefix)
    if p < 0:
        return -1, 0
    end, kind = _one_of(buf, p, _EXTRAPOLATION_LETTERS, _EXTRAPOLATION_LENGTHS)
    if end < 0 or (end < len(buf) and _name_part(buf[end])):
        return -1, 0
    return end, kind


def _curve(buf: Any, p: int, numbers: Any, words: Any, fallback: Any, row: int, handed: int, out: Any) -> int:
    """One parameter curve written plainly at ``p`` (``declarations._CURVE_HEAD``, a run of
    plain vertices, ``_CURVE_END``) into ``out``: its hand-backs so far, or -1 when there is none.
    A section title as its name is read as any name, as the precise parser reads it (the regular
    expressions leave such a curve to it)."""
    n = len(buf)
    q = _literal(buf, p, _PARAMETER_CURVE)
    if q < 0:
        q = _literal(buf, p, _PC)
    if q < 0 or q >= n or not _blank(buf[q]):
        return -1
    q = _skip(buf, q)
    if q >= n or not _name_start(buf[q]):
        return -1
    name = q
    while q < n and _name_part(buf[q]):
        q += 1
    out[1] = name
    out[2] = q
    q = _expect(buf, q, 40)  # (
    if q < 0:
        return -1
    q = _literal(buf, _skip(buf, q), _IN)
    if q < 0:
        return -1
    q = _expect(buf, q, 61)  # =
    if q < 0:
        return -1
    q, kind = _extrapolation(buf, _skip(buf, q), _PRE)
    out[3] = kind
    if q < 0:
        return -1
    q = _expect(buf, q, 44)
    if q < 0:
        return -1
    q = _literal(buf, _skip(buf, q), _OUT)
    if q < 0:
        return -1
    q = _expect(buf, q, 61)
    if q < 0:
        return -1
    q, kind = _extrapolation(buf, _skip(buf, q), _POST)
    out[4] = kind
    if q < 0:
        return -1
    q = _expect(buf, q, 44)
    if q < 0:
        return -1
    q = _literal(buf, _skip(buf, q), _CVS)
    if q < 0:
        return -1
    q = _expect(buf, q, 61)
    if q < 0:
        return -1
    q = _expect(buf, q, 40)
    if q < 0:
        return -1
    out[5] = q - 1
    start = _skip(buf, q)
    end, items, handed = _run(buf, start, 0, CHUNK, numbers, words, fallback, row, handed)
    if items == 0:
        return -1
    out[6] = start
    out[7] = end
    out[8] = items
    for column in (9, 10):
        end = _expect(buf, end, 41)  # )
        if end < 0:
            return -1
        out[column] = end
    end = _expect(buf, end, 59)  # ;
    if end < 0:
        return -1
    out[0] = p
    out[11] = end
    return handed


def _curves(
    buf: Any, pos: int, numbers: Any, words: Any, fallback: Any, row: int, out: Any
) -> tuple[int, int]:
    """Parameter curves written plainly one after another from ``pos``, only blanks between
    them: ``(curves, hand-backs)``, one row of ``out`` each, vertices in rows from ``row`` on.
    Stops before a curve that might not fit in ``numbers`` or ``fallback``: the vertices the rest
    of the text can hold (``most``) must fit, which they do all along once they did at ``pos``
    (a curve's vertices take at least as many characters as they shrink that room by)."""
    count = 0
    handed = 0
    p = pos
    while count < len(out):
        room = min(CHUNK, (len(buf) - p + 1) // _VERTEX_STEP)
        if (row + room) * 6 > len(numbers) or handed + 6 * room > len(fallback):
            break
        more = _curve(buf, p, numbers, words, fallback, row, handed, out[count])
        if more < 0:
            break
        handed = more
        row += out[count, 8]
        p = _skip(buf, out[count, 11])
        count += 1
    return count, handed


class Scanner:
    """The compiled loop (``_run`` and its helpers, compiled by numba)."""

    __slots__ = ("curves", "run")

    def __init__(self, compile: Compile) -> None:
        helpers: dict[str, Any] = {}
        for function in (
            *(_blank, _digits, _literal, _name_start, _name_part, _skip, _followed, _number, _one_of),
            *(_word, _item, _run, _expect, _extrapolation, _curve),
        ):
            helpers[function.__name__] = compile(rebound(function, **helpers))
        self.run: Callable[..., tuple[int, int, int]] = helpers["_run"]
        self.curves: Callable[..., tuple[int, int]] = compile(rebound(_curves, **helpers))


_ACTIVE: Scanner | None = None
_COMPILED: list[Scanner] = []


def active() -> Scanner | None:
    """The compiled loop once ``warm_up`` has made it, else None (the regular expressions)."""
    return _ACTIVE


def warm_up() -> bool:
    """Put the compiled loop in use; True when it now is, False without numba."""
    global _ACTIVE
    _ACTIVE = compiled()
    return _ACTIVE is not None


def compiled() -> Scanner | None:
    """The loop compiled (or loaded from numba's cache) and run once of each kind, made on the
    first call; None without numba. Does not put it in use (``warm_up`` does)."""
    if not _COMPILED:
        compile = compiler()
        if compile is None:
            return None
        scanner = Scanner(compile)
        numbers, words, fallback = np.empty(8), np.empty(4, np.int8), np.empty((8, 3), np.int64)
        for kind, text in enumerate(("pv(1,2,TAN_FLAT,(1,0),TAN_FLAT,(1,0))", "cv((1,2,3),1)", "1,2")):
            scanner.run(text_bytes(text), 0, kind, 2, numbers, words, fallback, 0, 0)
        curve = "pc c (in = PRE_LINEAR, out = POST_CYCLE, cvs = (pv(1,2,TAN_FLAT,(1,0),TAN_FLAT,(1,0))));"
        scanner.curves(
            text_bytes(curve), 0, numbers, words, fallback, 0, np.empty((1, CURVE_COLUMNS), np.int64)
        )
        _COMPILED.append(scanner)
    return _COMPILED[0]
