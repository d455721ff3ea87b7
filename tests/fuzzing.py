"""The fuzz harness: what must hold for any input whatever, and the inputs it is fed.

``check`` is the contract, for bytes or text given to the core and everything built on it:

1. only diagnostics, never an exception: reading, the validation report, the document model,
   every report format, a batch that includes the file, and sampling every channel;
2. every diagnostic has a catalogue code and a range inside the file (offsets within the text,
   lines and columns from 1);
3. the output is deterministic: reading the same input twice gives the same documents;
4. every JSON document reads back: ``json.loads`` and pydantic's ``model_validate_json``; the
   SARIF and the JUnit XML parse;
5. sampled values are finite or null;
6. the fast and the precise parsers agree (the same diagnostics and the same document model), so
   does the compiled loop of bulk lists (``sdl/syntax/bulk.py``), and the directive scan a batch
   uses finds the same ``#include`` lines as the parser;
7. the lists the documents write straight from the core say what their models say;
8. the listing limit decides only what is listed: a read listing nothing counts the same
   diagnostics and makes the same document (what a batch relies on to read the files its report
   shows nothing of listing nothing).

``mutations`` makes inputs from a seed corpus (every valid and invalid fixture) by dropping,
repeating, swapping and replacing tokens and by inserting the fragments that broke readers
before. ``tests/test_fuzz.py`` runs a short round of it in ``make test`` and replays every input
kept in ``tests/fixtures/fuzz/`` (each one found by an earlier run); ``make fuzz`` runs a long
round and keeps what it finds there.
"""

from __future__ import annotations

import contextlib
import json
import math
import re
import xml.etree.ElementTree as ElementTree
from collections.abc import Iterator
from pathlib import Path

from hypothesis import strategies as st

from animsdl.documents import DocumentModel, ValidationReport, document_model, to_json, validation_report
from animsdl.render import REPORT_FORMATS, RenderContext
from animsdl.render.samples import samples_json
from animsdl.sdl.batch import Source, read_batch
from animsdl.sdl.catalogue import RULES
from animsdl.sdl.reading import Limits, Result, read
from animsdl.sdl.sampling import SampleRequest, prepare
from animsdl.sdl.syntax import bulk
from animsdl.sdl.syntax.lexer import scan_directives

from .conftest import FIXTURES

__all__ = ["FOUND", "SEEDS", "check", "mutations"]

#: Inputs an earlier run found: each is replayed by the tests.
FOUND = FIXTURES / "fuzz"
SEEDS: list[str] = sorted(
    p.read_bytes().decode("utf-8", "replace")
    for folder in ("valid", "invalid")
    for p in (FIXTURES / folder).rglob("*.sdl")
)
_TOKEN = re.compile(r"\s+|[A-Za-z_][A-Za-z0-9_#.]*|\d+\.?\d*(?:[eE][-+]?\d+)?|\"[^\"\n]*\"|/\*.*?\*/|.", re.S)
#: Fragments that broke a reader somewhere: brackets, directives, extreme numbers, odd text.
_FRAGMENTS = [
    "(",
    ")",
    "{",
    "}",
    ";",
    ",",
    "[",
    "]",
    "=",
    '"',
    "/*",
    "//",
    "#define x 1\n",
    '\n#include "y.sdl"\n',
    "-",
    "+",
    "1e999",
    "-1e999",
    "1e-400",
    "9" * 320,
    "nan",
    "inf",
    "0x10",
    "\ufeff",
    "é",
    "\x00",
    "\x85",
    "\u2028",
    "\r",
    "TAN_STEP",
    "TAN_FIXED",
    "PRE_CYCLE",
    "POST_OSCILLATE",
    "channel",
    "type",
    "cv",
    "pv",
    "parameter_vertex",
    "degree = 33",
    "knots",
    "HIERARCHY",
    "DEFINITION",
    "{}" * 50,
]
_CONTEXT = RenderContext("https://animsdl.test")


def _tokens(seed: str) -> list[str]:
    return _TOKEN.findall(seed)


@st.composite
def mutations(draw: st.DrawFn) -> str:
    """A seed file with one to eight token-level mutations."""
    tokens = _tokens(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(1, 8))):
        if not tokens:
            tokens = [draw(st.sampled_from(_FRAGMENTS))]
        i = draw(st.integers(0, len(tokens) - 1))
        operation = draw(st.sampled_from(["drop", "repeat", "swap", "truncate", "insert", "replace", "text"]))
        if operation == "drop":
            del tokens[i]
        elif operation == "repeat":
            tokens[i:i] = tokens[i : i + draw(st.integers(1, 20))] * draw(st.integers(1, 5))
        elif operation == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif operation == "truncate":
            del tokens[i:]
        elif operation == "insert":
            tokens.insert(i, draw(st.sampled_from(_FRAGMENTS)))
        elif operation == "replace":
            tokens[i] = draw(st.sampled_from(_FRAGMENTS))
        else:
            tokens[i] = draw(st.text(max_size=4))
    return "".join(tokens)


