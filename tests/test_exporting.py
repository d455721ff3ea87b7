"""The export plan in the core (``sdl.exporting``): tracks that carry a curve exactly, Euler
rotations as quaternions, the sampled rotations' tolerance, glTF's samplers and the matching
onto a model's tree."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.sdl.evaluate.hermite import CurveEvaluator
from animsdl.sdl.exporting import ExportError, ModelTree, NoRoot, gltf_animation, match, plan
from animsdl.sdl.exporting.rotation import (
    euler_from_quaternion,
    quaternions,
    rotation_angle,
    sample,
    slerp_at,
)
from animsdl.sdl.exporting.tracks import SEAM, Track, merge, of_curve
from animsdl.sdl.model import ParameterCurve
from animsdl.sdl.reading import Result, read

from .conftest import FIXTURES


def _read(text: str) -> Result:
    result = read(text, "t.sdl")
    assert result.valid, [d.code for d in result.diagnostics]
    return result


def _curve(text: str, name: str) -> ParameterCurve:
    document = _read(text).document
    assert document is not None
    found = document.find(name)
    assert isinstance(found, ParameterCurve)
    return found


_EXTRAPOLATIONS = ("CONSTANT", "LINEAR", "CYCLE", "OSCILLATE", "IDENTITY")


def _file(pre: str, post: str, middle: str = "TAN_SMOOTH") -> str:
    return f"""DEFINITION
parameter_curve p ( in = PRE_{pre}, out = POST_{post}, cvs = (
  pv(2, 1, TAN_SMOOTH, (1, 0.5), TAN_SMOOTH, (1, 0.5)),
  pv(5, 4, {middle}, (1, -2), {middle}, (1, -2)),
  pv(6.5, 0, TAN_SMOOTH, (1, 3), TAN_SMOOTH, (1, 3)) ) );
HIERARCHY
{{ type "Dag Node" ( a ); channel "X Translate" ( p ); }}
"""


@pytest.mark.parametrize("pre", _EXTRAPOLATIONS)
@pytest.mark.parametrize("post", _EXTRAPOLATIONS)
def test_a_curve_is_carried_exactly_with_its_extrapolation_unrolled(pre: str, post: str) -> None:
    curve = _curve(_file(pre, post), "p")
    track = of_curve(curve, -20.0, 31.0)
    times = np.linspace(-20, 31, 5001)
    # Off the keys (a CYCLE seam or a step is a jump: at the key itself the right value holds),
    # and off the moment the first seam is held (``SEAM``).
    times = times[~np.isin(times, track.times)]
    if track.seams:
        times = times[(times <= 6.5) | (times >= 6.5 + SEAM)]
    assert np.max(np.abs(track(times) - CurveEvaluator(curve)(times))) < 1e-9


@pytest.mark.parametrize("pre", _EXTRAPOLATIONS)
@pytest.mark.parametrize("post", _EXTRAPOLATIONS)
def test_a_single_vertex_is_carried_with_its_extrapolation(pre: str, post: str) -> None:
    text = f"""DEFINITION
