"""Baking (``sdl/baking``): every channel one parameter curve of its own, within the tolerance."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from animsdl.sdl.baking import BakingError, bake, check_times
from animsdl.sdl.baking.fit import RELATIVE_TOLERANCE, fit, tolerance_for
from animsdl.sdl.evaluate.channels import Evaluator, channels_in_order
from animsdl.sdl.evaluate.hermite import CurveEvaluator
from animsdl.sdl.model import Document, MotionCurve, ParameterCurve, Scalar, Tangent
from animsdl.sdl.reading import Result, read

from .conftest import FIXTURES

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_#.]*\Z")


def _read(text: str) -> Result:
    result = read(text, "f.sdl")
    assert result.document is not None
    return result


def _differences(original: Document, baked: Document, times: np.ndarray) -> list[float]:
    """The largest difference of each channel of the baked document from the original's."""
    before, after = Evaluator(original), Evaluator(baked)
    found = []
    for old, new in zip(channels_in_order(original), channels_in_order(baked), strict=True):
        a = before.channel(old.channel, times, ordered=True)
        b = after.channel(new.channel, times, ordered=True)
        assert a is not None and b is not None
        found.append(float(np.max(np.abs(a - b))))
    return found


def _assert_plain(baked: Document) -> None:
    """Every channel is one parameter curve of its own, with a valid unique name, no warp."""
    names = []
    for ref in channels_in_order(baked):
        action = ref.channel.action
        assert action.warps == () and action.axis is None
        assert isinstance(baked.declarations[action.name], ParameterCurve)
        assert _NAME.match(action.name)
        names.append(action.name)
    assert len(set(names)) == len(names)
    assert not any(isinstance(d, MotionCurve | Scalar) for d in baked.declarations.values())


def test_the_cylinder_bakes_within_the_tolerance_with_its_hierarchy() -> None:
    result = _read((FIXTURES / "valid" / "cylinder.sdl").read_text())
    original = result.document
    assert original is not None
    baked = bake(result)
    report = baked.report
    assert (report.start, report.end, report.step, report.times) == (1.0, 30.0, 1.0, 291)
    times = check_times(1.0, 30.0, 1.0)
    assert len(times) == 291 and times[-1] == 30.0
    differences = _differences(original, baked.document, times)
    assert len(differences) == 8
    for difference, channel in zip(differences, report.channels, strict=True):
        assert channel.tolerance is not None and channel.error is not None
        assert difference == channel.error <= channel.tolerance
    _assert_plain(baked.document)
    # The hierarchy is the same, block by block.
    before, after = original.nodes(), baked.document.nodes()
    assert [(n.id, n.item_type, n.arguments, n.name, [c.name for c in n.channels]) for n in before] == [
        (n.id, n.item_type, n.arguments, n.name, [c.name for c in n.channels]) for n in after
    ]
    assert [c.curve for c in report.channels] == [
        "bake_0_X_Translate",
        "bake_0_Y_Translate",
        "bake_0_Z_Translate",
        "bake_0_X_Scale",
        "bake_0_0_Z_Rotate",
        "bake_0_2_0_X_Position",
        "bake_0_2_0_Y_Position",
        "bake_0_2_0_Z_Position",
    ]
    assert list(baked.document.declarations) == [c.curve for c in report.channels]
    # The plain curves are copies; the warped ones need few vertices.
    methods = {c.channel: (c.method, c.vertices) for c in report.channels}
    assert methods["X Scale"] == ("copied", 2) and methods["X Position"] == ("copied", 2)
    assert methods["Z Rotate"][0] == "fitted" and (methods["Z Rotate"][1] or 0) <= 4
    assert all((c.vertices or 0) <= 60 for c in report.channels)


def test_the_read_document_is_not_changed() -> None:
    text = (FIXTURES / "valid" / "cylinder.sdl").read_text()
    result = _read(text)
    assert result.document is not None
    before = [
        (r.node, r.channel.action.name, len(r.channel.action.warps))
        for r in channels_in_order(result.document)
    ]
    names = list(result.document.declarations)
    bake(result)
    assert [
        (r.node, r.channel.action.name, len(r.channel.action.warps))
        for r in channels_in_order(result.document)
    ] == before
    assert list(result.document.declarations) == names


def test_a_plain_curve_is_copied_exactly_with_its_extrapolation() -> None:
    result = _read((FIXTURES / "valid" / "step-tangents.sdl").read_text())
    assert result.document is not None
    original = result.document.declarations["s"]
    baked = bake(result, start=-20, end=40)
    (channel,) = baked.report.channels
    assert (channel.method, channel.vertices, channel.steps, channel.error) == ("copied", 3, 2, 0.0)
    copy = baked.document.declarations["bake_0_X_Translate"]
    assert isinstance(copy, ParameterCurve) and isinstance(original, ParameterCurve)
    assert (copy.pre, copy.post) == (original.pre, original.post)
    for field in ("times", "values", "in_types", "out_types", "in_tangents", "out_tangents"):
        assert np.array_equal(getattr(copy, field), getattr(original, field))


