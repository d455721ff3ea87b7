"""Files read together: ``#include`` across a batch (``sdl.batch``, ``sdl.scope``)."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import pytest

from animsdl.documents import to_json, validation_report
from animsdl.operations.reading import Reading, read_files
from animsdl.render import REPORT_FORMATS, RenderContext
from animsdl.sdl.batch import Source, read_batch
from animsdl.sdl.model import Scalar
from animsdl.sdl.offsets import make_span
from animsdl.sdl.reading import DEFAULT_LIMITS, Limits, include_targets, read
from animsdl.sdl.scope import Library, Visible

from .conftest import FIXTURES


def _scalar(text: str) -> bytes:
    return f"DEFINITION\n{text}\n".encode()


def _value(source: str, name: str, sources: list[Source]) -> float | None:
    (result,) = [r for r in read_batch(sources) if r.path == source]
    assert result.document is not None
    declaration = result.document.find(name)
    assert isinstance(declaration, Scalar)
    return declaration.value


@pytest.mark.parametrize("first", ["a.sdl", "./a.sdl"])
def test_two_spellings_of_one_path_are_one_file_and_the_first_stands(first: str) -> None:
    """``./a.sdl`` and ``a.sdl`` name one file: whichever is sent first is what includes see."""
    second = "a.sdl" if first == "./a.sdl" else "./a.sdl"
    including = Source("b.sdl", b'#include "a.sdl"\n#include "./a.sdl"\n' + _scalar("scalar y = x;"))
    sources = [Source(first, _scalar("scalar x = 1;")), Source(second, _scalar("scalar x = 2;")), including]
    assert _value("b.sdl", "y", sources) == 1.0
    assert _value("b.sdl", "y", [sources[2], sources[0], sources[1]]) == 1.0
    results = read_batch(sources)
    assert [r.path for r in results] == [first, second, "b.sdl"]
    assert [d.code for d in results[2].diagnostics] == ["SDL401"]


def test_a_name_declared_in_two_included_files_comes_from_the_first_include() -> None:
    """Include order, depth first: what ``b.sdl`` brings (and what it includes) before ``c.sdl``."""
    sources = [
        Source("a.sdl", b'#include "b.sdl"\n#include "c.sdl"\n' + _scalar("scalar y = x + z;")),
        Source("b.sdl", b'#include "d.sdl"\n' + _scalar("scalar z = 10;")),
        Source("c.sdl", _scalar("scalar x = 2; scalar z = 20;")),
        Source("d.sdl", _scalar("scalar x = 1;")),
    ]
    assert _value("a.sdl", "y", sources) == 11.0
    assert _value("a.sdl", "y", sources[::-1]) == 11.0


def test_a_diamond_of_includes_sees_the_shared_file_once() -> None:
    sources = [
        Source(
            "top.sdl", b'#include "left.sdl"\n#include "right.sdl"\n' + _scalar("scalar y = l + r + base;")
        ),
        Source("left.sdl", b'#include "base.sdl"\n' + _scalar("scalar l = base;")),
        Source("right.sdl", b'#include "base.sdl"\n' + _scalar("scalar r = 2 * base;")),
        Source("base.sdl", _scalar("scalar base = 3;")),
    ]
    results = read_batch(sources)
    assert _value("top.sdl", "y", sources) == 12.0
    top = results[0].document
    assert top is not None and sorted(top.included) == ["base", "l", "r"] and len(top.included) == 3


def test_include_targets_are_found_as_the_parser_finds_them() -> None:
    """The batch learns each file's includes without parsing it: the same lines, in order."""
    texts = [p.read_bytes() for p in sorted(FIXTURES.rglob("*.sdl"))]
    texts += [
        b'/* #include "no" */\n#include "yes"\n"#include \\"no\\"" // #include "no"\n',
        b'#define A \\\n#include "continued, not an include"\n  #  include <angled>\n',
        b'\xef\xbb\xbf#include "after the byte order mark"\nx /* a */ #include "not first on its line"\n',
        b'"unterminated /* string\n#include "after it"\r#include "after a CR"\r\n',
    ]
    for data in texts:
        result = read(data)
        parsed = [d.target for d in (result.document.directives if result.document else []) if d.target]
        assert include_targets(data) == [t for t in parsed if t is not None], data[:60]


