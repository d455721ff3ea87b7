"""Vertices and CVs declared with a name and used by name in cvs lists (``sdl/checks/items.py``)."""

from __future__ import annotations

import json

from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.documents import document_model, to_json
from animsdl.render.samples import samples_json
from animsdl.sdl.batch import Source, read_batch
from animsdl.sdl.reading import Result, read
from animsdl.sdl.sampling import SampleRequest, prepare

from .conftest import FIXTURES

#: The manual's CV page and parameter_vertex page, as the language reference §3.5 quotes them.
MANUAL = """DEFINITION
cv u0 ((-1, 0, 0), 1);
cv u1 (( 0, 0, 0), 1);
parameter_vertex k1 ( 1, 0, TAN_FIXED, (-1, -1), TAN_LINEAR, (1, 1) );
pv k2 ( 11, 10, TAN_LINEAR, (-1, -1), TAN_FIXED, (1, 1) );
parameter_curve a.X_Translate ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( k1, k2 ) );
curve c ( degree = 1, knots = (0, 1), cvs = ( u0, u1 ) );
motion_curve m ( c, in = PRE_CONSTANT, out = POST_CONSTANT );
HIERARCHY
{ type "Dag Node" ( a ); channel "X Translate" ( a.X_Translate ); channel "Y Translate" ( m [X] ); }
"""


def _samples(result: Result, request: SampleRequest | None = None) -> dict[str, object]:
    run = prepare(result, request or SampleRequest())
    samples: dict[str, object] = json.loads("".join(samples_json(run, result.source)))
    del samples["diagnostics"]
    return samples


def test_the_manuals_named_cvs_and_vertices_read_as_written_in_place() -> None:
    named = read(MANUAL, "manual.sdl")
    assert [d.code for d in named.diagnostics] == []
    in_place = MANUAL.replace(
        "cvs = ( k1, k2 )",
        "cvs = ( pv(1, 0, TAN_FIXED, (-1, -1), TAN_LINEAR, (1, 1)), "
        "pv(11, 10, TAN_LINEAR, (-1, -1), TAN_FIXED, (1, 1)) )",
    )
    in_place = in_place.replace("cvs = ( u0, u1 )", "cvs = ( cv((-1, 0, 0), 1), cv((0, 0, 0), 1) )")
    assert _samples(named) == _samples(read(in_place, "manual.sdl"))
    values = _samples(named, SampleRequest(times=(1.0, 6.0, 11.0)))["channels"]
    assert values[0]["values"] == [0.0, 5.0, 10.0]


def test_the_document_model_lists_named_items_resolved_with_their_names() -> None:
    data = json.loads(to_json(document_model(read(MANUAL, "manual.sdl"))))
    (curve,) = data["curves"]
    assert curve["cvs"] == [
        {"x": -1.0, "y": 0.0, "z": 0.0, "w": 1.0, "name": "u0"},
        {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0, "name": "u1"},
    ]
    vertices = data["actions"][0]["vertices"]
    assert [(v["time"], v["value"], v["name"]) for v in vertices] == [(1.0, 0.0, "k1"), (11.0, 10.0, "k2")]
    assert vertices[0]["in"] == {"type": "TAN_FIXED", "x": -1.0, "y": -1.0, "slope": 1.0}


def test_a_check_of_a_named_vertex_points_at_its_declaration() -> None:
    text = MANUAL.replace("TAN_FIXED, (-1, -1), TAN_LINEAR", "TAN_FIXED, (0, 0), TAN_LINEAR")
    result = read(text, "manual.sdl")
    (zero,) = result.diagnostics
    assert zero.code == "SDL323" and zero.where == "action:a.X_Translate"
    assert text[zero.start : zero.end] == "(0, 0)" and result.source.position(zero.start).line == 4


def test_a_syntax_error_in_a_named_vertex_reaches_every_curve_using_it() -> None:
    text = MANUAL.replace("TAN_FIXED, (-1, -1), TAN_LINEAR", "TAN_FIKED, (-1, -1), TAN_LINEAR")
    result = read(text, "manual.sdl")
    (unknown,) = result.diagnostics
    assert unknown.code == "SDL322" and unknown.where == "parameter_vertex:k1"
    assert result.document is not None
    assert "SDL322" in result.document.declarations["a.X_Translate"].errors
    assert _samples(result)["channels"][0]["values"] is None


