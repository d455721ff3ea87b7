"""The JSON documents: field names of the contract, the flat hierarchy, what it costs, undefined values."""

from __future__ import annotations

import functools
import json
import math
import shutil
import subprocess
import tracemalloc
from collections.abc import Sequence

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

from animsdl.documents import (
    DiagnosticModel,
    DocumentModel,
    Position,
    Range,
    RelatedLocation,
    Written,
    diagnostic_models,
    document_model,
    to_json,
    validation_report,
)
from animsdl.documents import text as written_text
from animsdl.sdl.diagnostics import SourceMap
from animsdl.sdl.model import ParameterCurve, Reference
from animsdl.sdl.offsets import make_span, span_end, span_start
from animsdl.sdl.reading import DEFAULT_LIMITS, Limits, read
from animsdl.sdl.slopes import FEW_PAIRS
from bench.sdlgen import generate

from .conftest import FIXTURES


def test_vertex_fields_and_keyword_spelling() -> None:
    model = document_model(read((FIXTURES / "valid" / "nicknames-pc-pv.sdl").read_bytes(), "n.sdl"))
    data = json.loads(to_json(model))
    (action,) = data["actions"]
    assert (action["kind"], action["pre"], action["post"]) == ("parameter_curve", "PRE_LINEAR", "POST_CYCLE")
    vertex = action["vertices"][1]
    assert set(vertex) == {"time", "value", "in", "out", "name"} and vertex["name"] is None
    assert set(vertex["in"]) == {"type", "x", "y", "slope"}
    assert vertex["out"]["type"] == "TAN_INOUT"


_ODD_NUMBERS = st.sampled_from([0.0, -0.0, 1.0, -2.5, 1e-320, 1e300, -1e300, 7.5e-6, math.nan, math.inf])


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(*[_ODD_NUMBERS | st.floats()] * 6, *[st.integers(-1, 7)] * 2), max_size=FEW_PAIRS),
    st.lists(st.tuples(st.integers(0, FEW_PAIRS), st.sampled_from(["k0", "a.b", "\u00e9"])), max_size=3),
)
def test_a_few_vertices_are_written_as_the_columns_write_them(
    rows: list[tuple[float | int, ...]], named: list[tuple[int, str]]
) -> None:
    """A curve of a few vertices is written from its rows as Python floats, its slopes by
    ``slope``: the same text as a column at a time with the core's slopes, vertical, flat,
    not finite and negative zero tangents too."""
    numbers = np.array([row[:6] for row in rows], dtype=np.float64).reshape(-1, 6)
    words = np.array([row[6:] for row in rows], dtype=np.int8).reshape(-1, 2)
    curve = ParameterCurve("c", make_span(0, 1), make_span(0, 1), numbers=numbers, words=words)
    curve.references = tuple(Reference(index, name, make_span(0, 1)) for index, name in named)
    assert list(written_text._few_vertex_texts(curve)) == list(written_text._vertex_columns_texts(curve))


def test_channel_warps_are_flattened_in_document_order() -> None:
    model = document_model(read((FIXTURES / "valid" / "motion-path-and-warps.sdl").read_bytes()))
    data = json.loads(to_json(model))
    channels = {c["channel"]: c["action"] for c in data["hierarchy"][0]["channels"]}
    assert channels["Y Translate"] == {
        "name": "mp",
        "axis": "Y",
        "warps": [{"name": "timing", "axis": None}, {"name": "w1", "axis": None}],
    }
    assert [w["name"] for w in channels["Z Translate"]["warps"]] == ["timing", "w1", "w2"]
    assert [w["name"] for w in channels["Z Rotate"]["warps"]] == ["w1", "w2"]
    assert channels["X Rotate"] == {"name": "mp", "axis": "X", "warps": []}


def test_nested_and_listed_warps_give_the_same_channel() -> None:
    text = (
        "DEFINITION\nscalar a = 1;\nscalar b = 2;\nscalar c = 3;\nscalar d = 4;\nHIERARCHY\n"
        '{ type "Dag Node" (); channel "X Translate" ( a ( b ( c ), d ) ); channel "Y Translate" ( a ( b, c, d ) ); }\n'
    )
    (node,) = json.loads(to_json(document_model(read(text))))["hierarchy"]
    nested, listed = (c["action"] for c in node["channels"])
    assert nested == listed and [w["name"] for w in nested["warps"]] == ["b", "c", "d"]


