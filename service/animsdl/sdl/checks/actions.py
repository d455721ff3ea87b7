"""Checks of declarations: NURBS curves, parameter curves, motion curves (reference §3).

Each check looks at whole arrays at once and only loops over the items it reports, so a file of
a million well-formed vertices costs a handful of numpy operations. Errors that make a
declaration unusable are added to its ``errors``; SDL321 for equal times is an error that
evaluation works around (the later vertex stands, the earlier is dropped), so it does not; the
checks that look at a vertex's neighbours look past a dropped one, as evaluation does.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..diagnostics import DiagnosticSink, SourceMap
from ..model import (
    VERTICAL_SLOPE,
    Curve,
    Document,
    MotionCurve,
    ParameterCurve,
    Tangent,
    location,
    slopes,
    span_end,
    span_start,
    with_errors,
)
from ..suggest import Vocabulary
from ..syntax.spans import ItemSpans

__all__ = ["SLOPE_TOLERANCE", "check_actions"]

#: Relative tolerance for comparing slopes: Alias writes tangents with five decimals.
SLOPE_TOLERANCE = 1e-4


def check_actions(doc: Document, sink: DiagnosticSink, locator: ItemSpans, source: SourceMap) -> None:
    for declaration in doc.declarations.values():
        if isinstance(declaration, Curve):
            _check_curve(declaration, sink, locator)
    curves = [d for d in doc.declarations.values() if isinstance(d, ParameterCurve)]
    _check_parameter_curves(curves, sink, locator)
    paths = _Paths(doc, sink, source)
    for declaration in doc.declarations.values():
        if isinstance(declaration, MotionCurve):
            paths.check(declaration)


def _fmt(value: float) -> str:
    return f"{value:.10g}"


def _check_curve(curve: Curve, sink: DiagnosticSink, locator: ItemSpans) -> None:
    mark = sink.mark()
    where = location(curve)
    degree, knots, cvs = curve.degree, curve.knots, curve.cvs
    n = len(cvs)
    counts_ok = False
    if degree is not None and curve.cvs_span is not None and curve.knots_span is not None:
        if n < degree + 1:
            span = curve.cvs_span
            sink.add(
                "SDL313",
                span_start(span),
                span_end(span),
                name=curve.name,
                count=n,
                degree=degree,
                needed=degree + 1,
                where=where,
            )
        alias, full = n + degree - 1, n + degree + 1
        if n < degree + 1:
            pass  # the knot count follows from the CV count, which is already reported
        elif len(knots) == full:
            span = curve.knots_span
            sink.add("SDL315", span_start(span), span_end(span), name=curve.name, count=full, where=where)
            counts_ok = n >= degree + 1
        elif len(knots) != alias:
            span = curve.knots_span
            expected = f"{alias} (or {full} in the textbook form)"
            sink.add(
                "SDL311",
                span_start(span),
                span_end(span),
                name=curve.name,
                count=len(knots),
                cvs=n,
                degree=degree,
                expected=expected,
                where=where,
            )
        else:
            counts_ok = n >= degree + 1
    ordered = True
    if curve.knots_span is not None and len(knots) > 1:
        for i in np.flatnonzero(knots[1:] < knots[:-1]) + 1:
            ordered = False
            span = locator.item(curve.knots_span, int(i))
            sink.add(
                "SDL312",
                span_start(span),
                span_end(span),
                index=int(i),
                value=_fmt(knots[i]),
                previous=_fmt(knots[i - 1]),
                where=where,
            )
    if curve.cvs_span is not None:
        for i in np.flatnonzero(cvs[:, 3] <= 0):
            span = locator.argument(curve.cvs_span, int(i), 1)
            sink.add(
                "SDL314",
                span_start(span),
                span_end(span),
                index=int(i),
                name=curve.name,
                weight=_fmt(cvs[i, 3]),
                where=where,
            )
    # An unknown knot (an invalid number, reported where it is written) leaves no domain to judge.
    known = bool(np.isfinite(knots).all())
    if degree is not None and counts_ok and ordered and known and curve.knots_span is not None:
        _check_domain(curve, degree, sink, where)
    curve.errors = with_errors(curve.errors, sink.errors_since(mark))


def _check_domain(curve: Curve, degree: int, sink: DiagnosticSink, where: str) -> None:
    knots = curve.alias_knots()
    domain = curve.domain()
    assert domain is not None
    low, high = domain
    span = curve.knots_span
    assert span is not None
    if not low < high:
        sink.add(
            "SDL317",
            span_start(span),
            span_end(span),
            name=curve.name,
            low=_fmt(low),
            high=_fmt(high),
            where=where,
        )
        return
    inside = knots[(knots > low) & (knots < high)]
    values, multiplicity = np.unique(inside, return_counts=True)
    for value, count in zip(values[multiplicity > degree], multiplicity[multiplicity > degree], strict=True):
        sink.add(
            "SDL316",
            span_start(span),
            span_end(span),
            value=_fmt(float(value)),
            multiplicity=int(count),
            degree=degree,
            where=where,
        )


def _check_parameter_curves(curves: list[ParameterCurve], sink: DiagnosticSink, locator: ItemSpans) -> None:
    """All parameter curves at once: one array of every vertex, rows mapped back when reported.

    Files hold thousands of short curves, so checking them one by one would cost more in numpy
    call overhead than in arithmetic.
    """
    listed = [c for c in curves if c.cvs_span is not None]
    for curve in listed:
        if len(curve.times) == 0:
            sink.add(
                "SDL320",
                span_start(curve.name_span),
                span_end(curve.name_span),
                name=curve.name,
                where=location(curve),
            )
            curve.errors = with_errors(curve.errors, ("SDL320",))
    listed = [c for c in listed if len(c.times)]
    if not listed:
        return
    lengths = np.array([len(c.times) for c in listed])
    offsets = np.concatenate(([0], np.cumsum(lengths)))
    owner = np.repeat(np.arange(len(listed)), lengths)
    times = np.concatenate([c.times for c in listed])
    values = np.concatenate([c.values for c in listed])
    in_types = np.concatenate([c.in_types for c in listed])
    out_types = np.concatenate([c.out_types for c in listed])
    in_pairs = np.concatenate([c.in_tangents for c in listed])
    out_pairs = np.concatenate([c.out_tangents for c in listed])
    total = len(times)
    has_previous = np.ones(total, dtype=bool)
    has_previous[offsets[:-1]] = False
    has_next = _after(has_previous)
    has_next[-1] = False

    def report(code: str, rows: np.ndarray, argument: int | None, **fields: object) -> None:
        if not rows.any():  # the usual case: nothing to say, and nothing to prepare
            return
        variant = str(fields.pop("variant", "default"))
        columns = {k: v for k, v in fields.items() if isinstance(v, np.ndarray)}
        for row in np.flatnonzero(rows):
            curve = listed[owner[row]]
            index = int(row - offsets[owner[row]])
            assert curve.cvs_span is not None
            if argument is None:
                at = locator.item(curve.cvs_span, index)
            else:
                at = locator.argument(curve.cvs_span, index, argument)
            values_here: dict[str, Any] = {k: _fmt(float(v[row])) for k, v in columns.items()}
            plain: dict[str, Any] = {k: v for k, v in fields.items() if k not in columns}
            sink.add(
                code,
                span_start(at),
                span_end(at),
                variant=variant,
                where=location(curve),
                index=index,
                name=curve.name,
                **plain,
                **values_here,
            )
            if code in _BREAKING or (code == "SDL321" and variant == "default"):
                curve.errors = with_errors(curve.errors, (code,))

    previous_time = _before(times)
    steps = np.where(has_previous, times - previous_time, np.inf)
    report("SDL321", (steps == 0), 0, variant="equal", time=times, previous=previous_time)
    report("SDL321", (steps < 0), 0, time=times, previous=previous_time)
    # Of two vertices at one time the later stands: neighbours are looked for among those that do.
    dropped = _after(steps == 0) & has_next
    chord_in, chord_out, previous_out = _neighbours(~dropped, has_previous, times, values, out_types)
    in_slopes, out_slopes = slopes(in_pairs), slopes(out_pairs)
    for side, pairs, types, slope, chord, argument in (
        ("in", in_pairs, in_types, in_slopes, chord_in, 3),
        ("out", out_pairs, out_types, out_slopes, chord_out, 5),
    ):
        x, y = pairs[:, 0], pairs[:, 1]
        zero = (x == 0) & (y == 0)
        report("SDL323", zero, argument, side=side)
        report("SDL324", (x == 0) & ~zero, argument, side=side, slope=slope)
        with np.errstate(over="ignore"):
            steep = (x != 0) & (np.abs(y) >= VERTICAL_SLOPE * np.abs(x))
        report("SDL324", steep, argument, variant="steep", side=side, slope=slope)
        flat = (types == _FLAT) & ~zero & (np.abs(slope) > 1e-9)
        report("SDL325", flat, argument, variant="flat", side=side, slope=slope)
        linear = (types == _LINEAR) & ~zero & np.isfinite(chord) & ~_agree(slope, chord)
        report("SDL325", linear, argument, variant="linear", side=side, slope=slope, chord=chord)
    in_zero = (in_pairs == 0).all(axis=1)
    out_zero = (out_pairs == 0).all(axis=1)
    smooth = (in_types == _SMOOTH) & (out_types == _SMOOTH) & ~in_zero & ~out_zero
    smooth &= ~_agree(in_slopes, out_slopes)
    report("SDL325", smooth, None, variant="smooth", in_slope=in_slopes, out_slope=out_slopes)
    step_in = ~dropped & (previous_out >= 0) & (in_types == _STEP) & (previous_out != _STEP)
    report("SDL326", step_in, 2)


def _neighbours(
    stands: np.ndarray, has_previous: np.ndarray, times: np.ndarray, values: np.ndarray, out_types: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per vertex, the chord slopes to the standing vertices before and after it in its curve and
    the out-tangent type of the one before (-1 where none); NaN chords for a dropped vertex.

    ``has_previous`` is false at each curve's first vertex, which always stands (only the earlier
    of two equal times is dropped), so curves stay apart in the standing sequence.
    """
    rows = np.flatnonzero(stands)
    t, v, first = times[rows], values[rows], ~has_previous[rows]
    # Values and tangents may be any finite double: a chord or a product near the largest one
    # overflows to infinity, which compares as it should, so the overflow is not a problem.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        chord = np.where(first, np.nan, (v - _before(v)) / (t - _before(t)))
    after = _after(chord)
    after[_after(first)] = np.nan
    if len(after):
        after[-1] = np.nan
    chord_in, chord_out = np.full(len(times), np.nan), np.full(len(times), np.nan)
    chord_in[rows], chord_out[rows] = chord, after
    previous_out = np.full(len(times), -1, dtype=np.int64)
    previous_out[rows] = np.where(first, -1, _before(out_types[rows]))
    return chord_in, chord_out, previous_out


