"""The JSON documents: field names of the contract, deep nesting, undefined values."""

from __future__ import annotations

import json
import sys

from animsdl.documents import document_model, to_json, validation_report
from animsdl.documents.encode import _encode
from animsdl.sdl.reading import Limits, read

from .conftest import FIXTURES


def test_vertex_fields_and_keyword_spelling() -> None:
    model = document_model(read((FIXTURES / "valid" / "nicknames-pc-pv.sdl").read_bytes(), "n.sdl"))
    data = json.loads(to_json(model))
    (action,) = data["actions"]
    assert (action["kind"], action["pre"], action["post"]) == ("parameter_curve", "PRE_LINEAR", "POST_CYCLE")
    vertex = action["vertices"][1]
    assert set(vertex) == {"time", "value", "in", "out"}
    assert set(vertex["in"]) == {"type", "x", "y", "slope"}
    assert vertex["out"]["type"] == "TAN_INOUT"


def test_channel_actions_nest_their_warps() -> None:
    model = document_model(read((FIXTURES / "valid" / "motion-path-and-warps.sdl").read_bytes()))
    data = json.loads(to_json(model))
    channels = {c["channel"]: c["action"] for c in data["hierarchy"][0]["channels"]}
    assert channels["Y Translate"] == {
        "name": "mp",
        "axis": "Y",
        "warps": [{"name": "timing", "axis": None, "warps": [{"name": "w1", "axis": None, "warps": []}]}],
    }
    assert [w["name"] for w in channels["Z Translate"]["warps"]] == ["timing", "w1", "w2"]


def test_broken_values_are_null_not_nan() -> None:
    text = "DEFINITION\nparameter_curve a ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( pv(1, 1/0, TAN_FLAT, (1, 0), TAN_FLAT, (1, 0)) ) );\n"
    data = json.loads(to_json(document_model(read(text))))
    assert data["actions"][0]["vertices"][0]["value"] is None
    assert data["actions"][0]["errors"] == ["SDL341"]


def test_iterative_encoder_agrees_with_pydantic() -> None:
    for path in sorted((FIXTURES / "valid").glob("*.sdl")):
        model = document_model(read(path.read_bytes(), path.name))
        assert json.loads(_encode(model)) == json.loads(model.model_dump_json(by_alias=True)), path.name


def test_hierarchies_deeper_than_pydantic_serializes() -> None:
    depth = 900
    text = (
        "DEFINITION\nscalar s = 1;\nHIERARCHY\n"
        + '{ type "Dag Node" (); channel "X Translate" ( s );\n' * depth
        + "}" * depth
    )
    encoded = to_json(document_model(read(text)))
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(10_000)  # only for json.loads, which decodes recursively
    try:
        data = json.loads(encoded)
    finally:
        sys.setrecursionlimit(limit)
    node, level = data["hierarchy"][0], 1
    while node["children"]:
        node, level = node["children"][0], level + 1
    assert level == depth and node["id"] == ".".join(["0"] * depth)


def test_report_summary_and_validity() -> None:
    results = [
        read((FIXTURES / "invalid" / "ik-manual.sdl").read_bytes(), "a"),
        read(b"HIERARCHY\n{ }\n", "b"),
    ]
    report = validation_report(results)
    assert report.valid is False
    assert [f.valid for f in report.files] == [False, True]
    assert report.fails("error") and report.fails("warning") and not report.fails("never")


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


def test_skipped_declarations_keep_their_text() -> None:
    model = document_model(read((FIXTURES / "valid" / "skipped-declarations.sdl").read_bytes()))
    (skipped,) = model.skipped
    assert (skipped.keyword, skipped.name) == ("shader", "Default")
    assert skipped.text == "shader Default ( model = lambert, color = (1.0, 0.5, 0.25) )"
    assert skipped.range.start.line == 2
