"""Bad input never crashes: mutated files, random bytes, deep nesting, very large files.

Every test here asserts that a report comes back (and nothing raises): the parser's promise is
a diagnostic with a code and a position for anything it is given.
"""

from __future__ import annotations

import json
import os
import re
import tracemalloc

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.documents import document_model, to_json, validation_report
from animsdl.render import REPORT_FORMATS, RenderContext
from animsdl.render.samples import samples_json
from animsdl.sdl.catalogue import RULES
from animsdl.sdl.reading import Limits, read
from animsdl.sdl.sampling import SampleRequest, prepare
from animsdl.sdl.syntax.lexer import scan_directives

from .conftest import FIXTURES

SEEDS = sorted(p.read_text(encoding="utf-8") for p in (FIXTURES / "valid").glob("*.sdl"))
_TOKEN = re.compile(r"\s+|[A-Za-z_][A-Za-z0-9_#.]*|\d+\.?\d*(?:[eE][-+]?\d+)?|\"[^\"\n]*\"|/\*.*?\*/|.", re.S)
FUZZ_EXAMPLES = int(os.environ.get("ANIMSDL_FUZZ_EXAMPLES", "2000"))


def _check(data: bytes | str) -> None:
    result = read(data, "fuzz.sdl")
    # A batch finds includes without parsing: the same lines as the parser.
    if result.document is not None:
        assert scan_directives(result.text) == result.document.directives
    for d in result.diagnostics:
        assert d.code in RULES
        assert 0 <= d.start <= d.end <= len(result.text) + 1
        position = result.source.position(d.start)
        assert position.line >= 1 and position.column >= 1
    to_json(validation_report([result]))
    # The lists written straight from the core say what their models say (numbers may be
    # spelled differently: ``1e-05`` and pydantic's ``1e-5``).
    model = document_model(result)
    assert json.loads(to_json(model)) == json.loads(model.model_dump_json(by_alias=True))
    # Every sound channel of whatever came out can be sampled.
    run = prepare(result, SampleRequest(count=7, actions=True))
    json.loads("".join(samples_json(run, result.source)))


@st.composite
def mutated(draw: st.DrawFn) -> str:
    tokens = _TOKEN.findall(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(1, 6))):
        if not tokens:
            break
        i = draw(st.integers(0, len(tokens) - 1))
        operation = draw(st.sampled_from(["drop", "duplicate", "swap", "truncate", "insert", "replace"]))
        if operation == "drop":
            del tokens[i]
        elif operation == "duplicate":
            tokens.insert(i, tokens[i])
        elif operation == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif operation == "truncate":
            del tokens[i:]
        elif operation == "insert":
            tokens.insert(
                i,
                draw(
                    st.sampled_from(
                        [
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
                            "#define x",
                            '\n#include "y"\n',
                            "-",
                            "1e999",
                            "é",
                            "\x00",
                            "TAN_STEP",
                            "PRE_CYCLE",
                            "channel",
                            "type",
                        ]
                    )
                ),
            )
        else:
            tokens[i] = draw(st.text(min_size=0, max_size=3))
    return "".join(tokens)


@settings(max_examples=FUZZ_EXAMPLES)
@given(mutated())
def test_mutated_files_always_give_a_report(text: str) -> None:
    _check(text)


@settings(max_examples=FUZZ_EXAMPLES // 4)
@given(st.binary(max_size=2000))
def test_random_bytes_always_give_a_report(data: bytes) -> None:
    _check(data)


@settings(max_examples=FUZZ_EXAMPLES // 4)
@given(st.sampled_from(SEEDS), st.binary(min_size=1, max_size=8), st.data())
def test_random_bytes_inserted_into_valid_files(seed: str, junk: bytes, data: st.DataObject) -> None:
    raw = seed.encode()
    at = data.draw(st.integers(0, len(raw)))
    _check(raw[:at] + junk + raw[at:])


@pytest.mark.parametrize("opening", ["{", "(", "[", "{(", "HIERARCHY\n{"])
def test_100000_nested_openings(opening: str) -> None:
    text = "DEFINITION\nscalar a = 1;\n" + opening * 100_000
    result = read(text)
    assert {d.code for d in result.diagnostics} & {"SDL208", "SDL202", "SDL201", "SDL204"}


def test_100000_nested_blocks_balanced() -> None:
    result = read("HIERARCHY\n" + "{" * 100_000 + "}" * 100_000)
    assert [d.code for d in result.diagnostics] == ["SDL208"]
    assert result.document is not None
    model = document_model(result)
    assert len(to_json(model)) > 1000


def _big_file(size: int) -> str:
    vertices = ",\n".join(
        f"  parameter_vertex({t}.0, {t * 0.37:.5f}, TAN_SMOOTH, (-0.70711, -0.70711), TAN_SMOOTH, (0.70711, 0.70711))"
        for t in range(40)
    )
    parts = ["DEFINITION\n"]
    total = 0
    i = 0
    while total < size:
        block = f"parameter_curve c{i}.X_Translate ( in = PRE_CONSTANT, out = POST_LINEAR, cvs = (\n{vertices} ) );\n"
        parts.append(block)
        total += len(block)
        i += 1
    parts.append('HIERARCHY\n{ type "Dag Node" ( n ); channel "X Translate" ( c0.X_Translate ); }\n')
    return "".join(parts)


@pytest.mark.slow
def test_a_50_megabyte_file() -> None:
    text = _big_file(50 * 1024 * 1024)
    result = read(text.encode())
    assert result.valid
    unused = sum(d.code == "SDL420" for d in result.diagnostics)
    assert unused == min(text.count("parameter_curve ") - 1, 10_000)


def test_peak_memory_stays_within_ten_times_the_file() -> None:
    data = _big_file(4 * 1024 * 1024).encode()
    tracemalloc.start()
    try:
        read(data)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 10 * len(data)


def _error_lines(size: int, line: str) -> bytes:
    parts, total, i = ["DEFINITION\n"], 11, 0
    while total < size:
        parts.append(line.format(i=i))
        total += len(parts[-1])
        i += 1
    return "".join(parts).encode()


@pytest.mark.slow
@pytest.mark.parametrize("line", ["scalar a{i} = ;\n", "scalar a{i} = 1 @;\n", "scalar a{i} = 1\n"])
def test_an_error_on_every_line_stays_within_twenty_times_the_file(line: str) -> None:
    """Each line a broken declaration (still declared): once 40 times the file (16 MiB took 700 MB)."""
    data = _error_lines(2 * 1024 * 1024, line)
    tracemalloc.start()
    try:
        result = read(data, "errors.sdl", Limits(max_diagnostics=100))
        report = validation_report([result])
        to_json(report), REPORT_FORMATS["text"](report, RenderContext())
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 20 * len(data), f"{peak / len(data):.1f} x the file"
    lines = data.count(b"\n") - 1
    assert report.files[0].summary.errors == lines and len(report.files[0].diagnostics) == 101