def _before(a: np.ndarray) -> np.ndarray:
    """``np.roll(a, 1)`` of a 1-D array (each element's predecessor, the last first), without
    the general-axis overhead of ``roll``, which a small file paid a dozen times."""
    return np.concatenate((a[-1:], a[:-1]))


def _after(a: np.ndarray) -> np.ndarray:
    """``np.roll(a, -1)`` of a 1-D array (each element's successor, the first last)."""
    return np.concatenate((a[1:], a[:1]))


_SMOOTH, _LINEAR, _FLAT, _STEP = (
    int(t) for t in (Tangent.SMOOTH, Tangent.LINEAR, Tangent.FLAT, Tangent.STEP)
)
#: Errors that leave a curve without a defined shape (equal times are worked around).
_BREAKING = frozenset({"SDL323"})


def _agree(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Slopes equal within SLOPE_TOLERANCE, relative to the larger (absolute below 1)."""
    scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1.0)
    with np.errstate(invalid="ignore", over="ignore"):
        return np.asarray(np.abs(a - b) <= SLOPE_TOLERANCE * scale)


class _Paths:
    """Motion curves against the curves they follow; what every check shares is made once."""

    __slots__ = ("_curves", "doc", "sink", "source")

    def __init__(self, doc: Document, sink: DiagnosticSink, source: SourceMap) -> None:
        self.doc = doc
        self.sink = sink
        self.source = source
        self._curves: Vocabulary | None = None

    def check(self, path: MotionCurve) -> None:
        if path.curve is None or path.curve_span is None:
            return
        doc, sink = self.doc, self.sink
        span = path.curve_span
        where = location(path)
        target = doc.find(path.curve)
        if target is None:
            hint = None if sink.full else self._curve_names().did_you_mean(path.curve)
            sink.add("SDL302", span_start(span), span_end(span), name=path.curve, hint=hint, where=where)
            path.errors = with_errors(path.errors, ("SDL302",))
        elif not isinstance(target, Curve):
            sink.add(
                "SDL333",
                span_start(span),
                span_end(span),
                name=path.name,
                target=path.curve,
                kind=target.kind,
                where=where,
            )
            path.errors = with_errors(path.errors, ("SDL333",))
        elif span_start(target.name_span) > span_start(span):
            line = self.source.position(span_start(target.name_span)).line
            sink.add(
                "SDL302",
                span_start(span),
                span_end(span),
                variant="later",
                name=path.curve,
                line=line,
                where=where,
            )
            path.errors = with_errors(path.errors, ("SDL302",))
        else:
            path.errors = with_errors(path.errors, target.errors)

    def _curve_names(self) -> Vocabulary:
        if self._curves is None:
            self._curves = Vocabulary(n for n, d in self.doc.declarations.items() if isinstance(d, Curve))
        return self._curves
