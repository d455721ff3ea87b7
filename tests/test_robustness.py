"""Bad input never crashes: mutated files, random bytes, deep nesting, very large files.

Every test here asserts that a report comes back (and nothing raises): the parser's promise is
a diagnostic with a code and a position for anything it is given. Mutated files and random bytes
go through the fuzz harness (``tests/fuzzing.py``, run by ``tests/test_fuzz.py``).
"""

from __future__ import annotations

import tracemalloc

import pytest

from animsdl.documents import document_model, to_json, validation_report
from animsdl.render import REPORT_FORMATS, RenderContext
from animsdl.sdl.reading import DEFAULT_LIMITS, Limits, read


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
    assert unused == min(text.count("parameter_curve ") - 1, DEFAULT_LIMITS.max_diagnostics)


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
