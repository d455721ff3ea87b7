"""The hierarchy's columns and the fast path for runs of braces (``sdl/tree.py``, ``syntax/braces``).

The fast path must give exactly the nodes and diagnostics of the token-by-token reader; the
hierarchy must stay a few integers a placeholder block, and its JSON what it always was.
"""

from __future__ import annotations

import json
import tracemalloc
from collections.abc import Iterator
from unittest import mock

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.documents import document_model, to_json
from animsdl.documents.text import channel_text
from animsdl.sdl.model import Document, Node
from animsdl.sdl.reading import DEFAULT_LIMITS, Limits, Result, read
from animsdl.sdl.syntax import blocks, braces

from .conftest import counted_scans

_PIECES = [
    "{",
    "}",
    "{}",
    " ",
    "\n",
    "\t",
    "\r\n",
    "{" * 20,
    "}" * 20,
    "{}" * 30,
    "{ }\n" * 15,
    "// a comment\n",
    "/* } { */",
    ";",
    'type "Dag Node" ( n );',
    'channel "X Translate" ( a );',
    "x",
    "\nDEFINITION\nscalar a = 1;\nHIERARCHY\n",
]


def _columns(result: Result) -> object:
    doc = result.document
    assert doc is not None
    tree = doc.hierarchy
    rows = [
        (own, parent, depth, count, body and (body.id, body.item_type))
        for own, parent, depth, count, body in tree.rows()
    ]
    columns = [list(c) for c in (tree.starts, tree.ends, tree.parents, tree.sizes)]
    # What is derived one row at a time is what the one pass gives.
    assert [tree.row(row)[:4] for row in range(tree.node_count)] == [r[:4] for r in rows]
    assert [len(list(tree.children(row))) for row in range(tree.node_count)] == [r[3] for r in rows]
    return rows, columns, [repr(d) for d in result.diagnostics]


def _both(text: str, max_depth: int) -> tuple[object, object]:
    fast = read(text, limits=Limits(max_depth=max_depth, fast_paths=True))
    slow = read(text, limits=Limits(max_depth=max_depth, fast_paths=False))
    return _columns(fast), _columns(slow)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.sampled_from(_PIECES), max_size=40),
    st.sampled_from([8, 9, 12, 25, 1000]),
    st.sampled_from([16, 37, 1 << 16]),
)
def test_fast_path_gives_the_nodes_and_diagnostics_of_the_tokens(
    pieces: list[str], depth: int, chunk: int
) -> None:
    text = "HIERARCHY\n" + "".join(pieces)
    with mock.patch.object(braces, "_CHUNK", chunk), mock.patch.object(braces, "MIN_RUN", 2):
        fast, slow = _both(text, depth)
    assert fast == slow


def test_fast_path_stops_at_the_depth_limit_and_reads_stray_braces_in_order() -> None:
    text = "HIERARCHY\n" + "{" * 30 + "}" * 35 + "{}" * 40 + "{" * 12
    fast, slow = _both(text, 10)
    assert fast == slow
    codes = [d.code for d in read(text, limits=Limits(max_depth=10)).diagnostics]
    assert codes == ["SDL208", *["SDL202"] * 5, "SDL202", "SDL202", "SDL208"]


def _chunk_sizes(text: str, max_depth: int = 1000) -> tuple[object, object, list[int]]:
    """``_both`` of ``text``, and the size of each piece the fast path gave ``_chunk``."""
    sizes: list[int] = []
    chunk = braces._chunk

    def recorded(
        tree: object, src: str, base: int, end: int, max_depth: int, strays: braces.Strays
    ) -> tuple[int | None, int | None]:
        sizes.append(end - base)
        return chunk(tree, src, base, end, max_depth, strays)

    with mock.patch.object(braces, "_chunk", recorded):
        fast, slow = _both(text, max_depth)
    return fast, slow, sizes


@pytest.mark.parametrize("line", ["}\n", "} ; }\n{ }\n"])
def test_stray_closing_braces_are_read_without_tokens(monkeypatch: pytest.MonkeyPatch, line: str) -> None:
    """A file of ``}`` lines after HIERARCHY: each one matched the whole rest of the run (twice),
    which made reading it quadratic (6 KB took 0.4 s); now runs of them, empty statements and
    blocks between them are read a step or a run at a time, with no token (the lexer's few are
    fixed)."""
    scanned = counted_scans(monkeypatch)
    counts = []
    for lines in (1_000, 20_000):
        text = "DEFINITION\nHIERARCHY\n" + line * lines
        precise = read(text, limits=Limits(fast_paths=False))
        scanned.clear()
        result = read(text)
        listed = [d.code for d in result.diagnostics].count("SDL202")
        strays = line.count("}") - line.count("{")
        assert listed == strays * lines or (listed > 0.9 * DEFAULT_LIMITS.max_diagnostics and result.unlisted)
        assert result.unlisted == precise.unlisted
        counts.append(len(scanned))
    assert counts[0] == counts[1] < 10