def test_hierarchy_is_flat_in_document_order_with_parents_depths_and_children() -> None:
    text = generate(300_000, depth=30)
    result = read(text, "scene.sdl")
    data = json.loads(to_json(document_model(result)))
    nodes = data["hierarchy"]
    assert result.document is not None
    assert [n["id"] for n in nodes] == [n.id for n in result.document.nodes()]
    assert set(nodes[0]) == {
        "id",
        "parent",
        "depth",
        "item_type",
        "arguments",
        "name",
        "channels",
        "children",
    }
    by_id = {n["id"]: n for n in nodes}
    for node in nodes:
        parent = by_id.get(node["parent"]) if node["parent"] is not None else None
        assert node["depth"] == (0 if parent is None else parent["depth"] + 1)
        assert parent is None or node["id"] in parent["children"]
        assert node["children"] == [n["id"] for n in nodes if n["parent"] == node["id"]]
        assert node["depth"] == node["id"].count(".")
    assert max(n["depth"] for n in nodes) >= 5 and sum(n["parent"] is None for n in nodes) > 1


def test_ik_channels_have_the_same_shape_as_node_channels() -> None:
    model = document_model(read((FIXTURES / "invalid" / "ik-manual.sdl").read_bytes()))
    data = json.loads(to_json(model))
    channel = data["ik"][0]["channels"][0]
    assert channel == {
        "channel": channel["channel"],
        "action": {"name": "ik_handle.X_Translate", "axis": None, "warps": []},
        "errors": channel["errors"],
    }


def test_broken_values_are_null_not_nan() -> None:
    text = "DEFINITION\nparameter_curve a ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( pv(1, 1/0, TAN_FLAT, (1, 0), TAN_FLAT, (1, 0)) ) );\n"
    data = json.loads(to_json(document_model(read(text))))
    assert data["actions"][0]["vertices"][0]["value"] is None
    assert data["actions"][0]["errors"] == ["SDL341"]


def _documents() -> list[tuple[str, DocumentModel]]:
    files = sorted((FIXTURES / "valid").glob("*.sdl")) + sorted((FIXTURES / "invalid").glob("*.sdl"))
    found = [(p.name, document_model(read(p.read_bytes(), p.name))) for p in files]
    return [*found, ("generated", document_model(read(generate(200_000, depth=12), "generated.sdl")))]


def test_written_lists_give_what_their_models_give() -> None:
    """Each item written straight from the core is its model's JSON (the same text, since no
    number here is one that pydantic spells differently from ``repr``, as ``1e-05``), and the
    whole document, compact or indented, is what pydantic gives once every list is read back."""
    for name, model in _documents():
        # A curve's CVs and a parameter curve's vertices are written inside its text.
        lists: list[Sequence[BaseModel]] = [model.hierarchy, *(h.channels for h in model.ik)]
        lists += [model.curves, model.actions, model.triples, model.skipped]
        for written in lists:
            if not isinstance(written, Written):  # a file with no document at all
                assert written == [] and model.hierarchy == [], name
                continue
            for index, text in enumerate(written.texts()):
                assert written[index].model_dump_json(by_alias=True) == text, (name, index)
        for indent in (None, 2):
            assert to_json(model, indent=indent) == model.model_dump_json(by_alias=True, indent=indent), name


def test_odd_strings_and_numbers_are_written_as_their_models_write_them() -> None:
    text = (
        "DEFINITION\n"
        "parameter_curve a ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( "
        "pv(1, 0.000075, TAN_WRONG, (1, 0), TAN_FLAT, (1e-7, 0)) ) );\n"
        "HIERARCHY\n"
        '{ type "Dag Node" ( "\u00e9 \\"quoted\\" back\\\\slash\ttab" ); channel "Weird Ch\u00e4nnel" ( a ( b ) );\n'
        '  { type "Surface CV" ( 1/0, 2e-6 ); channel "X Position" ( a [X] ); } }\n'
    )
    model = document_model(read(text))
    data = json.loads(to_json(model))
    assert data == json.loads(model.model_dump_json(by_alias=True))
    top, cv = data["hierarchy"]
    assert top["name"] == '\u00e9 "quoted" back\\slash\ttab'
    assert top["channels"][0]["channel"] == "Weird Ch\u00e4nnel"
    assert top["channels"][0]["errors"] == ["SDL302", "SDL322"]
    assert cv["arguments"] == [None, 2e-6]
    vertex = data["actions"][0]["vertices"][0]
    assert (vertex["value"], vertex["in"]["type"], vertex["out"]["x"]) == (0.000075, None, 1e-7)