parameter_curve p ( in = PRE_{pre}, out = POST_{post}, cvs = ( pv(0.5, 2, TAN_SMOOTH, (1, 0.25), TAN_SMOOTH, (1, 0.25)) ) );
HIERARCHY
{{ type "Dag Node" ( a ); channel "X Translate" ( p ); }}
"""
    curve = _curve(text, "p")
    times = np.linspace(-3, 9, 1201)
    assert np.max(np.abs(of_curve(curve, -3.0, 9.0)(times) - CurveEvaluator(curve)(times))) < 1e-12


def test_a_stepped_vertex_is_a_jump_held_to_the_next() -> None:
    curve = _curve(_file("CONSTANT", "CYCLE", "TAN_STEP"), "p")
    track = of_curve(curve, 0.0, 20.0)
    assert np.any(track.left != track.values)
    # At the last vertex time the reference has the last value, the next cycle's first only
    # after it: the track holds the last value SEAM frames longer, and says so.
    assert track.seams == 1
    times = np.linspace(0, 20, 2001)
    times = times[(times <= 6.5) | (times >= 6.5 + SEAM)]
    assert np.max(np.abs(track(times) - CurveEvaluator(curve)(times))) < 1e-9


def test_tracks_merged_on_the_union_of_their_times_are_the_same_cubics() -> None:
    a = of_curve(_curve(_file("CONSTANT", "LINEAR"), "p"), 0.0, 10.0)
    b = of_curve(_curve(_file("OSCILLATE", "CONSTANT"), "p"), 0.0, 10.0)
    keys = merge([a, b])
    for column, track in enumerate((a, b)):
        split = Track(
            keys.times,
            keys.values[:, column],
            keys.left[:, column],
            keys.in_slopes[:, column],
            keys.out_slopes[:, column],
        )
        times = np.linspace(-1, 11, 999)
        assert np.max(np.abs(split(times) - track(times))) < 1e-12


def _rotation_matrix(degrees: np.ndarray) -> np.ndarray:
    """``Rz · Ry · Rx`` from the elementary matrices (X turns first)."""
    x, y, z = np.radians(degrees)
    rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
    ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
    rz = np.array([[np.cos(z), -np.sin(z), 0], [np.sin(z), np.cos(z), 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_the_angle_between_rotations_is_the_angle_of_the_turn_between_them() -> None:
    a = quaternions(np.array([[10.0, 20.0, 30.0]]))
    for turn in (1e-4, 0.5, 90.0, 179.0):
        b = quaternions(np.array([[10.0, 20.0, 30.0 + turn]]))
        assert rotation_angle(a, b)[0] == pytest.approx(turn, rel=1e-9)
        assert rotation_angle(a, -b)[0] == pytest.approx(turn, rel=1e-9)


def _quaternion_matrix(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


_ANGLE = st.floats(-720, 720, allow_nan=False)


@given(st.tuples(_ANGLE, _ANGLE, _ANGLE))
def test_euler_degrees_turn_x_first_then_y_then_z(angles: tuple[float, float, float]) -> None:
    degrees = np.array(angles)
    (q,) = quaternions(degrees[None, :])
    assert np.allclose(_quaternion_matrix(q), _rotation_matrix(degrees), atol=1e-12)
    back = euler_from_quaternion(q)
    assert np.allclose(_rotation_matrix(back), _rotation_matrix(degrees), atol=1e-9)


@settings(max_examples=30)
@given(st.floats(0.01, 0.5), st.floats(-400, 400), st.floats(-400, 400))
def test_sampled_rotations_stay_within_the_tolerance_between_keys(
    tolerance: float, spin: float, tilt: float
) -> None:
    def degrees(times: np.ndarray) -> np.ndarray:
        u = times / 10
        return np.column_stack((tilt * u**2, 30 * np.sin(u * 3), spin * (3 * u**2 - 2 * u**3)))

    times, q = sample(degrees, 0.0, 10.0, np.zeros(0), tolerance, 1_000_000)
    dense = np.linspace(0, 10, 20001)
    error = rotation_angle(quaternions(degrees(dense)), slerp_at(times, q, dense))
    # Checked at 7 points per interval; between them the error of a smooth rotation hardly
    # exceeds what they saw.
    assert error.max() <= tolerance * 1.05


def test_a_range_before_frame_0_is_refused_for_gltf() -> None:
    result = _read((FIXTURES / "valid" / "cylinder.sdl").read_text())
    assert result.document is not None
    with pytest.raises(ExportError, match="start at time 0"):
        gltf_animation(plan(result.document, start=-5, end=10))


def test_the_cylinder_plan_keeps_the_tree_and_leaves_the_cv_out() -> None:
    result = _read((FIXTURES / "valid" / "cylinder.sdl").read_text())
    assert result.document is not None
    planned = plan(result.document)
    assert [(n.id, n.name, n.parent, n.children) for n in planned.nodes] == [
        ("0", "cylinder", None, (1, 2, 3)),
        ("0.0", "cyl_body", 0, ()),
        ("0.1", None, 0, ()),
        ("0.2", None, 0, ()),
    ]
    assert [(x.node, x.channel) for x in planned.left_out] == [
        ("0.2.0", "X Position"),
        ("0.2.0", "Y Position"),
        ("0.2.0", "Z Position"),
    ]
    methods = {t.ref.channel.name: t.method for t in planned.tracks}
    assert methods == {
        "X Translate": "fitted",
        "Y Translate": "fitted",
        "Z Translate": "fitted",
        "X Scale": "exact",
        "Z Rotate": "fitted",
    }
    # Within the tolerance, and for glTF's 32-bit times and values a little more.
    for channel in gltf_animation(planned).channels:
        assert channel.error <= (channel.tolerance or 0.0) + 1e-6, channel


def test_a_stepped_translation_goes_out_as_step_exactly() -> None:
    text = """DEFINITION
parameter_curve s ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (
  pv(0, 0, TAN_STEP, (1, 0), TAN_STEP, (1, 0)), pv(3, 2, TAN_STEP, (1, 0), TAN_STEP, (1, 0)),
  pv(7, -1, TAN_STEP, (1, 0), TAN_STEP, (1, 0)) ) );
HIERARCHY
{ type "Dag Node" ( a ); channel "Y Translate" ( s ); channel "Z Rotate" ( s ); }
"""
    result = _read(text)
    assert result.document is not None
    animation = gltf_animation(plan(result.document))
    assert {s.path: s.interpolation for s in animation.samplers} == {
        "translation": "STEP",
        "rotation": "STEP",
    }
    translation, rotation = animation.channels
    assert translation.method == rotation.method == "exact"
    # 32-bit floats: the values are exact, a quaternion of a turn is rounded.
    assert translation.error == 0 and rotation.error < 1e-6 and rotation.tolerance is None


def test_a_jump_next_to_a_moving_component_is_a_steep_segment_and_reported() -> None:
    text = """DEFINITION
parameter_curve s ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (
  pv(0, 0, TAN_STEP, (1, 0), TAN_STEP, (1, 0)), pv(3, 2, TAN_STEP, (1, 0), TAN_STEP, (1, 0)) ) );