def test_blocks_with_a_stray_brace_a_line_are_read_by_the_arrays() -> None:
    """Blocks with a ``}`` that closes nothing a line: each stray brace ended the run, and the
    next ``MIN_RUN`` braces went a character at a time in Python (~1.5 µs a brace, 1.6 s per
    MB); now a stray brace is one of the run's, and the whole file is a few chunks."""
    line = "{}" * 30 + "}\n"
    text = "HIERARCHY\n" + line * 2_000
    fast, slow, sizes = _chunk_sizes(text)
    assert fast == slow
    doublings = (braces._CHUNK // braces._FIRST_WINDOW).bit_length()
    assert len(sizes) <= doublings + len(text) // (braces._CHUNK - len(line)) + 1


def test_a_brace_that_stops_a_run_early_costs_no_more_than_its_window() -> None:
    """A ``{`` too deep soon after the start of a long run: what is read before it is matched a
    window at a time, not the whole run at each such brace (quadratic in the run's length)."""
    text = "HIERARCHY\n" + "{}" * 40 + "{" * 9 + "}" * 9 + "{}" * 100_000
    fast, slow, sizes = _chunk_sizes(text, max_depth=8)
    assert fast == slow
    assert sizes[0] <= braces._FIRST_WINDOW
    assert sum(sizes) <= 2 * len(text)


def test_a_long_run_is_read_in_windows_that_grow_to_the_chunk() -> None:
    """A run without a problem: each window twice the last up to ``_CHUNK``, all in one call
    (a window that ended the run handed each 256 characters back to the token loop)."""
    text = "HIERARCHY\n" + "{}\n" * 200_000
    fast, slow, sizes = _chunk_sizes(text)
    assert fast == slow
    doublings = (braces._CHUNK // braces._FIRST_WINDOW).bit_length()
    assert len(sizes) <= doublings + len(text) // (braces._CHUNK - 4) + 1


def test_a_step_of_the_hierarchy_looks_at_most_min_run_braces_ahead() -> None:
    match = blocks._STEP.match("}" * 10_000)
    assert match is not None and match.end(1) - match.start(1) == braces.MIN_RUN


def _nodes_text(roots: list[Node]) -> Iterator[str]:
    """The hierarchy's JSON as it was written from node objects before the columns."""

    def string(value: str | None) -> str:
        return "null" if value is None else json.dumps(value, ensure_ascii=False)

    def argument(value: str | float) -> str:
        return string(value) if isinstance(value, str) else repr(float(value))

    stack: list[tuple[Node, str, int]] = [(node, "null", 0) for node in reversed(roots)]
    while stack:
        node, parent, depth = stack.pop()
        own = json.dumps(node.id)
        children = node.children
        yield (
            f'{{"id":{own},"parent":{parent},"depth":{depth},"item_type":{string(node.item_type)},'
            f'"arguments":[{",".join(map(argument, node.arguments))}],"name":{string(node.name)},'
            f'"channels":[{",".join(map(channel_text, node.channels))}],'
            f'"children":[{",".join(json.dumps(c.id) for c in children)}]}}'
        )
        stack.extend((child, own, depth + 1) for child in reversed(children))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from(_PIECES), max_size=30))
def test_the_streamed_hierarchy_is_the_json_of_its_nodes(pieces: list[str]) -> None:
    text = 'DEFINITION\nscalar a = 1;\nHIERARCHY\n{ type "Dag Node" ( top ); channel "X Translate" ( a ); }\n'
    result = read(text + "".join(pieces))
    doc = result.document
    assert isinstance(doc, Document)
    written = to_json(document_model(result))
    expected = "[" + ",".join(_nodes_text(list(doc.hierarchy))) + "]"
    assert f'"hierarchy":{expected},' in written
    model = document_model(result)
    assert [n.id for n in model.hierarchy] == [n.id for n in doc.nodes()]
    if len(model.hierarchy):
        assert model.hierarchy[-1].model_dump_json() == json.dumps(
            json.loads(expected)[-1], separators=(",", ":")
        )


def test_a_placeholder_block_is_a_few_integers() -> None:
    """Memory is deterministic: what the read keeps for ``{}`` blocks, beyond the text."""
    blocks = 300_000
    text = "HIERARCHY\n" + "{}" * blocks + "\n" + "{}\n" * blocks
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        result = read(text)
        kept = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    assert result.document is not None and result.document.hierarchy.node_count == 2 * blocks
    # Four 4-byte columns (and what an array keeps spare as it grows).
    assert kept / (2 * blocks) < 18, kept / (2 * blocks)


def test_a_tower_of_blocks_is_the_same_few_integers_and_reading_it_a_few_more() -> None:
    """Blocks 900 deep: still four integers a block kept, and at the peak of the read a few
    megabytes of the fast path's arrays (a chunk's), not a number of bytes for every block."""
    towers = 600
    text = "HIERARCHY\n" + ("{" * 900 + "}" * 900 + "\n") * towers
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        result = read(text)
        kept, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert result.document is not None and result.document.hierarchy.node_count == 900 * towers
    assert (kept - before) / (900 * towers) < 18, (kept - before) / (900 * towers)
    assert peak - kept < 8 << 20, peak - kept
