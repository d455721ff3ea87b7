"""Checks of declarations: NURBS curves, parameter curves, motion curves (reference §3).

Each check looks at whole arrays at once and only loops over the items it reports, so a file of
a million well-formed vertices costs a handful of numpy operations. Errors that make a
declaration unusable are added to its ``errors``; SDL321 for equal times is an error that
evaluation works around (the later vertex is dropped), so it does not.
"""

from __future__ import annotations

import numpy as np

from .diagnostics import DiagnosticSink, SourceMap
from .locate import Locator
from .model import Curve, Document, MotionCurve, ParameterCurve, Span, Tangent, slopes
from .suggest import did_you_mean

__all__ = ["check_actions", "SLOPE_TOLERANCE"]

#: Relative tolerance for comparing slopes: Alias writes tangents with five decimals.
SLOPE_TOLERANCE = 1e-4


def check_actions(doc: Document, sink: DiagnosticSink, locator: Locator) -> None:
    for declaration in doc.declarations.values():
        if isinstance(declaration, Curve):
            _check_curve(declaration, sink, locator)
        elif isinstance(declaration, ParameterCurve):
            _check_parameter_curve(declaration, sink, locator)
    for declaration in doc.declarations.values():
        if isinstance(declaration, MotionCurve):
            _check_motion_curve(declaration, doc, sink)


def _fmt(value: float) -> str:
    return f"{value:.10g}"


def _check_curve(curve: Curve, sink: DiagnosticSink, locator: Locator) -> None:
    mark = len(sink.error_codes)
    where = f"curve:{curve.name}"
    degree, knots, cvs = curve.degree, curve.knots, curve.cvs
    n = len(cvs)
    counts_ok = False
    if degree is not None and curve.cvs_span is not None and curve.knots_span is not None:
        if n < degree + 1:
            span = curve.cvs_span
            sink.add("SDL313", span.start, span.end, name=curve.name, count=n, degree=degree, needed=degree + 1, where=where)
        alias, full = n + degree - 1, n + degree + 1
        if n < degree + 1:
            pass  # the knot count follows from the CV count, which is already reported
        elif len(knots) == full:
            span = curve.knots_span
            sink.add("SDL315", span.start, span.end, name=curve.name, count=full, where=where)
            counts_ok = n >= degree + 1
        elif len(knots) != alias:
            span = curve.knots_span
            expected = f"{alias} (or {full} in the textbook form)"
            sink.add(
                "SDL311", span.start, span.end, name=curve.name, count=len(knots), cvs=n,
                degree=degree, expected=expected, where=where,
            )
        else:
            counts_ok = n >= degree + 1
    ordered = True
    if curve.knots_span is not None and len(knots) > 1:
        for i in np.flatnonzero(knots[1:] < knots[:-1]) + 1:
            ordered = False
            span = locator.item(curve.knots_span, int(i))
            sink.add(
                "SDL312", span.start, span.end, index=int(i), value=_fmt(knots[i]),
                previous=_fmt(knots[i - 1]), where=where,
            )
    if curve.cvs_span is not None:
        for i in np.flatnonzero(cvs[:, 3] <= 0):
            span = locator.argument(curve.cvs_span, int(i), 1)
            sink.add("SDL314", span.start, span.end, index=int(i), name=curve.name, weight=_fmt(cvs[i, 3]), where=where)
    if degree is not None and counts_ok and ordered and curve.knots_span is not None:
        _check_domain(curve, degree, sink, where)
    curve.errors |= sink.errors_since(mark)


def _check_domain(curve: Curve, degree: int, sink: DiagnosticSink, where: str) -> None:
    knots = alias_knots(curve)
    n = len(curve.cvs)
    low, high = knots[degree - 1], knots[n - 1]
    span = curve.knots_span
    assert span is not None
    if not low < high:
        sink.add("SDL317", span.start, span.end, name=curve.name, low=_fmt(low), high=_fmt(high), where=where)
        return
    inside = knots[(knots > low) & (knots < high)]
    values, multiplicity = np.unique(inside, return_counts=True)
    for value, count in zip(values[multiplicity > degree], multiplicity[multiplicity > degree], strict=True):
        sink.add(
            "SDL316", span.start, span.end, value=_fmt(float(value)), multiplicity=int(count),
            degree=degree, where=where,
        )


def alias_knots(curve: Curve) -> np.ndarray:
    """The knots in the Alias convention (n + degree - 1), dropping a textbook vector's ends."""
    if curve.degree is not None and len(curve.knots) == len(curve.cvs) + curve.degree + 1:
        return curve.knots[1:-1]
    return curve.knots


