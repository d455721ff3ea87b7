"""Channels: base actions, time warps applied last first, axes, broken channels (reference §4)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.sdl.evaluate.channels import Evaluator, channels_in_order
from animsdl.sdl.reading import read

from . import reference
from .conftest import FIXTURES
from .reference import ReferencePath, Vertex

CYLINDER = (FIXTURES / "valid" / "cylinder.sdl").read_bytes()


def channel_values(text: bytes | str, times: list[float]) -> dict[tuple[str, str], list[float] | None]:
    result = read(text)
    assert result.document is not None
    evaluator = Evaluator(result.document)
    values = {}
    for ref in channels_in_order(result.document):
        found = evaluator.channel(ref.channel, np.array(times, dtype=float))
        values[ref.node, ref.channel.name] = None if found is None else found.tolist()
    return values


def test_cylinder_values_of_the_reference() -> None:
    values = channel_values(CYLINDER, [1.0, 15.5, 30.0, 40.0])
    assert values["0", "X Scale"] == [1.0, 2.5, 4.0, 4.0]
    assert values["0.0", "Z Rotate"][1] == 180.0
    path = ReferencePath(
        3, [0, 0, 0, 1, 1, 1], np.array([[0, 0, 0, 1], [3, 3, 3, 1], [-4, 2, -6, 1], [-3, 2, 3, 1.0]])
    )
    at_start, at_thirty = path.at_length(0.0), path.at_length(0.30 * path.length)
    for axis, index in (("X", 0), ("Y", 1), ("Z", 2)):
        translate = values["0", f"{axis} Translate"]
        assert translate[0] == pytest.approx(at_start[index], abs=1e-12)
        assert translate[2] == pytest.approx(at_thirty[index], abs=1e-9 * path.length)


def test_cylinder_timing_runs_from_0_to_30() -> None:
    result = read(CYLINDER)
    assert result.document is not None
    timing = Evaluator(result.document).parameter_curve("param_curve.Timing", np.array([1.0, 30.0]))
    assert timing.tolist() == [0.0, 30.0]


def test_the_identity_warp_changes_nothing() -> None:
    result = read(CYLINDER)
    assert result.document is not None
    evaluator = Evaluator(result.document)
    times = np.linspace(-5, 40, 91)
    (body,) = result.document.hierarchy[0].children[0].channels
    warped = evaluator.channel(body, times)
    plain = evaluator.parameter_curve("param_curve.Z_Rotate", times)
    np.testing.assert_allclose(warped, plain, atol=1e-9)


def _text(curves: dict[str, list[Vertex]], kinds: dict[str, tuple[str, str]], channels: list[str]) -> str:
    parts = ["DEFINITION\n"]
    for name, vertices in curves.items():
        pre, post = kinds[name]
        body = ", ".join(
            f"pv({v.time!r}, {v.value!r}, {v.in_type}, ({v.in_x!r}, {v.in_y!r}), {v.out_type}, ({v.out_x!r}, {v.out_y!r}))"
            for v in vertices
        )
        parts.append(f"parameter_curve {name} ( in = PRE_{pre}, out = POST_{post}, cvs = ( {body} ) );\n")
    parts.append('HIERARCHY\n{ type "Dag Node" ( n );\n')
    names = ["X Translate", "Y Translate", "Z Translate", "X Rotate"]
    parts.extend(f'channel "{names[i]}" ( {action} );\n' for i, action in enumerate(channels))
    parts.append("}\n")
    return "".join(parts)


_finite = dict(allow_nan=False, allow_infinity=False)


@st.composite
def _curve(draw: st.DrawFn) -> list[Vertex]:
    count = draw(st.integers(1, 5))
    time = draw(st.floats(-10, 10, **_finite))
    vertices = []
    for i in range(count):
        time += draw(st.floats(0.5, 10, **_finite)) if i else 0.0
        kind = draw(st.sampled_from(["TAN_FIXED", "TAN_STEP", "TAN_SLOW"]))
        vertices.append(
            Vertex(
                time,
                draw(st.floats(-20, 20, **_finite)),
                kind,
                1.0,
                draw(st.floats(-2, 2, **_finite)),
                kind,
                1.0,
                draw(st.floats(-2, 2, **_finite)),
            )
        )
    return vertices


@settings(max_examples=150)
@given(
    st.lists(_curve(), min_size=3, max_size=3),
    st.lists(
        st.tuples(
            st.sampled_from(["CONSTANT", "LINEAR", "CYCLE", "OSCILLATE", "IDENTITY"]),
            st.sampled_from(["CONSTANT", "LINEAR", "CYCLE", "OSCILLATE", "IDENTITY"]),
        ),
        min_size=3,
        max_size=3,
    ),
    st.lists(st.floats(-40, 40, **_finite), min_size=1, max_size=20),
)
def test_warped_channels_agree_with_composed_references(
    curves: list[list[Vertex]], kinds: list[tuple[str, str]], times: list[float]
) -> None:
    names = ["a", "w1", "w2"]
    curve_map = dict(zip(names, curves, strict=True))
    kind_map = dict(zip(names, kinds, strict=True))
    text = _text(curve_map, kind_map, ["a ( w1 ( w2 ) )", "a ( w1, w2 )", "a ( w2 )", "a"])
    values = channel_values(text, times)

    def ref(name: str, t: float) -> float:
        return reference.parameter_curve(curve_map[name], *kind_map[name], t)

    expected_nested = [ref("a", ref("w1", ref("w2", t))) for t in times]
    nested, listed = values["0", "X Translate"], values["0", "Y Translate"]
    assert nested is not None and listed is not None
    assert nested == listed
    # Each stage rounds a little differently; the tolerance scales with the sizes involved.
    size = max(1.0, max(abs(v) for v in expected_nested))
    np.testing.assert_allclose(nested, expected_nested, rtol=0, atol=1e-9 * size)
    expected_single = [ref("a", ref("w2", t)) for t in times]
    np.testing.assert_allclose(
        values["0", "Z Translate"],
        expected_single,
        rtol=0,
        atol=1e-9 * max(1.0, max(abs(v) for v in expected_single)),
    )


def test_a_broken_channel_is_null_and_the_others_are_sampled() -> None:
    text = (FIXTURES / "invalid" / "several-independent-mistakes.sdl").read_text()
    result = read(text)
    assert result.document is not None
    evaluator = Evaluator(result.document)
    refs = {r.channel.name: r.channel for r in channels_in_order(result.document)}
    assert evaluator.channel(refs["X Translate"], np.array([1.0])) is None
    assert refs["X Translate"].errors == {"SDL322", "SDL410"}
    assert refs["Y Translate"].errors == {"SDL341"}
    assert refs["Z Translate"].errors == {"SDL201"}


def test_scalar_channels_and_scalar_warps() -> None:
    text = "DEFINITION\nscalar h = 2.5;\nscalar frozen = 5;\nparameter_curve a ( in = PRE_LINEAR, out = POST_LINEAR, cvs = ( pv(0, 0, TAN_LINEAR, (1, 1), TAN_LINEAR, (1, 1)) ) );\n"
    text += 'HIERARCHY\n{ type "Dag Node" (); channel "X Translate" ( h ); channel "Y Translate" ( a ( frozen ) ); }\n'
    values = channel_values(text, [0.0, 3.0])
    assert values["0", "X Translate"] == [2.5, 2.5]
    assert values["0", "Y Translate"] == [5.0, 5.0]


def test_ik_channels_come_first() -> None:
    result = read((FIXTURES / "valid" / "ik-handles.sdl").read_bytes())
    assert result.document is not None
    assert [(r.node, r.name, r.item_type) for r in channels_in_order(result.document)] == [
        ("ik.0", "h", "IK Handle"),
        ("ik.1", "h2", "IK Handle"),
    ]


def test_motion_path_with_no_warp_takes_the_frame_as_percentage() -> None:
    text = (FIXTURES / "valid" / "motion-path-and-warps.sdl").read_text()
    values = channel_values(text, [0.0, 50.0, 100.0, 150.0])
    path = ReferencePath(
        3, [0, 0, 0, 1, 1, 1], np.array([[0, 0, 0, 1], [1, 2, 0, 1], [3, 2, 0, 1], [4, 0, 0, 1.0]])
    )
    expected = [path.at_length(p / 100 * path.length)[0] for p in (0, 50, 100)]
    # The path's out is POST_LINEAR: 150 % is half a length on along the end tangent.
    tangent = path.tangent(1.0)
    expected.append(4.0 + 0.5 * path.length * tangent[0] / np.linalg.norm(tangent))
    np.testing.assert_allclose(values["0", "X Rotate"], expected, atol=1e-9 * path.length)
