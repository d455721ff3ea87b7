"""USD (``.usda``) files of an exported animation, written with OpenUSD's own library (``pxr``).

One ``Xform`` per scene node of the plan under one default prim (named after the file), with one
scalar transform op per animated channel: ``xformOp:translateX`` ... ``xformOp:scaleZ``, the
rotations ``rotateZ``, ``rotateY``, ``rotateX`` in that order of ``xformOpOrder`` (USD applies
the last op first, so X turns first: Alias's order). Every op holds its channel as a USD spline
(``pxr.Ts``, Hermite: the same cubic segments, a jump as a dual-valued knot, held before the
first knot and after the last), which is the plan's track exactly: the only error is the track's
own (none for an exact channel, the fit's for a fitted one). Time code ``f`` is frame ``f``;
``timeCodesPerSecond`` and ``framesPerSecond`` are the fps, the start and end time codes the
range. The stage says Y up and centimetres (Alias's defaults: the values are carried as they
are, not converted). Prim names are the SDL names made valid identifiers (``block_0_1`` for a placeholder),
made unique among siblings with ``_2`` ...; each prim's ``customData`` has its ``sdl_node`` id.
"""

from __future__ import annotations

from collections.abc import Sequence

from pxr import Sdf, Tf, Ts, Usd, UsdGeom

from ..sdl.exporting import TRANSFORM_CHANNELS, VISIBILITY, ChannelTrack, Plan, Track, visibility_keys

__all__ = ["USD_OPS", "prim_paths", "usda_text"]

#: The op of each channel, in ``xformOpOrder`` order.
USD_OPS: dict[str, tuple[str, UsdGeom.XformOp.Type]] = {
    "X Translate": ("translateX", UsdGeom.XformOp.TypeTranslateX),
    "Y Translate": ("translateY", UsdGeom.XformOp.TypeTranslateY),
    "Z Translate": ("translateZ", UsdGeom.XformOp.TypeTranslateZ),
    "Z Rotate": ("rotateZ", UsdGeom.XformOp.TypeRotateZ),
    "Y Rotate": ("rotateY", UsdGeom.XformOp.TypeRotateY),
    "X Rotate": ("rotateX", UsdGeom.XformOp.TypeRotateX),
    "X Scale": ("scaleX", UsdGeom.XformOp.TypeScaleX),
    "Y Scale": ("scaleY", UsdGeom.XformOp.TypeScaleY),
    "Z Scale": ("scaleZ", UsdGeom.XformOp.TypeScaleZ),
}
assert set(USD_OPS) == set(TRANSFORM_CHANNELS)


def prim_paths(plan: Plan, name: str) -> list[str]:
    """The prim path of every scene node, under the default prim ``/<name>``."""
    top = "/" + _identifier(name)
    taken: dict[str, set[str]] = {}
    paths: list[str] = []
    for node in plan.nodes:
        parent = top if node.parent is None else paths[node.parent]
        wanted = _identifier(node.name) if node.name else "block_" + node.id.replace(".", "_")
        siblings = taken.setdefault(parent, set())
        candidate, k = wanted, 2
        while candidate in siblings:
            candidate, k = f"{wanted}_{k}", k + 1
        siblings.add(candidate)
        paths.append(f"{parent}/{candidate}")
    return paths


def _identifier(name: str | None) -> str:
    made = Tf.MakeValidIdentifier(name or "animation")
    return str(made)


def _spline(track: Track) -> Ts.Spline:
    spline = Ts.Spline()
    spline.SetCurveType(Ts.CurveTypeHermite)
    knots = []
    for t, v, left, m_in, m_out in zip(
        track.times.tolist(),
        track.values.tolist(),
        track.left.tolist(),
        track.in_slopes.tolist(),
        track.out_slopes.tolist(),
        strict=True,
    ):
        knot = Ts.Knot()
        knot.SetTime(t)
        knot.SetValue(v)
        if left != v:
            knot.SetPreValue(left)
        knot.SetNextInterpolation(Ts.InterpCurve)
        knot.SetPreTanSlope(m_in)
        knot.SetPostTanSlope(m_out)
        knots.append(knot)
    for knot in knots:
        spline.SetKnot(knot)
    held = Ts.Extrapolation(Ts.ExtrapHeld)
    spline.SetPreExtrapolation(held)
    spline.SetPostExtrapolation(held)
    return spline


def usda_text(plan: Plan, *, name: str, fps: float, tracks: Sequence[ChannelTrack] | None = None) -> str:
    """The stage as ``.usda`` text (see the module)."""
    stage = Usd.Stage.CreateInMemory()
    stage.SetStartTimeCode(plan.start)
    stage.SetEndTimeCode(plan.end)
    stage.SetTimeCodesPerSecond(fps)
    stage.SetFramesPerSecond(fps)
    # Alias's defaults (Y up, centimetres), stated as the stage's; no value is converted.
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(stage, UsdGeom.LinearUnits.centimeters)
    top = "/" + _identifier(name)
    stage.SetDefaultPrim(UsdGeom.Xform.Define(stage, Sdf.Path(top)).GetPrim())
    paths = prim_paths(plan, name)
    xforms = [UsdGeom.Xform.Define(stage, Sdf.Path(path)) for path in paths]
    for node, xform in zip(plan.nodes, xforms, strict=True):
        xform.GetPrim().SetCustomDataByKey("sdl_node", node.id)
    chosen = plan.tracks if tracks is None else tracks
    for index, xform in enumerate(xforms):
        by_channel = {t.ref.channel.name: t for t in chosen if t.node == index}
        shown = by_channel.get(VISIBILITY)
        if shown is not None:
            switches = visibility_keys(plan, shown)
            attribute = xform.CreateVisibilityAttr()
            for time, visible in zip(switches.times.tolist(), switches.visible.tolist(), strict=True):
                attribute.Set(UsdGeom.Tokens.inherited if visible else UsdGeom.Tokens.invisible, time)
        for channel, (_, kind) in USD_OPS.items():
            track = by_channel.get(channel)
            if track is None:
                continue
            op = xform.AddXformOp(kind, UsdGeom.XformOp.PrecisionDouble)
            op.GetAttr().SetSpline(_spline(track.track))
    text: str = stage.GetRootLayer().ExportToString()
    return text
