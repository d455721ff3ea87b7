"""Semantic checks whose rule is subtle enough to pin one by one."""

from __future__ import annotations

import numpy as np
import pytest

from animsdl.sdl.evaluate.ranges import backwards_interval, default_range
from animsdl.sdl.model import Extrapolation, ParameterCurve, Tangent
from animsdl.sdl.offsets import make_span
from animsdl.sdl.reading import read

HEAD = "DEFINITION\n"


def codes(text: str) -> list[str]:
    return [d.code for d in read(text).diagnostics]


def channel(action: str, name: str = "X Translate") -> str:
    return f'HIERARCHY\n{{ type "Dag Node" (); channel "{name}" ( {action} ); }}\n'


def curve(
    name: str,
    points: list[tuple[float, float]],
    kind: str = "TAN_LINEAR",
    pre: str = "PRE_CONSTANT",
    post: str = "POST_CONSTANT",
) -> str:
    vertices = []
    for i, (t, v) in enumerate(points):
        back = points[i - 1] if i else None
        ahead = points[i + 1] if i + 1 < len(points) else None
        in_slope = (v - back[1]) / (t - back[0]) if back else 0.0
        out_slope = (ahead[1] - v) / (ahead[0] - t) if ahead else in_slope
        if not back:
            in_slope = out_slope
        vertices.append(f"pv({t}, {v}, {kind}, (1, {in_slope!r}), {kind}, (1, {out_slope!r}))")
    return f"parameter_curve {name} ( in = {pre}, out = {post}, cvs = ( {', '.join(vertices)} ) );\n"


def test_timing_curve_of_a_motion_path_may_go_down() -> None:
    """The warp feeding a path yields a percentage (moving back is fine); warps below it are times."""
    text = HEAD + "curve c ( degree = 1, knots = (0, 1), cvs = ( cv((0,0,0),1), cv((1,0,0),1) ) );\n"
    text += "motion_curve m ( c, in = PRE_CONSTANT, out = POST_CONSTANT );\n"
    back = curve("back", [(0, 100), (10, 0)])
    assert codes(text + back + channel("m [X] ( back )")) == []
    down = back + curve("w", [(0, 10), (10, 0)])
    assert codes(text + down + channel("m [X] ( back ( w ) )")) == ["SDL413"]
    assert codes(text + down + channel("m [X] ( back, w )")) == ["SDL413"]
    assert codes(HEAD + down + channel("w ( back )")) == ["SDL413"]


def test_linear_tangent_tolerance_is_relative() -> None:
    ok = (
        HEAD
        + "pc a ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( pv(0, 0, TAN_LINEAR, (1, 3000), TAN_LINEAR, (1, 1000.05)), pv(1, 1000, TAN_LINEAR, (0.1, 100.003), TAN_LINEAR, (1, 0)) ) );\n"
    )
    assert codes(ok + channel("a")) == []
    off = ok.replace("(0.1, 100.003)", "(0.1, 100.2)")
    assert codes(off + channel("a")) == ["SDL325"]


def test_errors_of_an_action_reach_every_channel_using_it() -> None:
    text = (
        HEAD
        + "pc a ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( pv(0, 0, TAN_FLAT, (0, 0), TAN_FLAT, (1, 0)) ) );\n"
    )
    result = read(text + channel("a"))
    assert result.document is not None
    (node,) = result.document.hierarchy
    assert node.channels[0].errors == {"SDL323"}


def test_motion_curve_needs_its_curve_declared_first() -> None:
    text = HEAD + "motion_curve m ( c, in = PRE_CONSTANT, out = POST_CONSTANT );\n"
    text += "curve c ( degree = 1, knots = (0, 1), cvs = ( cv((0,0,0),1), cv((1,0,0),1) ) );\n"
    result = read(text + channel("m [X]"))
    (diagnostic,) = result.diagnostics
    assert diagnostic.code == "SDL302" and "line '3'" in diagnostic.message


def test_a_typo_does_not_also_call_its_target_unused() -> None:
    assert codes(HEAD + curve("walk", [(0, 0), (1, 1)]) + channel("wakl")) == ["SDL302"]


def test_library_files_have_no_unused_actions() -> None:
    assert codes(HEAD + curve("a", [(0, 0), (1, 1)])) == ["SDL401"]


def test_unknown_item_type_channels_are_not_checked() -> None:
    text = HEAD + curve("a", [(0, 0), (1, 1)]) + 'HIERARCHY\n{ type "Widget" (); channel "Spin" ( a ); }\n'
    assert codes(text) == ["SDL405"]


def test_item_types_match_without_case() -> None:
    text = (
        HEAD
        + curve("a", [(0, 0), (1, 1)])
        + 'HIERARCHY\n{ type "dag node" ( n ); channel "x_translate" ( a ); }\n'
    )
    result = read(text)
    assert result.diagnostics == []
    assert result.document is not None
    node = result.document.hierarchy[0]
    assert (node.item_type, node.channels[0].name, node.name) == ("Dag Node", "X Translate", "n")


def test_default_range_spans_every_used_parameter_curve() -> None:
    text = (
        HEAD
        + curve("a", [(3, 0), (8, 1)])
        + curve("b", [(-2, 0), (5, 1)])
        + curve("unused", [(-50, 0), (90, 1)])
    )
    result = read(text + channel("a ( b )"))
    assert result.document is not None
    assert default_range(result.document) == (-2.0, 8.0)
    assert default_range(read(HEAD + "scalar s = 1;\n" + channel("s")).document) == (0.0, 100.0)