_STEPPED = """DEFINITION
parameter_curve s ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (
 pv(0, 0, TAN_STEP, (1, 0), TAN_STEP, (1, 0)), pv(5, 3, TAN_STEP, (1, 0), TAN_STEP, (1, 0)),
 pv(9, 1, TAN_STEP, (1, 0), TAN_STEP, (1, 0)), pv(14, -2, TAN_STEP, (1, 0), TAN_STEP, (1, 0)) ) );
parameter_curve w ( in = PRE_IDENTITY, out = POST_IDENTITY, cvs = (
 pv(0, 0, TAN_SMOOTH, (1, 0.5), TAN_SMOOTH, (1, 0.5)), pv(20, 16, TAN_SMOOTH, (1, 1), TAN_SMOOTH, (1, 1)) ) );
HIERARCHY
{ type "Dag Node" ( a ); channel "X Translate" ( s ( w ) ); }
"""


def test_a_stepped_channel_stays_stepped_and_equals_the_original_at_every_time() -> None:
    result = _read(_STEPPED)
    assert result.document is not None
    baked = bake(result, start=0, end=20)
    (channel,) = baked.report.channels
    assert channel.method == "fitted" and channel.error == 0.0
    curve = baked.document.declarations["bake_0_X_Translate"]
    assert isinstance(curve, ParameterCurve)
    # One held vertex per value: 0, 3, 1, -2.
    assert list(curve.values) == [0.0, 3.0, 1.0, -2.0, -2.0]
    assert list(curve.out_types[:-1]) == [Tangent.STEP] * 4 and channel.steps == 4
    times = check_times(0, 20, 1)
    assert _differences(result.document, baked.document, times) == [0.0]
    # The jumps are on the grid time after the original's (within a tenth of a step).
    warp = Evaluator(result.document).parameter_curve("w", curve.times[1:4])
    assert np.all((warp >= [5, 9, 14]) & (warp < [5.1, 9.1, 14.1]))


def test_a_ramp_along_a_straight_path_takes_two_vertices() -> None:
    text = """DEFINITION
curve line ( degree = 3, knots = (0, 0, 0, 1, 1, 1),
  cvs = ( cv((0, 0, 0), 1), cv((1, 2, 0), 1), cv((2, 4, 0), 1), cv((3, 6, 0), 1) ) );
motion_curve m ( line, in = PRE_CONSTANT, out = POST_CONSTANT );
parameter_curve ramp ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (
  pv(0, 0, TAN_LINEAR, (1, 4), TAN_LINEAR, (1, 4)), pv(25, 100, TAN_LINEAR, (1, 4), TAN_LINEAR, (1, 4)) ) );
HIERARCHY
{ type "Dag Node" ( a ); channel "X Translate" ( m [X] ( ramp ) ); channel "Y Translate" ( m [Y] ( ramp ) );
  channel "Z Translate" ( m [Z] ( ramp ) ); }
"""
    baked = bake(_read(text))
    assert [(c.method, c.vertices) for c in baked.report.channels] == [
        ("fitted", 2),
        ("fitted", 2),
        ("fitted", 1),
    ]
    x = baked.document.declarations["bake_0_X_Translate"]
    assert isinstance(x, ParameterCurve) and np.allclose(x.out_tangents[0], (1, 3 / 25))


def test_a_scalar_channel_is_one_vertex_and_ik_channels_are_baked() -> None:
    baked = bake(_read((FIXTURES / "valid" / "scalar-channel.sdl").read_text()))
    (channel,) = baked.report.channels
    curve = baked.document.declarations["bake_0_Y_Translate"]
    assert isinstance(curve, ParameterCurve) and list(curve.values) == [2.5] and channel.error == 0.0
    ik = bake(_read((FIXTURES / "valid" / "ik-handles.sdl").read_text()))
    assert [c.curve for c in ik.report.channels] == ["bake_ik_0_X_Translate", "bake_ik_1_Y_Translate"]
    assert [h.channels[0].action.name for h in ik.document.ik] == [
        "bake_ik_0_X_Translate",
        "bake_ik_1_Y_Translate",
    ]
    assert [(h.id, h.solver, h.handle, h.root, h.end_effector) for h in ik.document.ik] == [
        ("ik.0", "single chain", "h", "root", "effector"),
        ("ik.1", "multi chain", "h2", "root", "effector"),
    ]