parameter_curve m ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (
  pv(0, 0, TAN_LINEAR, (1, 1), TAN_LINEAR, (1, 1)), pv(6, 6, TAN_LINEAR, (1, 1), TAN_LINEAR, (1, 1)) ) );
HIERARCHY
{ type "Dag Node" ( a ); channel "X Translate" ( s ); channel "Y Translate" ( m ); }
"""
    result = _read(text)
    assert result.document is not None
    animation = gltf_animation(plan(result.document))
    (sampler,) = animation.samplers
    assert sampler.interpolation == "CUBICSPLINE"
    by_channel = {c.channel: c for c in animation.channels}
    assert by_channel["X Translate"].jumps == 1 and by_channel["X Translate"].method == "sampled"
    # The check grid has no time inside the steep segment just before frame 3.
    assert by_channel["X Translate"].error < 1e-6


def _tree() -> ModelTree:
    #   0 root (1 body, 2 cap, 3 other), 4 second root
    return ModelTree(["root", "body", "cap", "other", "second"], [[1, 2, 3], [], [], [], []], [0, 4])


def test_structure_matching_follows_brace_positions_and_further_roots_take_siblings() -> None:
    text = """HIERARCHY
{ type "Dag Node" ( a ); { type "Dag Node" ( b ); } { } { } { } }
{ type "Dag Node" ( c ); }
{ type "Dag Node" ( d ); }
"""
    result = _read(text)
    assert result.document is not None
    planned = plan(result.document)
    found = match(planned.nodes, _tree(), "structure")
    ids = {planned.nodes[i].id: m for i, m in found.node_of.items()}
    assert ids == {"0": 0, "0.0": 1, "0.1": 2, "0.2": 3, "1": 4}
    assert sorted(planned.nodes[i].id for i, _ in found.unmatched) == ["0.3", "2"]
    assert found.root == 0


def test_name_matching_and_a_root_by_name() -> None:
    text = 'HIERARCHY\n{ type "Dag Node" ( cap ); { type "Dag Node" ( nothing ); } }\n'
    result = _read(text)
    assert result.document is not None
    planned = plan(result.document)
    named = match(planned.nodes, _tree(), "names")
    assert named.node_of == {0: 2} and [why for _, why in named.unmatched] == [
        "no model node is named 'nothing'"
    ]
    rooted = match(planned.nodes, _tree(), "structure", root="body")
    assert rooted.node_of == {0: 1} and rooted.root == 1
    with pytest.raises(NoRoot):
        match(planned.nodes, _tree(), "structure", root="absent")


_BOUNDS = """DEFINITION
parameter_curve down ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (
  pv(0, 1, TAN_LINEAR, (1, 0), TAN_LINEAR, (1, 0)),
  pv(10, -1, TAN_LINEAR, (1, 0), TAN_LINEAR, (1, 0)) ) );
scalar zero = 0;
scalar wide = 200;
scalar deep = 50;
scalar shallow = 20;
HIERARCHY
{ type "Camera" (); channel "Angle of View" ( wide ); channel "Near Clipping Plane" ( zero ); }
{ type "Camera" (); channel "Near Clipping Plane" ( deep ); channel "Far Clipping Plane" ( shallow ); }
{ type "Light" (); channel "Intensity" ( down ); channel "Glow Intensity" ( down ); }
"""


def test_a_camera_or_light_channel_outside_gltfs_bounds_is_left_out_with_the_reason() -> None:
    document = _read(_BOUNDS).document
    assert document is not None
    planned = plan(document, start=0, end=10)
    assert [(t.ref.node, t.ref.channel.name) for t in planned.properties] == [("1", "Near Clipping Plane")]
    reasons = {(x.node, x.channel): x.reason for x in planned.left_out}
    assert reasons == {
        (
            "0",
            "Angle of View",
        ): "glTF's perspective/yfov must be between 0 and 180 degrees: it is 200 at frame 0",
        ("0", "Near Clipping Plane"): "glTF's perspective/znear must be above 0: it is 0 at frame 0",
        ("1", "Far Clipping Plane"): (
            "glTF's perspective/zfar must be beyond the near clipping plane: it is 20 at frame 0"
        ),
        ("2", "Intensity"): "glTF's intensity must be at least 0: it is -0.029996 at frame 5.1",
        ("2", "Glow Intensity"): (
            "Glow Intensity: glTF's light has no such property (only Intensity, Spread go out)"
        ),
    }


def test_cameras_and_lights_are_numbered_in_node_order_with_gltf_defaults() -> None:
    document = _read(_BOUNDS).document
    assert document is not None
    planned = plan(document, start=0, end=10)
    animation = gltf_animation(planned)
    made = [(o.node, o.kind, o.index, o.type, o.values) for o in animation.objects]
    defaults = {"perspective/yfov": np.pi / 4, "perspective/znear": 0.1}
    assert made == [
        (0, "camera", 0, "perspective", defaults),
        (1, "camera", 1, "perspective", {**defaults, "perspective/znear": 50.0}),
        (2, "light", 0, "point", {}),
    ]
    assert gltf_animation(planned, objects=False).objects == ()