def test_a_misspelled_literal_keyword_is_not_taken_for_a_name() -> None:
    text = MANUAL.replace(
        "cvs = ( k1, k2 )", "cvs = ( k1, pvv(11, 10, TAN_LINEAR, (-1, -1), TAN_FIXED, (1, 1)) )"
    )
    codes = [(d.code, d.message) for d in read(text, "manual.sdl").diagnostics]
    assert codes == [
        ("SDL420", "'k2' (kind 'parameter_vertex') is declared but used by no cvs list"),
        ("SDL201", "expected 'parameter_vertex' (or 'pv'), or the name of one, found 'pvv'"),
    ]


def test_items_of_an_included_file_are_used_by_name() -> None:
    folder = FIXTURES / "valid" / "named-items-included"
    results = read_batch([Source(p.name, p.read_bytes()) for p in sorted(folder.glob("*.sdl"))])
    scene = next(r for r in results if r.path == "scene.sdl")
    assert scene.valid and [d.code for d in scene.diagnostics] == []
    values = _samples(scene, SampleRequest(times=(1.0, 30.0)))["channels"][0]["values"]
    assert values == [0.0, 10.0]


# -- the same file written with literals or with names samples the same, bit for bit ----------

_NUMBER = st.integers(-40, 40).map(lambda n: n / 4)
_TANGENT = st.sampled_from(["TAN_SMOOTH", "TAN_LINEAR", "TAN_FLAT", "TAN_STEP", "TAN_FIXED", "TAN_SLOW"])


@st.composite
def _vertices(draw: st.DrawFn) -> list[str]:
    count = draw(st.integers(1, 6))
    times = sorted(draw(st.sets(st.integers(-20, 60), min_size=count, max_size=count)))
    return [
        f"{t}, {draw(_NUMBER)}, {draw(_TANGENT)}, (1, {draw(_NUMBER)}), {draw(_TANGENT)}, (1, {draw(_NUMBER)})"
        for t in times
    ]


@st.composite
def _files(draw: st.DrawFn) -> tuple[str, str]:
    """A file with literals and the same file with some items named (declared before use)."""
    literal: list[str] = ["DEFINITION\n"]
    named: list[str] = ["DEFINITION\n"]
    channels: list[str] = []
    for c in range(draw(st.integers(1, 3))):
        items_literal, items_named = [], []
        for v, arguments in enumerate(draw(_vertices())):
            items_literal.append(f"pv({arguments})")
            if draw(st.booleans()):
                named.append(
                    f"{draw(st.sampled_from(['pv', 'parameter_vertex']))} k{c}_{v} ( {arguments} );\n"
                )
                items_named.append(f"k{c}_{v}")
            else:
                items_named.append(f"parameter_vertex({arguments})")
        extrapolation = draw(st.sampled_from(["CONSTANT", "LINEAR", "CYCLE", "OSCILLATE"]))
        head = f"parameter_curve p{c} ( in = PRE_{extrapolation}, out = POST_CONSTANT, cvs = ( "
        literal.append(head + ", ".join(items_literal) + " ) );\n")
        named.append(head + ", ".join(items_named) + " ) );\n")
        channels.append(f'channel "{["X", "Y", "Z"][c]} Translate" ( p{c} );')
    weights = st.sampled_from([1, 2, 0.5])
    cvs = [f"({draw(_NUMBER)}, {draw(_NUMBER)}, {draw(_NUMBER)}), {draw(weights)}" for _ in range(4)]
    named_cvs = []
    for i, cv in enumerate(cvs):
        if draw(st.booleans()):
            named.append(f"cv u{i} ( {cv} );\n")
            named_cvs.append(f"u{i}")
        else:
            named_cvs.append(f"cv({cv})")
    curve = "curve c ( degree = 3, knots = (0, 0, 0, 1, 1, 1), cvs = ( {} ) );\n"
    literal.append(curve.format(", ".join(f"cv({cv})" for cv in cvs)))
    named.append(curve.format(", ".join(named_cvs)))
    tail = "motion_curve m ( c, in = PRE_CONSTANT, out = POST_CONSTANT );\nHIERARCHY\n"
    tail += '{ type "Dag Node" ( n ); ' + " ".join(channels) + ' channel "X Scale" ( m [Y] ( p0 ) ); }\n'
    return "".join(literal) + tail, "".join(named) + tail


@settings(max_examples=150, deadline=None)
@given(_files())
def test_named_items_sample_exactly_as_the_same_items_written_in_place(files: tuple[str, str]) -> None:
    literal, named = (read(text, "f.sdl") for text in files)
    request = SampleRequest(start=-30, end=70, step=0.25)
    assert _samples(named, request) == _samples(literal, request)
    codes = sorted(d.code for d in literal.diagnostics)
    assert sorted(d.code for d in named.diagnostics) == codes
