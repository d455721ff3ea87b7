"""The cache of read results: every size kept within a budget of bytes, its estimate of what a
result holds an upper bound, and one read for the page's validate, parse and evaluate of a
big file."""

from __future__ import annotations

import tracemalloc

import pytest

from animsdl import operations
from animsdl.operations import ReadCache, Reading, SampleRequest, Source, cache
from animsdl.sdl.reading import DEFAULT_LIMITS, read
from bench.sdlgen import generate

from .conftest import FIXTURES

CYLINDER = (FIXTURES / "valid" / "cylinder.sdl").read_bytes()

#: The shapes that hold most per byte of text: generated curves, many typed nodes, empty
#: placeholders, the most diagnostics a file lists, lines that are nothing but errors.
SHAPES = {
    "generated curves": generate(600_000).encode(),
    "typed nodes": ("HIERARCHY\n" + '{ type "Dag Node" ( a ); }\n' * 5_000).encode(),
    "placeholders": ("HIERARCHY\n" + "{ }\n" * 20_000).encode(),
    "declared twice": (
        "DEFINITION\n" + "".join(f"scalar s{i} = 1;\nscalar s{i} = 2;\n" for i in range(6_000))
    ).encode(),
    "errors only": b"x = ;\n" * 12_000,
    "cylinder": CYLINDER,
}


@pytest.mark.parametrize("data", SHAPES.values(), ids=SHAPES.keys())
def test_the_estimate_is_above_what_a_result_holds(data: bytes) -> None:
    read(data, "warm.sdl")  # what a first read allocates once (caches of the parser) is not counted
    tracemalloc.start()
    try:
        result = read(data, "shape.sdl")
        held, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert held <= cache.held_estimate(data, result)


def counted_reads(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The names of the files the read cache reads from now on (not those it answers from
    memory); ``test_api`` counts with it too."""
    reads: list[str] = []
    real = cache.read  # type: ignore[attr-defined]

    def counting(data: bytes, name: str, limits: object) -> object:
        reads.append(name)
        return real(data, name, limits)

    monkeypatch.setattr(cache, "read", counting)
    return reads


def test_a_big_file_is_read_once_for_validate_parse_and_evaluate(monkeypatch: pytest.MonkeyPatch) -> None:
    reads = counted_reads(monkeypatch)
    data = generate(400_000, depth=30).encode()
    assert len(data) > 256 * 1024
    source = Source("big.sdl", data)
    cached = Reading(cache=ReadCache(8))
    report = operations.validate([source], cached)
    model = operations.parse(source, cached)
    sampling = operations.evaluate(source, cached, SampleRequest(count=5))
    assert reads == ["big.sdl"]
    assert report == operations.validate([source], Reading())
    assert model == operations.parse(source, Reading())
    assert "".join(sampling.json_chunks()) == "".join(
        operations.evaluate(source, Reading(), SampleRequest(count=5)).json_chunks()
    )


def test_the_budget_bounds_what_is_kept(monkeypatch: pytest.MonkeyPatch) -> None:
    reads = counted_reads(monkeypatch)
    files = [CYLINDER + f"\n// {i}\n".encode() for i in range(4)]
    one = cache.held_estimate(files[0], read(files[0], "a.sdl"))
    kept = ReadCache(100, budget=2 * one + one // 2)
    for data in files:
        kept.read(data, "a.sdl", DEFAULT_LIMITS)
    assert len(kept._entries) == 2 and kept.held <= kept.budget
    # The last two are kept, the first two were evicted.
    for data in (files[3], files[2], files[0]):
        kept.read(data, "a.sdl", DEFAULT_LIMITS)
    assert reads == ["a.sdl"] * 5


def test_a_result_above_the_whole_budget_is_read_and_not_kept(monkeypatch: pytest.MonkeyPatch) -> None:
    reads = counted_reads(monkeypatch)
    small = ReadCache(100, budget=1024)
    first = small.read(CYLINDER, "c.sdl", DEFAULT_LIMITS)
    second = small.read(CYLINDER, "c.sdl", DEFAULT_LIMITS)
    assert first.valid and second.valid and reads == ["c.sdl", "c.sdl"]
    assert small.held == 0 and not small._entries