def test_a_broken_channel_is_kept_with_what_it_names() -> None:
    text = """DEFINITION
light spot#1 ( intensity = 1 );
parameter_curve good ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (
  pv(0, 0, TAN_SMOOTH, (1, 0), TAN_SMOOTH, (1, 0)), pv(10, 5, TAN_SMOOTH, (1, 0), TAN_SMOOTH, (1, 0)) ) );
parameter_curve bad ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (
  pv(0, 0, TAN_SMOOTH, (0, 0), TAN_SMOOTH, (1, 0)) ) );
parameter_curve unused ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (
  pv(0, 0, TAN_SMOOTH, (1, 0), TAN_SMOOTH, (1, 0)) ) );
HIERARCHY
{ type "Dag Node" ( a ); channel "X Translate" ( good ( good ) ); channel "Y Translate" ( bad ); }
"""
    result = _read(text)
    assert not result.valid
    baked = bake(result)
    fitted, kept = baked.report.channels
    assert fitted.method == "fitted" and kept.method == "kept" and kept.curve is None
    assert kept.errors == frozenset({"SDL323"}) and kept.error is None
    assert list(baked.document.declarations) == ["spot#1", "bad", "bake_0_X_Translate"]
    assert baked.document.skipped[0].name == "spot#1"
    assert baked.document.nodes()[0].channels[1].action.name == "bad"


def test_a_library_of_actions_has_nothing_to_bake() -> None:
    result = _read((FIXTURES / "valid" / "library-of-actions.sdl").read_text())
    assert result.document is not None
    baked = bake(result)
    assert baked.report.channels == ()
    assert list(baked.document.declarations) == list(result.document.declarations)


def test_the_names_of_baked_curves_are_unique() -> None:
    text = """DEFINITION
scalar bake_0_X_Translate = 1;
scalar two = 2;
HIERARCHY
{ type "Dag Node" ( a ); channel "X Translate" ( bake_0_X_Translate ); channel "X_Translate" ( two ); }
"""
    baked = bake(_read(text))
    assert [c.curve for c in baked.report.channels] == ["bake_0_X_Translate#2", "bake_0_X_Translate#3"]
    _assert_plain(baked.document)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"step": 0.0}, "step must be positive"),
        ({"start": 5.0, "end": 1.0}, "is before start"),
        ({"end": float("nan")}, "end must be a finite number"),
        ({"tolerance": -1.0}, "tolerance must be a positive number"),
        ({"start": 0.0, "end": 1e9}, "check times"),
    ],
)
def test_a_range_that_cannot_be_baked_is_refused(options: dict[str, float], message: str) -> None:
    with pytest.raises(BakingError, match=message):
        bake(_read((FIXTURES / "valid" / "cylinder.sdl").read_text()), **options)


def test_the_check_grid_ends_at_the_end() -> None:
    assert np.allclose(check_times(0, 1, 0.5), np.linspace(0, 1, 21)) and check_times(0, 1, 0.5)[-1] == 1.0
    assert check_times(0, 1.03, 1)[-1] == 1.03 and len(check_times(0, 1.03, 1)) == 12
    assert list(check_times(2, 2, 1)) == [2.0]


# -- fitting functions with kinks and jumps ----------------------------------------------------


def test_a_kink_and_a_jump_are_fitted_within_the_tolerance() -> None:
    grid = check_times(0, 20, 1)

    def function(t: np.ndarray) -> np.ndarray:
        return np.abs(t - 7.35) + np.where(t >= 12.34, 5.0, 0.0) + np.sin(t - 15) * (t > 15)

    fitted = fit(function, grid, "f")
    error = np.max(np.abs(CurveEvaluator(fitted.curve)(grid) - function(grid)))
    assert error <= fitted.tolerance and fitted.steps == 1
    assert len(fitted.curve.times) < 40


# -- random scenes: warps, motion paths, extrapolations ----------------------------------------

_NUMBER = st.integers(-40, 40).map(lambda n: n / 4)
_TANGENT = st.sampled_from(["TAN_SMOOTH", "TAN_LINEAR", "TAN_FLAT", "TAN_STEP", "TAN_FIXED", "TAN_SLOW"])
_EXTRAPOLATION = st.sampled_from(["CONSTANT", "LINEAR", "CYCLE", "OSCILLATE", "IDENTITY"])


@st.composite
def _curve(draw: st.DrawFn, name: str) -> str:
    count = draw(st.integers(1, 5))
    times = sorted(draw(st.sets(st.integers(-20, 40), min_size=count, max_size=count)))
    vertices = ", ".join(
        f"pv({t}, {draw(_NUMBER)}, {draw(_TANGENT)}, (1, {draw(_NUMBER)}), {draw(_TANGENT)}, (1, {draw(_NUMBER)}))"
        for t in times
    )
    pre, post = draw(_EXTRAPOLATION), draw(_EXTRAPOLATION)
    return f"parameter_curve {name} ( in = PRE_{pre}, out = POST_{post}, cvs = ( {vertices} ) );\n"