def _chain(length: int) -> list[Source]:
    """``f0`` includes ``f1`` ... each file fifty scalars, each one more than the one before."""
    sources = []
    for i in range(length):
        head = f'#include "f{i + 1}.sdl"\n' if i + 1 < length else ""
        first = f"scalar s{i}_0 = {f's{i + 1}_49 + 1' if i + 1 < length else '0'};\n"
        rest = "".join(f"scalar s{i}_{k} = s{i}_{k - 1} + 1;\n" for k in range(1, 50))
        hierarchy = f'HIERARCHY\n{{ type "Dag Node" ( n{i} ); channel "X Translate" ( s{i}_49 ); }}\n'
        sources.append(Source(f"f{i}.sdl", (head + "DEFINITION\n" + first + rest + hierarchy).encode()))
    return sources


def test_a_long_include_chain_costs_memory_in_proportion_to_its_length() -> None:
    """Each file sees every declaration below it: shared, not copied (once 1.8 GB for 2.2 MB)."""
    sources = _chain(300)
    size = sum(len(s.data) for s in sources)
    tracemalloc.start()
    try:
        results = read_batch(sources)
        report = validation_report(results)
        to_json(report), REPORT_FORMATS["text"](report, RenderContext())
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 20 * size, f"{peak / size:.1f} x the input"
    assert report.valid and all(not f.diagnostics for f in report.files)
    top = results[0].document
    assert top is not None and len(top.included) == 299 * 50
    declaration = top.find("s0_49")
    assert isinstance(declaration, Scalar) and declaration.value == 300 * 50 - 1


def test_files_registered_after_a_lookup_are_found_in_registration_order() -> None:
    """The library's name index is made at the first lookup and extended at the next ones: a
    file registered after a lookup is found, and the first registered still stands."""
    library = Library()
    first = {"x": Scalar("x", make_span(0, 1), make_span(0, 1))}
    base = library.export(first, Visible())
    assert Visible([base]).find("x") is first["x"]
    later = {
        "x": Scalar("x", make_span(2, 3), make_span(2, 3)),
        "y": Scalar("y", make_span(4, 5), make_span(4, 5)),
    }
    top = library.export(later, Visible([base]))
    assert Visible([top]).find("y") is later["y"]
    assert Visible([base, top]).find("x") is first["x"]
    assert Visible([top]).find("x") is first["x"]  # what a file sees comes before its own
    assert [e.number for e in library.candidates("x")] == [0, 1]


def test_files_past_a_reports_listing_limit_are_read_listing_nothing_and_report_the_same(
    listing: dict[str, int],
) -> None:
    """Once the files before one list the report's limit, it is read listing none (a listed
    diagnostic costs five times its counting): its counts, SDL209 and the files that
    include it are those of a read listing everything, trimmed by the report."""
    errors = b"DEFINITION\n" + b"@\n" * 30
    sources = [
        Source("a.sdl", errors),
        Source("b.sdl", b'#include "d.sdl"\n' + errors),
        Source("c.sdl", errors + b"scalar w = z;\n"),
        Source("d.sdl", b"DEFINITION\nscalar z = 1;\n@;\n"),
    ]
    limits = Limits(max_report_diagnostics=40)
    quick = read_batch(sources, limits, report=True)
    # d.sdl is read first (b.sdl includes it), when a.sdl is not read yet: it lists everything.
    every = DEFAULT_LIMITS.max_diagnostics
    assert listing == {"a.sdl": every, "d.sdl": every, "b.sdl": every, "c.sdl": 0}
    everything = read_batch(sources, limits)
    left = limit = limits.max_report_diagnostics
    for fast, full in zip(quick, everything, strict=True):
        trimmed, fast = full.listing_at_most(left, limit), fast.listing_at_most(left, limit)
        assert fast.diagnostics == trimmed.diagnostics and fast.counts() == trimmed.counts()
        left = max(0, left - sum(d.code != "SDL209" for d in fast.diagnostics))
    closing = quick[2].diagnostics[-1]
    assert [d.code for d in quick[2].diagnostics] == ["SDL209"] and closing.variant == "report"
    assert closing.arguments == (str(sum(everything[2].counts().values())), "40") and not quick[2].valid


def test_a_file_found_on_disk_is_read_listing_nothing(tmp_path: Path, listing: dict[str, int]) -> None:
    """No report shows a file found on disk for an ``#include``: only its declarations are used."""
    (tmp_path / "lib.sdl").write_bytes(b"DEFINITION\n@\nscalar z = 1;\n")
    scene = tmp_path / "scene.sdl"
    scene.write_bytes(b'#include "lib.sdl"\nDEFINITION\nscalar w = z;\n')
    (result,) = read_files([Source(str(scene), scene.read_bytes())], Reading(on_disk=True))
    assert listing == {"lib.sdl": 0, "scene.sdl": DEFAULT_LIMITS.max_diagnostics}
    assert [d.code for d in result.diagnostics] == ["SDL401"] and result.document is not None
    assert isinstance(result.document.find("w"), Scalar) and result.document.find("w").value == 1
