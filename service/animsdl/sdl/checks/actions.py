"""Checks of declarations: NURBS curves, parameter curves (their vertices in ``vertices``),
motion curves (reference §3).

Each check looks at whole arrays at once and only loops over the items it reports, so a file of
a million well-formed CVs costs a handful of numpy operations. Errors that make a declaration
unusable are added to its ``errors``; SDL321 for equal times is an error that evaluation works
around (the later vertex stands, the earlier is dropped), so it does not.
"""

from __future__ import annotations

import math

import numpy as np

from ..codes import with_errors
from ..diagnostics import DiagnosticSink, SourceMap
from ..model import Curve, Document, FloatArray, MotionCurve, ParameterCurve, location
from ..offsets import span_end, span_start
from ..suggest import Vocabulary
from ..syntax.spans import ItemSpans
from .vertices import check_parameter_curves

__all__ = ["SMALL_ITEMS", "check_actions"]

#: Up to this many knots and CVs, a curve is checked on Python floats: the same comparisons,
#: the same findings, where numpy's cost per call is most of the check.
SMALL_ITEMS = 64


def check_actions(doc: Document, sink: DiagnosticSink, locator: ItemSpans, source: SourceMap) -> None:
    """NURBS curves, then parameter curves, then motion curves (which take on the errors of the
    curves they follow), each kind in file order."""
    nurbs: list[Curve] = []
    curves: list[ParameterCurve] = []
    paths: list[MotionCurve] = []
    for declaration in doc.declarations.values():
        if isinstance(declaration, ParameterCurve):
            curves.append(declaration)
        elif isinstance(declaration, Curve):
            nurbs.append(declaration)
        elif isinstance(declaration, MotionCurve):
            paths.append(declaration)
    for curve in nurbs:
        _check_curve(curve, sink, locator)
    check_parameter_curves(curves, sink, locator)
    if paths:
        followed = _Paths(doc, sink, source)
        for path in paths:
            followed.check(path)


def _fmt(value: float) -> str:
    return f"{value:.10g}"


def _check_curve(curve: Curve, sink: DiagnosticSink, locator: ItemSpans) -> None:
    mark = sink.mark()
    where = location(curve)
    degree, knots, cvs = curve.degree, curve.knots, curve.cvs
    n = len(cvs)
    small = len(knots) + n <= SMALL_ITEMS
    # A small curve's knots as Python floats, once for every check that reads them.
    plain = knots.tolist() if small else None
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
        for i in _unordered(knots, plain):
            ordered = False
            span = locator.item(curve.knots_span, i)
            sink.add(
                "SDL312",
                span_start(span),
                span_end(span),
                index=i,
                value=_fmt(knots[i]),
                previous=_fmt(knots[i - 1]),
                where=where,
            )
    if curve.cvs_span is not None:
        for i in _weightless(cvs, small):
            span = locator.argument(curve.cvs_span, i, 1)
            sink.add(
                "SDL314",
                span_start(span),
                span_end(span),
                index=i,
                name=curve.name,
                weight=_fmt(cvs[i, 3]),
                where=where,
            )
    # An unknown knot (an invalid number, reported where it is written) leaves no domain to judge.
    known = all(map(math.isfinite, plain)) if plain is not None else bool(np.isfinite(knots).all())
    if degree is not None and counts_ok and ordered and known and curve.knots_span is not None:
        _check_domain(curve, degree, sink, where, plain)
    if sink.mark() != mark:
        curve.errors = with_errors(curve.errors, sink.errors_since(mark))


def _unordered(knots: FloatArray, plain: list[float] | None) -> list[int]:
    """The index of every knot below the one before it (SDL312); ``plain``: the knots as Python
    floats, for a small curve."""
    if plain is not None:
        return [i for i in range(1, len(plain)) if plain[i] < plain[i - 1]]
    return [int(i) for i in np.flatnonzero(knots[1:] < knots[:-1]) + 1]


def _weightless(cvs: FloatArray, small: bool) -> list[int]:
    """The index of every CV whose weight is not positive (SDL314)."""
    if small:
        return [i for i, weight in enumerate(cvs[:, 3].tolist()) if weight <= 0]
    return [int(i) for i in np.flatnonzero(cvs[:, 3] <= 0)]


def _check_domain(
    curve: Curve, degree: int, sink: DiagnosticSink, where: str, plain: list[float] | None
) -> None:
    """SDL317 for an empty domain, SDL316 for an inner knot repeated past the degree (the knots
    in order and their count sound); ``plain``: the knots as written, as Python floats."""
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
    if plain is not None and _longest_inner_run(plain, low, high) <= degree:
        return  # no inner knot repeated past the degree: nothing to report, and nothing to sort
    knots = curve.alias_knots()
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


def _longest_inner_run(knots: list[float], low: float, high: float) -> int:
    """The largest multiplicity of a knot strictly inside ``(low, high)``, the knots in order:
    equal knots are next to each other (a textbook vector's two extra ends are never inside)."""
    longest = run = 0
    previous = math.nan
    for knot in knots:
        if low < knot < high:
            run = run + 1 if knot == previous else 1
            longest = max(longest, run)
            previous = knot
    return longest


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
