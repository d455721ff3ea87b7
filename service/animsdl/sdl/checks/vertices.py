"""Checks of parameter curves' vertices (reference §3.2): times in order, tangents usable and
consistent with their types.

Every parameter curve of a file is checked at once, on the vertices of all of them in one
sequence, rows mapped back to their curve when reported. Two paths find the same rows: numpy
over whole arrays, for files of thousands of curves or a million vertices, where checking them
one by one would cost more in numpy's overhead per call than in arithmetic; and Python floats,
for a file of a few dozen vertices, where that overhead (some forty calls of a microsecond or
more) is most of the check. Both do the same IEEE operations in the same order, and report the
same findings in the same order (the tests compare them on the corpus and on generated files).
Of two vertices at one time the later stands (SDL321 ``equal``): the checks that look at a
vertex's neighbours look past a dropped one, as evaluation does.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from typing import Any, TypeAlias

import numpy as np
import numpy.typing as npt

from ..codes import with_errors
from ..diagnostics import DiagnosticSink
from ..model import ParameterCurve, Tangent, location
from ..offsets import span_end, span_start
from ..slopes import VERTICAL_SLOPE, divide, slope, slopes
from ..syntax.spans import ItemSpans

__all__ = ["CHUNK_VERTICES", "SLOPE_TOLERANCE", "SMALL_VERTICES", "check_parameter_curves"]

#: Relative tolerance for comparing slopes: Alias writes tangents with five decimals.
SLOPE_TOLERANCE = 1e-4
#: Up to this many vertices in all, the checks run on Python floats.
SMALL_VERTICES = 64
#: Vertices checked together with array operations: the file's curves a run of whole curves
#: at a time, so the arrays of one run (a copy of its rows and a dozen columns worked out from
#: them) are what the checks hold, not those of every vertex of the file at once (7 MB for a
#: 2 MB file of one-vertex curves). Findings are reported run after run.
CHUNK_VERTICES = 16_384

#: What one check found: its code, the rows (in order), the argument of the vertex it points at
#: (None: the whole vertex) and the message's fields, a column (one value per row) or one value.
_Rows: TypeAlias = Sequence[int] | npt.NDArray[Any]
_Finding: TypeAlias = tuple[str, _Rows, int | None, dict[str, Any]]

_SMOOTH, _LINEAR, _FLAT, _STEP = (
    int(t) for t in (Tangent.SMOOTH, Tangent.LINEAR, Tangent.FLAT, Tangent.STEP)
)
#: Errors that leave a curve without a defined shape (equal times are worked around).
_BREAKING = frozenset({"SDL323"})


def _fmt(value: float) -> str:
    return f"{value:.10g}"


def check_parameter_curves(curves: list[ParameterCurve], sink: DiagnosticSink, locator: ItemSpans) -> None:
    """Report every finding of the vertices of ``curves``, a run of whole curves of at most
    ``CHUNK_VERTICES`` at a time, on Python floats when a run has at most ``SMALL_VERTICES``
    (both read at each call: the tests set them to take either path)."""
    listed: list[ParameterCurve] = []
    counts: list[int] = []
    for curve in curves:
        if curve.cvs_span is None:
            continue
        count = len(curve.numbers)
        if count:
            listed.append(curve)
            counts.append(count)
            continue
        sink.add(
            "SDL320",
            span_start(curve.name_span),
            span_end(curve.name_span),
            name=curve.name,
            where=location(curve),
        )
        curve.errors = with_errors(curve.errors, ("SDL320",))
    if not listed:
        return
    for part, offsets in _runs(listed, counts, CHUNK_VERTICES):
        small = int(offsets[-1]) <= SMALL_VERTICES
        findings = _plain_findings(part) if small else _array_findings(part, np.asarray(offsets))
        for code, rows, argument, fields in findings:
            if len(rows):  # the usual case: nothing to say, and nothing to prepare
                _report(code, rows, argument, fields, part, offsets, sink, locator)


def _runs(
    listed: list[ParameterCurve], counts: list[int], most: int
) -> Iterator[tuple[list[ParameterCurve], Sequence[int] | npt.NDArray[np.int64]]]:
    """Runs of whole curves of at most ``most`` vertices (or one curve with more), each with
    where its curves' rows start among its rows, and their end. A file that is one run (the
    usual) gets a list, with no array to make; a larger one an array of offsets (a list of
    ints was 36 bytes a curve, a tenth of a file of one-vertex curves at its peak)."""
    total = sum(counts)
    if total <= most:
        yield listed, [0, *itertools.accumulate(counts)]
        return
    offsets = np.zeros(len(counts) + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    first = 0
    while first < len(listed):
        end = max(first + 1, int(np.searchsorted(offsets, offsets[first] + most, side="right")) - 1)
        yield listed[first:end], offsets[first : end + 1] - offsets[first]
        first = end


def _report(
    code: str,
    rows: _Rows,
    argument: int | None,
    fields: dict[str, Any],
    listed: list[ParameterCurve],
    offsets: Sequence[int] | npt.NDArray[np.int64],
    sink: DiagnosticSink,
    locator: ItemSpans,
) -> None:
    variant = str(fields.get("variant", "default"))
    columns = {k: v for k, v in fields.items() if isinstance(v, (np.ndarray, list))}
    plain: dict[str, Any] = {k: v for k, v in fields.items() if k not in columns and k != "variant"}
    starts = np.asarray(offsets)
    owners = np.searchsorted(starts, rows, side="right") - 1  # each row's curve, at once
    for row, owner, first in zip(rows, owners.tolist(), starts[owners].tolist(), strict=True):
        curve = listed[owner]
        index = int(row) - first
        assert curve.cvs_span is not None
        if argument is None:
            at = locator.item(curve.cvs_span, index)
        else:
            at = locator.argument(curve.cvs_span, index, argument)
        values_here: dict[str, Any] = {k: _fmt(float(v[row])) for k, v in columns.items()}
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


def _array_findings(listed: list[ParameterCurve], offsets: npt.NDArray[np.int64]) -> Iterator[_Finding]:
    """The findings over whole arrays (numpy)."""
    # Every curve's rows in one array each, the columns views of them: a column at a time made
    # a view a curve first (six lists of them, a file of small curves' largest cost here).
    numbers = np.concatenate([c.numbers for c in listed])
    words = np.concatenate([c.words for c in listed])
    times, values, in_pairs, out_pairs = numbers[:, 0], numbers[:, 1], numbers[:, 2:4], numbers[:, 4:6]
    in_types, out_types = words[:, 0], words[:, 1]
    total = len(times)
    has_previous = np.ones(total, dtype=bool)
    has_previous[offsets[:-1]] = False
    has_next = _after(has_previous)
    has_next[-1] = False

    previous_time = _before(times)
    with np.errstate(over="ignore", invalid="ignore"):  # times near the largest double: infinite steps
        steps = np.where(has_previous, times - previous_time, np.inf)
    yield (
        "SDL321",
        np.flatnonzero(steps == 0),
        0,
        {"variant": "equal", "time": times, "previous": previous_time},
    )
    yield "SDL321", np.flatnonzero(steps < 0), 0, {"time": times, "previous": previous_time}
    dropped = _after(steps == 0) & has_next
    chord_in, chord_out, previous_out = _neighbours(~dropped, has_previous, times, values, out_types)
    in_slopes, out_slopes = slopes(in_pairs), slopes(out_pairs)
    for side, pairs, types, slope_, chord, argument in (
        ("in", in_pairs, in_types, in_slopes, chord_in, 3),
        ("out", out_pairs, out_types, out_slopes, chord_out, 5),
    ):
        x, y = pairs[:, 0], pairs[:, 1]
        zero = (x == 0) & (y == 0)
        yield "SDL323", np.flatnonzero(zero), argument, {"side": side}
        yield "SDL324", np.flatnonzero((x == 0) & ~zero), argument, {"side": side, "slope": slope_}
        with np.errstate(over="ignore"):
            steep = (x != 0) & (np.abs(y) >= VERTICAL_SLOPE * np.abs(x))
        yield "SDL324", np.flatnonzero(steep), argument, {"variant": "steep", "side": side, "slope": slope_}
        flat = (types == _FLAT) & ~zero & (np.abs(slope_) > 1e-9)
        yield "SDL325", np.flatnonzero(flat), argument, {"variant": "flat", "side": side, "slope": slope_}
        linear = (types == _LINEAR) & ~zero & np.isfinite(chord) & ~_agree(slope_, chord)
        fields = {"variant": "linear", "side": side, "slope": slope_, "chord": chord}
        yield "SDL325", np.flatnonzero(linear), argument, fields
    in_zero = (in_pairs == 0).all(axis=1)
    out_zero = (out_pairs == 0).all(axis=1)
    smooth = (in_types == _SMOOTH) & (out_types == _SMOOTH) & ~in_zero & ~out_zero
    smooth &= ~_agree(in_slopes, out_slopes)
    fields = {"variant": "smooth", "in_slope": in_slopes, "out_slope": out_slopes}
    yield "SDL325", np.flatnonzero(smooth), None, fields
    step_in = ~dropped & (previous_out >= 0) & (in_types == _STEP) & (previous_out != _STEP)
    yield "SDL326", np.flatnonzero(step_in), 2, {}


def _neighbours(
    stands: np.ndarray, has_previous: np.ndarray, times: np.ndarray, values: np.ndarray, out_types: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per vertex, the chord slopes to the standing vertices before and after it in its curve and
    the out-tangent type of the one before (-1 where none); NaN chords for a dropped vertex.

    ``has_previous`` is false at each curve's first vertex. That vertex is dropped when the next
    has its time (the later of two stands), so a curve's first *standing* vertex is the one whose
    curve differs from that of the standing vertex before it: it has no chord in, and the one
    before has none out, so curves stay apart in the standing sequence.
    """
    rows = np.flatnonzero(stands)
    curve = np.cumsum(~has_previous)[rows]
    first = np.ones(len(rows), dtype=bool)
    first[1:] = curve[1:] != curve[:-1]
    t, v = times[rows], values[rows]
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