def _check_parameter_curve(curve: ParameterCurve, sink: DiagnosticSink, locator: Locator) -> None:
    mark = len(sink.error_codes)
    where = f"action:{curve.name}"
    times, values = curve.times, curve.values
    n = len(times)
    span = curve.cvs_span
    if span is None:
        return
    if n == 0:
        sink.add("SDL320", curve.name_span.start, curve.name_span.end, name=curve.name, where=where)
        curve.errors |= sink.errors_since(mark)
        return
    report = _Reporter(sink, locator, span, where)
    steps = np.diff(times)
    for i in np.flatnonzero(steps <= 0) + 1:
        variant = "equal" if times[i] == times[i - 1] else "default"
        report(
            "SDL321", i, 0, variant=variant, index=int(i), name=curve.name,
            time=_fmt(times[i]), previous=_fmt(times[i - 1]),
        )
    in_slopes, out_slopes = slopes(curve.in_tangents), slopes(curve.out_tangents)
    with np.errstate(divide="ignore", invalid="ignore"):
        chords = np.diff(values) / steps
    for side, pairs, types, slope, argument in (
        ("in", curve.in_tangents, curve.in_types, in_slopes, 3),
        ("out", curve.out_tangents, curve.out_types, out_slopes, 5),
    ):
        x, y = pairs[:, 0], pairs[:, 1]
        zero = (x == 0) & (y == 0)
        for i in np.flatnonzero(zero):
            report("SDL323", i, argument, side=side, index=int(i))
        for i in np.flatnonzero((x == 0) & ~zero):
            report("SDL324", i, argument, side=side, index=int(i), slope=_fmt(slope[i]))
        flat = (types == Tangent.FLAT) & ~zero & (np.abs(slope) > 1e-9)
        for i in np.flatnonzero(flat):
            report("SDL325", i, argument, variant="flat", side=side, index=int(i), slope=_fmt(slope[i]))
        chord = np.full(n, np.nan)
        if side == "in":
            chord[1:] = chords
        else:
            chord[:-1] = chords
        linear = (types == Tangent.LINEAR) & ~zero & np.isfinite(chord) & ~_agree(slope, chord)
        for i in np.flatnonzero(linear):
            report(
                "SDL325", i, argument, variant="linear", side=side, index=int(i),
                slope=_fmt(slope[i]), chord=_fmt(chord[i]),
            )
    in_zero = (curve.in_tangents == 0).all(axis=1)
    out_zero = (curve.out_tangents == 0).all(axis=1)
    smooth = (curve.in_types == Tangent.SMOOTH) & (curve.out_types == Tangent.SMOOTH)
    smooth &= ~in_zero & ~out_zero & ~_agree(in_slopes, out_slopes)
    for i in np.flatnonzero(smooth):
        at = locator.item(span, int(i))
        sink.add(
            "SDL325", at.start, at.end, variant="smooth", index=int(i),
            in_slope=_fmt(in_slopes[i]), out_slope=_fmt(out_slopes[i]), where=where,
        )
    step_in = np.zeros(n, dtype=bool)
    step_in[1:] = (curve.in_types[1:] == Tangent.STEP) & (curve.out_types[:-1] != Tangent.STEP)
    for i in np.flatnonzero(step_in):
        report("SDL326", i, 2, index=int(i))
    found = sink.errors_since(mark)
    # Equal times are worked around by evaluation; only decreasing ones break the curve.
    found.discard("SDL321")
    if np.any(steps < 0):
        found.add("SDL321")
    curve.errors |= found


def _agree(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Slopes equal within SLOPE_TOLERANCE, relative to the larger (absolute below 1)."""
    scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1.0)
    with np.errstate(invalid="ignore"):
        return np.asarray(np.abs(a - b) <= SLOPE_TOLERANCE * scale)


class _Reporter:
    """Reports a diagnostic at one argument of one vertex of a curve's list."""

    __slots__ = ("_sink", "_locator", "_span", "_where")

    def __init__(self, sink: DiagnosticSink, locator: Locator, span: Span, where: str) -> None:
        self._sink, self._locator, self._span, self._where = sink, locator, span, where

    def __call__(
        self, code: str, row: np.intp | int, argument: int, *, variant: str = "default", **fields: object
    ) -> None:
        at = self._locator.argument(self._span, int(row), argument)
        self._sink.add(code, at.start, at.end, variant=variant, where=self._where, **fields)


def _check_motion_curve(path: MotionCurve, doc: Document, sink: DiagnosticSink) -> None:
    if path.curve is None or path.curve_span is None:
        return
    span = path.curve_span
    where = f"action:{path.name}"
    target = doc.declarations.get(path.curve)
    if target is None:
        curves = [n for n, d in doc.declarations.items() if isinstance(d, Curve)]
        sink.add("SDL302", span.start, span.end, name=path.curve, hint=did_you_mean(path.curve, curves), where=where)
        path.errors.add("SDL302")
    elif not isinstance(target, Curve):
        sink.add("SDL333", span.start, span.end, name=path.name, target=path.curve, kind=target.kind, where=where)
        path.errors.add("SDL333")
    elif target.name_span.start > span.start:
        line = SourceMap(doc.text).position(target.name_span.start).line
        sink.add("SDL302", span.start, span.end, variant="later", name=path.curve, line=line, where=where)
        path.errors.add("SDL302")
    else:
        path.errors |= target.errors