def test_a_warp_is_judged_over_every_curve_the_channels_use() -> None:
    """SDL413's default range takes in the curves of every channel, warps included: ``w`` runs
    back past its last vertex (POST_OSCILLATE), which matters only once the range reaches there."""
    text = HEAD + curve("a", [(0, 0), (1, 1)]) + curve("w", [(0, 0), (1, 1)], post="POST_OSCILLATE")
    assert codes(text + channel("a ( w )")) == []
    text += curve("b", [(0, 0), (10, 10)])
    two = (
        'HIERARCHY\n{ type "Dag Node" (); channel "X Translate" ( a ( w ) ); channel "Y Translate" ( b ); }\n'
    )
    assert codes(text + two) == ["SDL413"]
    assert codes(text + channel("a ( w ( b ) )")) == ["SDL413"]
    both = 'HIERARCHY\n{ type "Dag Node" (); channel "X Translate" ( a ( w ) ); channel "Y Translate" ( b ( w ) ); }\n'
    assert codes(text + both) == ["SDL413", "SDL413"]


def _warp(
    times: list[float], values: list[float], slopes: list[float], pre: Extrapolation, post: Extrapolation
) -> ParameterCurve:
    n = len(times)
    pairs = np.column_stack([np.ones(n), np.array(slopes, dtype=float)])
    return ParameterCurve.from_columns(
        "w",
        make_span(0, 0),
        make_span(0, 0),
        pre,
        post,
        np.array(times, float),
        np.array(values, float),
        np.full(n, Tangent.FIXED, np.int8),
        np.full(n, Tangent.FIXED, np.int8),
        pairs,
        pairs.copy(),
    )


@pytest.mark.parametrize(
    ("pre", "post", "low", "high", "expected"),
    [
        (Extrapolation.CONSTANT, Extrapolation.CONSTANT, -10, 30, None),
        (Extrapolation.LINEAR, Extrapolation.CONSTANT, -10, 30, None),
        (Extrapolation.CONSTANT, Extrapolation.OSCILLATE, 0, 10, None),
        (Extrapolation.CONSTANT, Extrapolation.OSCILLATE, 0, 15, (10.0, 15.0)),
        (Extrapolation.OSCILLATE, Extrapolation.CONSTANT, -3, 10, (-3.0, 0.0)),
        (Extrapolation.CYCLE, Extrapolation.CYCLE, -30, 40, None),
    ],
)
def test_backwards_interval_of_extrapolations(
    pre: Extrapolation, post: Extrapolation, low: float, high: float, expected: tuple[float, float] | None
) -> None:
    warp = _warp([0, 10], [0, 10], [1, 1], pre, post)
    assert backwards_interval(warp, low, high) == expected


def test_backwards_interval_finds_a_dip_inside_a_segment() -> None:
    warp = _warp([0, 10], [0, 10], [4, 4], Extrapolation.CONSTANT, Extrapolation.CONSTANT)
    assert backwards_interval(warp, 0, 10) == (0.0, 10.0)
    assert (
        backwards_interval(
            _warp([0, 10], [0, 10], [2.9, 2.9], Extrapolation.CONSTANT, Extrapolation.CONSTANT), 0, 10
        )
        is None
    )


def test_linear_and_step_checks_look_past_a_vertex_dropped_for_an_equal_time() -> None:
    """Of ``(5, 1)`` and ``(5, 9)`` the later stands: the first vertex's out-chord runs to
    ``(5, 9)`` (slope 1.8), and the TAN_STEP in-tangent at 5 follows the first vertex's out type."""

    def pc(first_out: str, second_in: str) -> str:
        return (
            HEAD + "pc a ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( "
            f"pv(0, 0, TAN_LINEAR, (1, 1.8), {first_out}), "
            "pv(5, 1, TAN_SMOOTH, (1, 0), TAN_SMOOTH, (1, 0)), "
            f"pv(5, 9, {second_in}, TAN_SMOOTH, (1, 0)), "
            "pv(10, 2, TAN_SMOOTH, (1, 0), TAN_SMOOTH, (1, 0)) ) );\n" + channel("a")
        )

    assert codes(pc("TAN_LINEAR, (1, 1.8)", "TAN_LINEAR, (1, 1.8)")) == ["SDL321"]
    assert codes(pc("TAN_LINEAR, (1, 0.2)", "TAN_LINEAR, (1, 1.8)")) == ["SDL325", "SDL321"]
    assert codes(pc("TAN_LINEAR, (1, 1.8)", "TAN_LINEAR, (1, 0.2)")) == ["SDL321", "SDL325"]
    assert codes(pc("TAN_LINEAR, (1, 1.8)", "TAN_STEP, (1, 1.8)")) == ["SDL321", "SDL326"]
    assert codes(pc("TAN_STEP, (1, 1.8)", "TAN_STEP, (1, 1.8)")) == ["SDL321"]


def test_a_library_is_sampled_over_its_own_parameter_curves() -> None:
    """No HIERARCHY (or no channel using a parameter curve): the range of every parameter curve
    the file declares (service contract §1), not 0 to 100."""
    library = HEAD + curve("a", [(3, 0), (12, 1)]) + curve("b", [(-4, 0), (7, 1)])
    result = read(library)
    assert result.document is not None and default_range(result.document) == (-4.0, 12.0)
    with_scalar = read(library + "scalar s = 1;\n" + channel("s")).document
    assert with_scalar is not None and default_range(with_scalar) == (-4.0, 12.0)
    used = read(library + channel("a")).document
    assert used is not None and default_range(used) == (3.0, 12.0)