@st.composite
def _scenes(draw: st.DrawFn) -> str:
    parts = ["DEFINITION\n"] + [draw(_curve(f"p{i}")) for i in range(3)]
    cvs = ", ".join(f"cv(({draw(_NUMBER)}, {draw(_NUMBER)}, {draw(_NUMBER)}), 1)" for _ in range(4))
    parts.append(f"curve c ( degree = 3, knots = (0, 0, 0, 1, 1, 1), cvs = ( {cvs} ) );\n")
    ends = st.sampled_from(["CONSTANT", "LINEAR", "CYCLE", "OSCILLATE"])
    parts.append(f"motion_curve m ( c, in = PRE_{draw(ends)}, out = POST_{draw(ends)} );\n")
    actions = st.sampled_from(
        ["p0", "p1 ( p2 )", "p0 ( p1, p2 )", "m [X] ( p0 )", "m [Y] ( p1 ( p2 ) )", "m [Z]", "p2 ( p0 )"]
    )
    channels = " ".join(f'channel "{axis} Translate" ( {draw(actions)} );' for axis in ("X", "Y", "Z"))
    parts.append(f'HIERARCHY\n{{ type "Dag Node" ( a ); {channels} }}\n')
    return "".join(parts)


@settings(max_examples=60, deadline=None)
@given(_scenes(), st.sampled_from([0.5, 1.0, 2.0]), st.sampled_from([None, 1e-4]))
def test_random_scenes_bake_within_the_tolerance(text: str, step: float, tolerance: float | None) -> None:
    result = _read(text)
    assert result.document is not None
    baked = bake(result, start=-25, end=45, step=step, tolerance=tolerance)
    times = check_times(-25, 45, step)
    differences = _differences(result.document, baked.document, times)
    for difference, channel in zip(differences, baked.report.channels, strict=True):
        assert channel.method in ("copied", "fitted") and channel.tolerance is not None
        assert difference == channel.error
        assert difference <= channel.tolerance
        if tolerance is not None:
            assert channel.tolerance == tolerance
    _assert_plain(baked.document)


def test_warps_folded_in_need_few_vertices_and_a_cycle_seam_is_a_step() -> None:
    baked = bake(_read((FIXTURES / "valid" / "motion-path-and-warps.sdl").read_text()))
    vertices = {c.channel: c.vertices or 0 for c in baked.report.channels}
    # spin(w1(w2(t))) is spin(2t) up to t = 10, then constant: a cubic and a flat end.
    assert vertices["Z Rotate"] <= 4 and vertices["Z Translate"] == 1
    text = """DEFINITION
parameter_curve saw ( in = PRE_CONSTANT, out = POST_CYCLE, cvs = (
  pv(0, 0, TAN_LINEAR, (1, 1), TAN_LINEAR, (1, 1)), pv(4, 4, TAN_LINEAR, (1, 1), TAN_LINEAR, (1, 1)) ) );
parameter_curve slow ( in = PRE_IDENTITY, out = POST_IDENTITY, cvs = (
  pv(0, 0, TAN_LINEAR, (1, 0.5), TAN_LINEAR, (1, 0.5)), pv(2, 1, TAN_LINEAR, (1, 0.5), TAN_LINEAR, (1, 0.5)) ) );
HIERARCHY
{ type "Dag Node" ( a ); channel "X Translate" ( saw ( slow ) ); }
"""
    result = _read(text)
    assert result.document is not None
    baked = bake(result, start=0, end=30)
    (channel,) = baked.report.channels
    # slow is t / 2 up to 2, then t - 1: saw starts again at t = 5, 9, ... 29, seven seams, and
    # each ramp is two vertices (the first three: its kink at t = 2).
    assert channel.method == "fitted" and channel.steps == 7
    assert channel.error is not None and channel.error <= (channel.tolerance or 0)
    assert channel.vertices == 3 + 6 * 2 + 2


def test_a_step_too_small_for_distinct_times_is_refused() -> None:
    """A tenth of 5e-324 is zero, and a step below a time's precision makes no new time:
    refused, not divided by (schemathesis found the first one)."""
    for start, end, step in ((0.0, 0.0, 5e-324), (1e6, 1e6 + 1, 1e-12)):
        with pytest.raises(BakingError, match="too small to make distinct times"):
            check_times(start, end, step)


def test_the_tolerance_of_values_between_the_largest_doubles_is_finite() -> None:
    """Their range overflows a double: the relative tolerance is scaled before the difference
    (``ptp`` warned of the overflow and gave an infinite tolerance, any fit passing)."""
    tolerance = tolerance_for(np.array([1e308, -1e308, 0.0]), None)
    assert math.isfinite(tolerance) and tolerance == pytest.approx(2 * RELATIVE_TOLERANCE * 1e308)