def _documents(result: Result) -> tuple[str, str]:
    report = to_json(validation_report([result]))
    model = to_json(document_model(result))
    return report, model


def _without_diagnostics(model: str) -> dict[str, object]:
    """A document model's JSON less what the listing decides."""
    document: dict[str, object] = json.loads(model)
    return {key: value for key, value in document.items() if key not in ("diagnostics", "summary")}


def _diagnostics(result: Result) -> list[tuple[str, str, int, int, str]]:
    return [(d.code, d.severity.value, d.start, d.end, d.message) for d in result.diagnostics]


@contextlib.contextmanager
def compiled_lists(on: bool) -> Iterator[None]:
    """The compiled loop of bulk lists in use (or not) for the reads inside, whatever the rest
    of the suite has."""
    before = bulk._ACTIVE
    bulk._ACTIVE = bulk.compiled() if on else None
    assert bulk._ACTIVE is not None or not on, "numba is a dependency: the loop must compile"
    try:
        yield
    finally:
        bulk._ACTIVE = before


def check(data: bytes | str, path: str = "fuzz.sdl") -> None:
    """Assert the contract above for one input (raises ``AssertionError`` or what escaped)."""
    result = read(data, path)
    # 2. Codes from the catalogue, ranges inside the file.
    for d in result.diagnostics:
        assert d.code in RULES, d.code
        assert 0 <= d.start <= d.end <= len(result.text) + 1, (d.code, d.start, d.end, len(result.text))
        position = result.source.position(d.start)
        assert position.line >= 1 and position.column >= 1
    # 6. A batch finds includes without parsing: the same lines as the parser.
    if result.document is not None:
        assert scan_directives(result.text) == result.document.directives
    # 1 and 4. Every document, every format, read back.
    report, model = _documents(result)
    # 7. Written lists agree with their models (numbers may be spelled differently: 1e-05, 1e-5).
    assert json.loads(model) == json.loads(document_model(result).model_dump_json(by_alias=True))
    assert json.loads(report) == json.loads(
        ValidationReport.model_validate_json(report).model_dump_json(by_alias=True)
    )
    DocumentModel.model_validate_json(model)
    json.loads(model)
    checked = validation_report([result])
    for name, renderer in REPORT_FORMATS.items():
        rendered = renderer(checked, _CONTEXT)
        if name in ("json", "sarif"):
            json.loads(rendered)
        elif name == "junit":
            ElementTree.fromstring(rendered)
    # 3. Deterministic.
    assert _documents(read(data, path)) == (report, model)
    # 6. The fast and the precise parsers agree.
    precise = read(data, path, Limits(fast_paths=False))
    assert _diagnostics(precise) == _diagnostics(result)
    assert to_json(document_model(precise)) == model
    with compiled_lists(True):
        looped = read(data, path)
    assert _diagnostics(looped) == _diagnostics(result)
    assert to_json(document_model(looped)) == model
    # 8. Listing nothing, the same counts and the same document.
    quiet = read(data, path, Limits(max_diagnostics=0))
    counts = quiet.counts()
    if quiet.diagnostics:
        assert [d.code for d in quiet.diagnostics] == ["SDL209"]
        counts[quiet.diagnostics[0].severity] -= 1
    listed = result.counts()
    if result.diagnostics and result.diagnostics[-1].code == "SDL209":
        listed[result.diagnostics[-1].severity] -= 1
    assert counts == listed and quiet.valid == result.valid
    assert _without_diagnostics(to_json(document_model(quiet))) == _without_diagnostics(model)
    # 1. A batch that includes the file reads, and reports the file the same way.
    including = Source("main.sdl", f'#include "{Path(path).name}"\nDEFINITION\nscalar s = 1;\n'.encode())
    batch = read_batch(
        [including, Source(path, data if isinstance(data, bytes) else data.encode("utf-8", "surrogatepass"))]
    )
    assert [r.path for r in batch] == ["main.sdl", path]
    # 5. Every channel and action sampled: finite values or null.
    samples = json.loads(
        "".join(samples_json(prepare(result, SampleRequest(count=9, actions=True)), result.source))
    )
    for series in samples["channels"] + samples["actions"]:
        assert series["values"] is None or all(v is None or math.isfinite(v) for v in series["values"])