def test_documents_read_back_into_the_same_model() -> None:
    for name, model in _documents():
        again = DocumentModel.model_validate_json(to_json(model))
        assert again == model, name
        assert to_json(again) == to_json(model), name


def _nesting(value: object) -> int:
    """How deeply ``value`` nests (a scalar is 0), without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, dict):
            item = list(item.values())
        if isinstance(item, list):
            deepest = max(deepest, level + 1)
            stack.extend((v, level + 1) for v in item)
    return deepest


#: Read with JavaScript's JSON.parse: the deepest node's depth and its channel's warps.
_NODE_READER = """
const doc = JSON.parse(require("fs").readFileSync(0, "utf8"));
const deepest = doc.hierarchy[doc.hierarchy.length - 1];
console.log(JSON.stringify([doc.hierarchy.length, deepest.depth, deepest.channels[0].action.warps.length]));
"""


def _at_the_depth_limit(depth: int, warps: int) -> str:
    """A hierarchy ``depth`` blocks deep whose deepest block has a chain of ``warps`` warps."""
    curve = (
        "parameter_curve w ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( "
        "parameter_vertex(0, 0, TAN_LINEAR, (-1, -1), TAN_LINEAR, (1, 1)), "
        "parameter_vertex(10, 10, TAN_LINEAR, (-1, -1), TAN_LINEAR, (1, 1)) ) );\n"
    )
    chain = "w(" * warps + "w" + ")" * warps
    return (
        f"DEFINITION\n{curve}HIERARCHY\n"
        + '{ type "Dag Node" ();\n' * (depth - 1)
        + f'{{ type "Dag Node" (); channel "X Translate" ( {chain} );\n'
        + "}" * depth
        + "\n"
    )


def test_a_document_at_the_depth_limit_is_read_by_every_standard_reader() -> None:
    """1,000 nested blocks and a chain of 1,000 actions (the deepest the limit lets through)
    make a document a few levels deep: json.loads, pydantic and JSON.parse all read it."""
    limit = DEFAULT_LIMITS.max_depth
    assert limit == 1000
    assert "SDL208" in {d.code for d in read(_at_the_depth_limit(limit + 1, limit - 1)).diagnostics}
    assert "SDL208" in {d.code for d in read(_at_the_depth_limit(limit, limit)).diagnostics}
    result = read(_at_the_depth_limit(limit, limit - 1))
    assert result.diagnostics == []
    text = to_json(document_model(result))

    data = json.loads(text)  # at the interpreter's own recursion limit
    assert _nesting(data) <= 8
    deepest = data["hierarchy"][-1]
    assert (len(data["hierarchy"]), deepest["depth"], deepest["id"]) == (
        limit,
        limit - 1,
        ".".join(["0"] * limit),
    )
    assert len(deepest["channels"][0]["action"]["warps"]) == limit - 1

    model = DocumentModel.model_validate_json(text)
    assert model.hierarchy[-1].depth == limit - 1
    assert len(model.hierarchy[-1].channels[0].action.warps) == limit - 1

    node = shutil.which("node")
    if node is None:
        pytest.fail("node is missing: every machine of this project has Node.js (apt-get install nodejs)")
    done = subprocess.run([node, "-e", _NODE_READER], input=text, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == [limit, limit - 1, limit - 1]


def test_the_hierarchy_costs_its_json_text_and_no_object_per_node() -> None:
    """Empty blocks are the most a file can say in the fewest bytes (3 per node); the model
    holds their JSON text, not a pydantic object (hundreds of bytes) for each."""
    data = ("HIERARCHY\n" + "{}\n" * 30_000).encode()
    result = read(data)
    tracemalloc.start()
    try:
        before, _ = tracemalloc.get_traced_memory()
        model = document_model(result)
        held, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    text = to_json(model)
    assert len(model.hierarchy) == 30_000
    assert held - before < 1.25 * len(text)


def test_a_generated_scene_costs_at_most_twenty_times_the_file() -> None:
    """Reading, the document model and its JSON together, at their peak."""
    data = generate(4_000_000).encode()
    tracemalloc.start()
    try:
        text = to_json(document_model(read(data, "scene.sdl")))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(text) < 3 * len(data)
    assert peak < 20 * len(data)


def test_report_summary_and_validity() -> None:
    results = [
        read((FIXTURES / "invalid" / "ik-manual.sdl").read_bytes(), "a"),
        read(b"HIERARCHY\n{ }\n", "b"),
    ]
    report = validation_report(results)
    assert report.valid is False
    assert [f.valid for f in report.files] == [False, True]
    assert report.fails("error") and report.fails("warning") and not report.fails("never")


def _placed(source: SourceMap, start: int, end: int) -> Range:
    first, last = source.position(start), source.position(end)
    return Range(
        start=Position(line=first.line, column=first.column, offset=first.offset),
        end=Position(line=last.line, column=last.column, offset=last.offset),
    )


def test_diagnostic_models_are_those_pydantic_validates() -> None:
    """The models are made without pydantic's field walk: each must be the model pydantic
    validates from the same values, down to its fields set and its private template."""
    checked = 0
    for path in sorted((FIXTURES / "invalid").glob("*.sdl")):
        result = read(path.read_bytes(), path.name)
        source = result.source
        for d, model in zip(result.diagnostics, diagnostic_models(result.diagnostics, source), strict=True):
            placed = functools.partial(_placed, source)
            expected = DiagnosticModel(
                code=d.code,
                severity=d.severity.value,
                message=d.message,
                range=placed(d.start, d.end),
                hint=d.hint,
                related=[RelatedLocation(message=r.message, range=placed(r.start, r.end)) for r in d.related],
                where=d.where,
                url=f"/rules/{d.code}",
            )
            assert model == expected and repr(model) == repr(expected), path.name
            assert model.model_dump_json() == expected.model_dump_json()
            assert model.model_fields_set == expected.model_fields_set
            assert model.range.model_fields_set == expected.range.model_fields_set
            assert model._template == (d.variant, d.arguments)
            assert model.model_copy(deep=True) == expected
            checked += 1
    assert checked > 100


def test_skipped_declarations_keep_their_text() -> None:
    model = document_model(read((FIXTURES / "valid" / "skipped-declarations.sdl").read_bytes()))
    (skipped,) = model.skipped
    assert (skipped.keyword, skipped.name) == ("shader", "Default")
    assert skipped.text == "shader Default ( model = lambert, color = (1.0, 0.5, 0.25) )"
    assert skipped.range.start.line == 2


def test_skipped_declarations_are_placed_as_their_diagnostics_are() -> None:
    """Their ranges are found a block at a time: each is the position of its span's ends."""
    text = "DEFINITION\r\n" + "".join(f"x{n} y;\r" if n % 3 else f"/* é */ z{n};\n" for n in range(9000))
    result = read(text, "s.sdl")
    assert result.document is not None
    model = document_model(result)
    assert len(model.skipped) == len(result.document.skipped) == 9000
    for index in (0, 1, 2, 4095, 4096, 4097, 8999):
        skipped, core = model.skipped[index], result.document.skipped[index]
        start, end = span_start(core.span), span_end(core.span)
        assert skipped.text == text[start:end] and skipped.name == core.name
        for at, offset in ((skipped.range.start, start), (skipped.range.end, end)):
            position = result.source.position(offset)
            assert (at.line, at.column, at.offset) == (position.line, position.column, position.offset)


