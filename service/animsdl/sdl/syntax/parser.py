"""Syntax of Animation SDL: the sections of a file (language reference §1).

``parse`` reads a whole text into a ``Document`` and records syntax problems in a sink; it never
raises for any input. What needs the whole file (names, channel validity, curve geometry) is
checked afterwards by ``checks``; DEFINITION declarations are read by ``declarations``, IK and
HIERARCHY blocks by ``blocks``.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterator, Mapping

from ..diagnostics import DiagnosticSink, SourceMap
from ..model import Declaration, Document, Scalar
from ..offsets import span_start
from ..suggest import MANY, Vocabulary
from .blocks import read_hierarchy, read_ik
from .buffers import FINITE_NUMBER
from .declarations import READERS, read_skipped, starts_declaration
from .lexer import BAD, EOF, NAME, PUNCT, SKIP, shortened, source_text
from .reader import SECTION_TITLES, Reader, Syntax

__all__ = ["DEFAULT_MAX_DEPTH", "parse"]

DEFAULT_MAX_DEPTH = 1000

_ORDER = {"DEFINITION": 0, "IK": 1, "HIERARCHY": 2}


def parse(
    text: str,
    sink: DiagnosticSink,
    *,
    max_depth: int = DEFAULT_MAX_DEPTH,
    fast_paths: bool = True,
    included: Mapping[str, Declaration] | None = None,
    source: SourceMap | None = None,
) -> Document:
    """Read ``text``; every problem found goes to ``sink``.

    ``included`` are the declarations of the files its ``#include`` lines bring in (resolved
    by the caller, see ``batch``): visible to every name of this file. ``source``: the caller's
    positions in ``text``, if it has them (one line index per text).
    """
    r = Reader(text, sink, max_depth, fast_paths, source)
    r.doc.included = included if included is not None else {}
    lex = r.lex
    section: str | None = None
    while True:
        token = lex.token
        if token.kind == NAME and token.value in SECTION_TITLES:
            section = _section_title(r, str(token.value))
        elif token.kind == EOF:
            break
        elif section is None:
            section = "HIERARCHY" if lex.is_punct("{") else "DEFINITION"
            if token.kind == NAME or lex.is_punct("{"):
                sink.add("SDL203", token.start, token.end, found=source_text(token, lex.src), section=section)
            r.doc.sections.append((section, token.start))
        if section == "DEFINITION":
            _read_definition(r)
        elif section == "IK":
            read_ik(r)
        elif section == "HIERARCHY":
            read_hierarchy(r)
    lex.flush()
    r.buffers.finish()
    _report_undefined(r)
    r.doc.directives = lex.directives
    for directive in lex.directives:
        if directive.name != "include":
            sink.add("SDL105", directive.start, directive.end, directive="#" + (directive.name or ""))
        elif directive.target is None:
            written = shortened(text[directive.start : directive.end])
            sink.add("SDL106", directive.start, directive.end, variant="syntax", directive=written)
    return r.doc


def _section_title(r: Reader, title: str) -> str:
    token = r.lex.advance()
    first = r.first_sections.get(title)
    if first is not None:
        line = r.source.position(first).line
        r.report("SDL206", token.start, token.end, section=title, line=line)
    else:
        r.first_sections[title] = token.start
        later = [name for name in r.first_sections if _ORDER.get(name, -1) > _ORDER.get(title, 99)]
        if later:
            r.report("SDL206", token.start, token.end, variant="order", section=title, later=later[0])
    r.doc.sections.append((title, token.start))
    if title in ("ENVIRONMENT", "MODEL"):
        r.report("SDL207", token.start, token.end, section=title)
        _skip_section(r)
    return title


#: Tokens that say nothing to a skipped section and have no problem to report, with the white
#: space and comments before each: names but section titles, numbers that are always finite and
#: valid (nothing glued to them), punctuation but braces and ``/`` that starts a comment,
#: complete strings. Braces, directives and anything that may be reported stop it.
_PLAIN_TOKENS = re.compile(
    rf"""(?:(?>{SKIP})
       (?:(?!(?:{"|".join(sorted(SECTION_TITLES))})(?![A-Za-z0-9_#.]))[A-Za-z_][A-Za-z0-9_#.]*+
         |(?:{FINITE_NUMBER})(?![A-Za-z0-9_.#])
         |[()\[\],;=+\-*]|/(?![/*])
         |"(?:[^"\\\r\n]|\\[^\r\n])*+"))++""",
    re.VERBOSE,
)


def _skip_section(r: Reader) -> None:
    """Skip a rendering section as balanced text, up to the next section title.

    The plain tokens between two braces or section titles are skipped a match at a time
    (``_PLAIN_TOKENS``): an Alias file's geometry, megabytes of it, read token by token took
    over a second a megabyte (0.08 s now)."""
    lex = r.lex
    opened: list[int] = []
    depth = 0
    while lex.kind != EOF:
        token = lex.token
        if token.kind == NAME and token.value in SECTION_TITLES and depth == 0:
            break
        if lex.is_punct("{"):
            depth += 1
            if depth <= r.max_depth:
                opened.append(token.start)
            elif depth == r.max_depth + 1:
                r.report("SDL208", token.start, token.end, limit=r.max_depth)
        elif lex.is_punct("}"):
            if depth == 0:
                r.extra_brace(token.start)
            else:
                if depth <= r.max_depth:
                    opened.pop()
                depth -= 1
        lex.advance()
        if r.fast_paths:
            plain = _PLAIN_TOKENS.match(lex.src, lex.token.start)
            if plain is not None:
                lex.jump(plain.end())
    if opened:
        r.report("SDL202", opened[0], opened[0] + 1, open="{")
    lex.depth = 0


# -- DEFINITION -----------------------------------------------------------------------------


def _read_definition(r: Reader) -> None:
    lex = r.lex
    while True:
        token = lex.token
        kind, value = token.kind, token.value
        if kind == EOF or (kind == NAME and value in SECTION_TITLES):
            return
        if kind == PUNCT and value in (";", "{", "}"):
            if value == "{":
                r.report("SDL203", token.start, token.end, variant="block", section="DEFINITION")
                r.skip_block()
            elif r.fast_paths:
                r.stray_run()
            else:
                if value == "}":
                    r.extra_brace(token.start)
                lex.advance()
            continue
        base = r.statement_depth = lex.depth
        try:
            if kind == NAME:
                READERS.get(str(value), read_skipped)(r)
            elif kind == BAD and r.fast_paths and r.sink.full:
                r.sink.count("SDL101", times=lex.skip_bad())  # as ``bad`` counts each
            elif kind == BAD:
                r.bad(lex.advance())
            else:
                r.fail("declaration")
        except Syntax:
            r.resync(base, starts_declaration)


def _report_undefined(r: Reader) -> None:
    """SDL302 for names used in expressions, now that every declaration is known."""
    source = r.source
    scalars: Vocabulary | None = None
    offsets = r.undefined_at
    for index, name in enumerate(r.undefined):
        start, end = offsets[2 * index], offsets[2 * index + 1]
        later = r.doc.declarations.get(name)
        if later is not None:
            r.doc.mentioned.add(name)  # used, if too early: no SDL420 on top of the SDL302
        if later is not None and span_start(later.name_span) > start:
            line = source.position(span_start(later.name_span)).line
            r.report("SDL302", start, end, variant="later", name=name, line=line)
            continue
        hint = None
        if not r.sink.full:  # a hint only matters to a diagnostic that is listed
            scalars = scalars or Vocabulary(_scalar_names(r.doc))
            hint = scalars.did_you_mean(name)
        r.report("SDL302", start, end, name=name, hint=hint)


def _scalar_names(doc: Document) -> Iterator[str]:
    """The scalars a file declares, then the first ``MANY`` it includes (hints stay cheap in a long
    chain of includes, where every file sees all the files below it)."""
    yield from (n for n, d in doc.declarations.items() if isinstance(d, Scalar))
    included = (n for n, d in doc.included.items() if isinstance(d, Scalar))
    yield from itertools.islice(included, MANY)