def _agree(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Slopes equal within SLOPE_TOLERANCE, relative to the larger (absolute below 1)."""
    scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1.0)
    with np.errstate(invalid="ignore", over="ignore"):
        return np.asarray(np.abs(a - b) <= SLOPE_TOLERANCE * scale)


#: The findings of ``_array_findings`` in the order it yields them, for the plain path: the
#: code, the argument pointed at, the fields every row shares, and the fields taken per row
#: (field name → column name, the columns ``_plain_columns`` makes when something is found).
_PLAIN_KINDS: tuple[tuple[str, int | None, dict[str, Any], dict[str, str]], ...] = (
    ("SDL321", 0, {"variant": "equal"}, {"time": "times", "previous": "previous"}),
    ("SDL321", 0, {}, {"time": "times", "previous": "previous"}),
    *(
        kind
        for side, argument in (("in", 3), ("out", 5))
        for kind in (
            ("SDL323", argument, {"side": side}, {}),
            ("SDL324", argument, {"side": side}, {"slope": f"{side}_slopes"}),
            ("SDL324", argument, {"variant": "steep", "side": side}, {"slope": f"{side}_slopes"}),
            ("SDL325", argument, {"variant": "flat", "side": side}, {"slope": f"{side}_slopes"}),
            (
                "SDL325",
                argument,
                {"variant": "linear", "side": side},
                {"slope": f"{side}_slopes", "chord": f"chord_{side}"},
            ),
        )
    ),
    ("SDL325", None, {"variant": "smooth"}, {"in_slope": "in_slopes", "out_slope": "out_slopes"}),
    ("SDL326", 2, {}, {}),
)

_EQUAL, _BACKWARDS, _IN, _OUT, _SMOOTH_KIND, _STEP_KIND = 0, 1, 2, 7, 12, 13
#: Offsets of one side's kinds from ``_IN`` or ``_OUT``.
_ZERO, _VERTICAL, _STEEP, _FLAT_KIND, _LINEAR_KIND = range(5)


def _plain_findings(listed: list[ParameterCurve]) -> Iterator[_Finding]:
    """The findings of ``_array_findings``, on Python floats, in the same order (kind by kind,
    each kind's rows in order), yielded only for kinds that found a row.

    One pass over the rows finds what looks at a vertex alone, with a cheap test first: a
    tangent neither vertical, steep nor TAN_FLAT has nothing to say alone, and two equal pairs
    have equal slopes. Chords and the tangent type before (TAN_LINEAR, TAN_STEP) need the
    standing neighbours, worked out only for a file that has one of those types; the columns
    a message quotes are made only when something is found.
    """
    found: dict[int, list[int]] = {}
    neighbours = False
    row = 0
    for curve in listed:
        # The rows at once (two calls a curve, not a view and a call a column).
        words = curve.words.tolist()
        previous: float | None = None  # the first vertex has no step: never equal, never backwards
        for (time, _, in_x, in_y, out_x, out_y), (in_type, out_type) in zip(
            curve.numbers.tolist(), words, strict=True
        ):
            if previous is not None and not time - previous > 0:
                step = time - previous
                if step == 0:
                    found.setdefault(_EQUAL, []).append(row)
                elif step < 0:
                    found.setdefault(_BACKWARDS, []).append(row)
            previous = time
            # Plain: neither vertical nor steep, so its slope is y / x (``slope`` has no clamp to apply).
            in_plain = not (in_x == 0 or abs(in_y) >= VERTICAL_SLOPE * abs(in_x))
            out_plain = not (out_x == 0 or abs(out_y) >= VERTICAL_SLOPE * abs(out_x))
            if not in_plain or in_type == _FLAT:
                _plain_tangent(found, row, in_x, in_y, in_type, _IN)
            if not out_plain or out_type == _FLAT:
                _plain_tangent(found, row, out_x, out_y, out_type, _OUT)
            if in_type == _SMOOTH and out_type == _SMOOTH and (in_x != out_x or in_y != out_y):
                if in_plain and out_plain:
                    agree = _agrees(in_y / in_x + 0.0, out_y / out_x + 0.0)
                else:  # a zero pair has no slope to compare
                    agree = (
                        (in_x == 0 and in_y == 0)
                        or (out_x == 0 and out_y == 0)
                        or _agrees(slope(in_x, in_y), slope(out_x, out_y))
                    )
                if not agree:
                    found.setdefault(_SMOOTH_KIND, []).append(row)
            row += 1
        neighbours = neighbours or any(a in (_LINEAR, _STEP) or b == _LINEAR for a, b in words)
    if not found and not neighbours:
        return  # the usual case: nothing to say, and nothing to prepare
    columns = _plain_columns(listed)
    if neighbours:
        _plain_neighbours(columns, found)
    for kind in sorted(found):
        code, argument, fields, per_row = _PLAIN_KINDS[kind]
        yield (
            code,
            found[kind],
            argument,
            fields | {name: columns[column] for name, column in per_row.items()},
        )


def _plain_tangent(found: dict[int, list[int]], row: int, x: float, y: float, kind: int, side: int) -> None:
    """A tangent's own findings (SDL323, SDL324, SDL325 ``flat``) under ``side``."""
    zero = x == 0 and y == 0
    if zero:
        found.setdefault(side + _ZERO, []).append(row)
    elif x == 0:
        found.setdefault(side + _VERTICAL, []).append(row)
    elif abs(y) >= VERTICAL_SLOPE * abs(x):
        found.setdefault(side + _STEEP, []).append(row)
    if kind == _FLAT and not zero and abs(slope(x, y)) > 1e-9:
        found.setdefault(side + _FLAT_KIND, []).append(row)


def _plain_columns(listed: list[ParameterCurve]) -> dict[str, list[Any]]:
    """The vertices of every curve in one sequence, as Python lists, and the values the messages
    quote: each time's predecessor (wrapping at the start, as ``_before``) and the slopes."""
    columns: dict[str, list[Any]] = {
        name: [] for name in ("times", "values", "in_types", "out_types", "in_pairs", "out_pairs", "first")
    }
    for curve in listed:
        rows, words = curve.numbers.tolist(), curve.words.tolist()
        columns["times"] += [row[0] for row in rows]
        columns["values"] += [row[1] for row in rows]
        columns["in_types"] += [word[0] for word in words]
        columns["out_types"] += [word[1] for word in words]
        columns["in_pairs"] += [row[2:4] for row in rows]
        columns["out_pairs"] += [row[4:6] for row in rows]
        columns["first"] += [True] + [False] * (len(rows) - 1)
    times = columns["times"]
    columns["previous"] = [times[r - 1] for r in range(len(times))]
    columns["in_slopes"] = [slope(x, y) for x, y in columns["in_pairs"]]
    columns["out_slopes"] = [slope(x, y) for x, y in columns["out_pairs"]]
    return columns


def _plain_neighbours(columns: dict[str, list[Any]], found: dict[int, list[int]]) -> None:
    """``_neighbours`` on Python floats (the chords, added to ``columns``), and the findings that
    need them (SDL325 ``linear``, SDL326): the standing vertices in one sequence, each one's
    predecessor the one before it (the last for the first, as ``_before`` wraps)."""
    times, values, first = columns["times"], columns["values"], columns["first"]
    in_types, out_types = columns["in_types"], columns["out_types"]
    rows = range(len(times))
    last = len(times) - 1
    dropped = [r < last and not first[r + 1] and times[r + 1] - times[r] == 0 for r in rows]
    stands = [r for r in rows if not dropped[r]]
    curve = list(itertools.accumulate(first))  # each row's curve, counted by its first rows
    leads = [i == 0 or curve[r] != curve[stands[i - 1]] for i, r in enumerate(stands)]
    chords = [
        math.nan if lead else divide(values[r] - values[p], times[r] - times[p])
        for r, p, lead in zip(stands, [stands[-1], *stands[:-1]], leads, strict=True)
    ]
    chord_in, chord_out = [math.nan] * len(times), [math.nan] * len(times)
    previous_out = [-1] * len(times)
    for i, r in enumerate(stands):
        chord_in[r] = chords[i]
        following = i + 1 < len(stands) and not leads[i + 1]
        chord_out[r] = chords[i + 1] if following else math.nan
        previous_out[r] = -1 if leads[i] else out_types[stands[i - 1]]
    columns["chord_in"], columns["chord_out"] = chord_in, chord_out
    for side, types, pairs, slopes_, chord in (
        (_IN, in_types, columns["in_pairs"], columns["in_slopes"], chord_in),
        (_OUT, out_types, columns["out_pairs"], columns["out_slopes"], chord_out),
    ):
        linear = [
            r
            for r in rows
            if types[r] == _LINEAR
            and pairs[r] != [0, 0]
            and math.isfinite(chord[r])
            and not _agrees(slopes_[r], chord[r])
        ]
        if linear:
            found[side + _LINEAR_KIND] = linear
    step_in = [
        r
        for r in rows
        if not dropped[r] and previous_out[r] >= 0 and in_types[r] == _STEP and previous_out[r] != _STEP
    ]
    if step_in:
        found[_STEP_KIND] = step_in


def _agrees(a: float, b: float) -> bool:
    """``_agree`` of two floats: NaN agrees with nothing (numpy's maximum propagates it; here the
    difference is NaN, which compares false). The scale is at least 1: a difference within the
    tolerance agrees without it."""
    difference = abs(a - b)
    return difference <= SLOPE_TOLERANCE or difference <= SLOPE_TOLERANCE * max(abs(a), abs(b), 1.0)