def test_summary_counts_every_diagnostic_past_the_listing_limit_by_severity() -> None:
    """Service §1: the summary counts every diagnostic of the file, listed or not."""
    lines = ["scalar e{0} = ;", "scalar w{0} = 1 * x{0};", "light l{0} (1);"]
    text = "DEFINITION\n" + "".join(line.format(i) + "\n" for i in range(40) for line in lines)
    listed = read(text, "many.sdl", Limits(max_diagnostics=7))
    everything = read(text, "many.sdl", Limits(max_diagnostics=10_000))
    assert len(listed.diagnostics) == 8 and listed.diagnostics[-1].code == "SDL209"
    expected = {"error": 0, "warning": 0, "info": 0}
    for d in everything.diagnostics:
        expected[d.severity.value] += 1
    report = validation_report([listed])
    summary = report.files[0].summary
    # Only the closing SDL209 is not a diagnostic of the file itself: it is one info more.
    assert (summary.errors, summary.warnings, summary.infos) == (
        expected["error"],
        expected["warning"],
        expected["info"] + 1,
    )
    assert summary.errors == 80 and document_model(listed).summary == summary


def test_errors_past_the_limit_make_the_file_invalid() -> None:
    text = "DEFINITION\n" + "".join(f"light l{i} (1);\n" for i in range(5)) + "scalar e = ;\n"
    result = read(text, "late.sdl", Limits(max_diagnostics=3))
    assert not any(d.is_error for d in result.diagnostics)
    assert result.valid is False and validation_report([result]).valid is False
