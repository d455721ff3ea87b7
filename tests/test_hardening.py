"""What keeps hostile and large input cheap, pinned where it is deterministic.

The hardening target (at most 1 s of CPU per MB, 20 bytes of memory per input byte) is measured
by ``bench/hardening.py`` and ``bench/hostile.py``; time is never asserted here. What is asserted
is what makes it cheap: how many objects are made past the diagnostic limit, and the peak of
traced memory (which, unlike time, does not depend on the machine).
"""

from __future__ import annotations

import gc
import json
import random
import tracemalloc
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numpy as np
import pytest

from animsdl.documents import ValidationReport, validation_report
from animsdl.operations import Reading, Source, render_report, validate
from animsdl.render import RenderContext
from animsdl.render.sarif import render_sarif
from animsdl.sdl import catalogue, diagnostics
from animsdl.sdl.evaluate import series
from animsdl.sdl.evaluate.nurbs import Nurbs
from animsdl.sdl.evaluate.paths import PathEvaluator
from animsdl.sdl.model import NO_VERTEX_NUMBERS, Curve, Extrapolation, ParameterCurve, Tangent
from animsdl.sdl.offsets import make_span, make_spans, span_bounds, span_end, span_start
from animsdl.sdl.reading import Limits, Result, read
from animsdl.sdl.skipped import Skipped, SkippedList

MB = 1 << 20


@contextmanager
def traced() -> Iterator[Callable[[], int]]:
    """The peak of traced memory within the block, in bytes (read it after the block)."""
    peak = [0]
    tracemalloc.start()
    try:
        yield lambda: peak[0]
        peak[0] = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def _long_curve(cvs: int) -> Curve:
    """A cubic NURBS of ``cvs`` CVs as long motion paths are written (random walk, mixed weights)."""
    rng = random.Random(7)
    points = np.cumsum([[rng.uniform(-1, 1) for _ in range(3)] for _ in range(cvs)], axis=0)
    weights = np.array([[rng.choice((1.0, 0.5, 2.0))] for _ in range(cvs)])
    knots = np.array([0.0] * 2 + list(range(cvs - 2)) + [cvs - 3.0] * 2)
    return Curve(
        "p", make_span(0, 0), make_span(0, 0), degree=3, knots=knots, cvs=np.hstack([points, weights])
    )


def test_a_long_motion_path_is_measured_in_bounded_blocks() -> None:
    """A path of 20,000 CVs starts its arc length with 20,000 pieces of 65 nodes: evaluated at
    once they held 185 MB; in blocks the whole set-up stays a small multiple of the CVs' arrays."""
    curve = _long_curve(20_000)
    with traced() as peak:
        PathEvaluator(Nurbs(curve), Extrapolation.CONSTANT, Extrapolation.LINEAR)
    assert peak() < 80 * MB


def test_blocks_change_no_value(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each piece's series is its own: the arc length built in blocks is the one built at once,
    to the bit."""
    curve = _long_curve(600)
    percents = np.linspace(-10.0, 110.0, 997)
    monkeypatch.setattr(series, "_BLOCK", 97)
    blocked = PathEvaluator(Nurbs(curve), Extrapolation.CONSTANT, Extrapolation.LINEAR)
    monkeypatch.setattr(series, "_BLOCK", 1 << 30)
    whole = PathEvaluator(Nurbs(curve), Extrapolation.CONSTANT, Extrapolation.LINEAR)
    assert blocked.length == whole.length
    assert blocked(percents).tobytes() == whole(percents).tobytes()


def _report(files: dict[str, str]) -> ValidationReport:
    return validate([Source(path, text.encode()) for path, text in files.items()], Reading())


_VARIED = {
    "a.sdl": "DEFINITION\nscalar d = 1;\nscalar d = 2;\nscalar e = f;\nscalar g = 1 @;\nscalar “q” = 1;\n",
    "dir/b.sdl": 'HIERARCHY\n{ type "Dag Node" (); channel "X Translat" (act); }\n}\n',
    "clean.sdl": "DEFINITION\nscalar s = 1;\n",
}


@pytest.mark.parametrize("files", [_VARIED, {"clean.sdl": "DEFINITION\nscalar s = 1;\n"}])
def test_sarif_is_written_as_the_standard_encoder_indents_it(files: dict[str, str]) -> None:
    """Results are written as text one by one; the log reads back to itself under
    ``json.dumps(indent=2)``, so it is exactly what that encoder writes (related locations,
    logical locations, hints, non-ASCII text, several files, no results at all)."""
    text = render_report(_report(files), "sarif", RenderContext())
    assert text == json.dumps(json.loads(text), indent=2) + "\n"


def test_sarif_holds_about_its_text_per_result() -> None:
    """Ten thousand results: the standard encoder's pieces held about 9 KB a result until the
    end; written one by one the peak is the results' text and the final string."""
    report = _report({"e.sdl": "DEFINITION\n" + "scalar = ;\n" * 12_000})
    with traced() as peak:
        text = render_report(report, "sarif", RenderContext())
    assert peak() < 4 * len(text)


def test_listed_diagnostics_share_their_models_field_sets() -> None:
    """A listed diagnostic is four models (itself, its range, two positions); each made its own
    set of the fields given (14 MB for ten thousand), they now share one per model."""
    report = _report({"e.sdl": "DEFINITION\n" + "scalar = ;\n" * 100})
    first, second = report.files[0].diagnostics[:2]
    assert first.model_fields_set is second.model_fields_set
    assert first.range.model_fields_set is second.range.model_fields_set
    assert first.range.start.model_fields_set is second.range.end.model_fields_set


#: A line of each kind the hostile bench repeats, and one of each other common slip.
_ERROR_LINES = [
    "scalar = ;\n",
    "scalar a{i} = ;\n",
    "scalar a{i} = 1 @;\n",
    "scalar a{i} = 1\n",
    "scalar a{i} = b{i};\n",
    "scalar d = 1;\n",
    "scalar a{i} = 1e999;\n",
    "}}\n",
    "light spot{i} (1, 2);\n",
    "scalar a{i} = 1 :: 2;\n",
]


@pytest.mark.parametrize("line", _ERROR_LINES)
def test_past_the_limit_problems_are_counted_not_described(
    line: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Past the listing limit no Diagnostic, message or hint is made: with a limit of 50, a
    file of 2,000 such lines makes 50 Diagnostic objects (and the closing SDL209), and counts
    every problem as a limit of 10,000 lists them."""
    made = [0]
    real = diagnostics.Diagnostic

    def counted(*args: object, **kwargs: object) -> diagnostics.Diagnostic:
        made[0] += 1
        return real(*args, **kwargs)

    text = "DEFINITION\n" + "".join(line.format(i=i) for i in range(2000))
    listed = read(text, "e.sdl", Limits(max_diagnostics=10_000))
    monkeypatch.setattr(diagnostics, "Diagnostic", counted)
    monkeypatch.setattr(catalogue.Rule, "message", _no_message(catalogue.Rule.message))
    limited = read(text, "e.sdl", Limits(max_diagnostics=50))
    assert made[0] <= 51
    assert limited.diagnostics[-1].code == "SDL209"
    counts = limited.counts()
    counts[limited.diagnostics[-1].severity] -= 1
    assert counts == listed.counts()
    assert set(limited.diagnostics[:-1]) <= set(listed.diagnostics)


def _no_message(real: Callable[..., str]) -> Callable[..., str]:
    """``Rule.message``, counted: only the listed diagnostics and SDL209 may ask for one."""
    calls = [0]

    def message(self: catalogue.Rule, variant: str = "default", **fields: object) -> str:
        calls[0] += 1
        assert calls[0] <= 51, "a message was written for a diagnostic past the limit"
        return real(self, variant, **fields)

    return message


def _kept(text: str) -> tuple[Result, int]:
    """The file read (listing 50 diagnostics) and the traced bytes its result keeps."""
    gc.collect()
    tracemalloc.start()
    try:
        result = read(text, "e.sdl", Limits(max_diagnostics=50))
        gc.collect()
        return result, tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()


def test_a_declaration_costs_a_bounded_number_of_bytes() -> None:
    """A file of one broken declaration a line (``scalar a1 = ;``) keeps a ``Scalar`` for each:
    its name, two spans and an entry of the declarations. Spans are plain ints (an ``int``
    subclass is tracked by the garbage collector: 64 traced bytes where an int takes 32, which
    put this at 260 bytes). Measured in traced bytes kept by the result, not in time."""
    count = 20_000
    result, kept = _kept("DEFINITION\n" + "".join(f"scalar a{i} = ;\n" for i in range(count)))
    assert result.document is not None
    declarations = result.document.declarations
    assert len(declarations) == count
    assert all(type(d.span) is int and type(d.name_span) is int for d in declarations.values())
    assert kept / count <= 224, f"{kept / count:.1f} bytes a declaration"


def test_a_small_parameter_curve_keeps_its_rows_and_no_view_of_a_column() -> None:
    """A file of one-vertex curves (each broken, ``pv(1, 0)``) keeps a ``ParameterCurve`` for
    each: its rows are two views of the file's held rows, and its columns (``times``, the
    tangent pairs and types) views made when asked for. Six views kept a curve put this at
    1,080 traced bytes, and the reading's peak at 1,522 (each list's entry, a ``partial`` and
    a list of parts, held to the end of the file beside the arrays made from it). Measured in
    traced bytes, not in time."""
    count = 20_000
    text = "DEFINITION\n" + "".join(f"parameter_curve p{i} ( cvs = ( pv(1, 0) ) );\n" for i in range(count))
    gc.collect()
    tracemalloc.start()
    try:
        result = read(text, "e.sdl", Limits(max_diagnostics=50))
        gc.collect()
        kept, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert result.document is not None
    curves = list(result.document.declarations.values())
    assert len(curves) == count and all(isinstance(c, ParameterCurve) for c in curves)
    assert kept / count <= 650, f"{kept / count:.1f} bytes a curve"
    assert peak / count <= 1_000, f"a peak of {peak / count:.1f} bytes a curve"


def test_an_empty_list_keeps_the_shared_empty_rows() -> None:
    """A curve whose list is empty (``pc pN(cvs=());``, SDL320) keeps its kind's shared empty
    rows: an array of its own for each empty list was two objects and 258 traced bytes, which
    put a file of them at 586 bytes a curve. Measured in traced bytes kept by the result."""
    count = 20_000
    result, kept = _kept("DEFINITION\n" + "".join(f"pc p{i}(cvs=());\n" for i in range(count)))
    assert result.document is not None
    curves = list(result.document.declarations.values())
    assert len(curves) == count and all(isinstance(c, ParameterCurve) and not len(c.numbers) for c in curves)
    assert {id(c.numbers) for c in curves} == {id(NO_VERTEX_NUMBERS)}
    assert kept / count <= 360, f"{kept / count:.1f} bytes a curve"


def test_a_named_cv_keeps_its_row_in_the_array_of_its_kind() -> None:
    """A file of named CVs (``cv uN ((1, 2, 3), 1);``) keeps an ``Item`` for each, its row one of
    an array of the file's named CVs: an array of its own was 144 traced bytes, a view 112, and
    the file kept 385 bytes a CV. Measured in traced bytes kept by the result, not in time."""
    count = 20_000
    result, kept = _kept("DEFINITION\n" + "".join(f"cv u{i} ((1, 2, {i}), 1);\n" for i in range(count)))
    assert result.document is not None
    items = list(result.document.declarations.values())
    assert [item.numbers.tolist() for item in items[:2]] == [[1.0, 2.0, 0.0, 1.0], [1.0, 2.0, 1.0, 1.0]]
    assert kept / count <= 330, f"{kept / count:.1f} bytes a CV"


def test_a_parameter_curves_columns_are_views_of_its_rows() -> None:
    """What a column of a curve is written into, its rows hold (the named vertices are filled
    in that way)."""
    document = read(
        "DEFINITION\nparameter_curve c ( cvs = ( pv(1, 2, TAN_FIXED, (1, 3), TAN_STEP, (1, 4)) ) );\n",
        "c.sdl",
    ).document
    assert document is not None
    curve = document.declarations["c"]
    assert isinstance(curve, ParameterCurve)
    assert curve.numbers.tolist() == [[1.0, 2.0, 1.0, 3.0, 1.0, 4.0]]
    assert (curve.times.tolist(), curve.values.tolist()) == ([1.0], [2.0])
    assert (curve.in_tangents.tolist(), curve.out_tangents.tolist()) == ([[1.0, 3.0]], [[1.0, 4.0]])
    assert (curve.in_types.tolist(), curve.out_types.tolist()) == ([Tangent.FIXED], [Tangent.STEP])
    curve.values[0] = 7.0
    curve.out_types[0] = Tangent.LINEAR
    assert curve.numbers[0, 1] == 7.0 and curve.words[0, 1] == Tangent.LINEAR


def test_a_skipped_declaration_without_a_name_costs_a_few_bytes() -> None:
    """A file of ``x;`` lines keeps a skipped declaration for each, as columns (a keyword's
    number and two spans): a ``Skipped`` object with its spans took 140 bytes, 47 times the
    line. Measured in traced bytes kept by the result."""
    count = 20_000
    result, kept = _kept("DEFINITION\n" + "x;\n" * count)
    assert result.document is not None and len(result.document.skipped) == count
    assert kept / count <= 32, f"{kept / count:.1f} bytes a line of three"


@pytest.mark.parametrize("line", ["x;\n", "x; /* a */\n"])
def test_a_run_of_nameless_declarations_is_read_a_piece_at_a_time(line: str) -> None:
    """Past the limit a run of ``x;`` lines is kept a piece at a time, split at its ``;`` (or
    by a ``finditer`` where comments are): the whole run at once made a string, a word and
    numbers for every line before keeping any, a peak of 146 traced bytes a line of three.
    Measured in traced bytes, not in time."""
    count = 200_000
    gc.collect()
    tracemalloc.start()
    try:
        result = read("DEFINITION\n" + line * count, "x.sdl", Limits(max_diagnostics=50))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert result.document is not None and len(result.document.skipped) == count
    assert peak - len(line) * count <= 48 * count, f"a peak of {peak / count:.1f} bytes a line"


def test_skipped_declarations_kept_as_columns_read_back_as_they_were_given() -> None:
    """Every item, slice and negative index is the declaration appended; one with a name (also
    among the declarations) or with errors is the very object."""
    named = Skipped("light", "l", make_span(10, 17), make_span(16, 17))
    broken = Skipped("spot", None, make_span(20, 24), make_span(20, 24), errors=frozenset({"SDL201"}))
    given = [Skipped("x", None, make_span(0, 1), make_span(0, 1)), named, broken]
    given += [Skipped("x", None, make_span(30 + i, 31 + i), make_span(30 + i, 31 + i)) for i in range(3)]
    kept = SkippedList(given)
    fields = [(s.keyword, s.name, s.span, s.name_span, s.errors) for s in given]
    assert [(s.keyword, s.name, s.span, s.name_span, s.errors) for s in kept] == fields
    assert len(kept) == 6 and kept[1] is named and kept[2] is broken and kept[-5] is named
    assert [s.span for s in kept[3:]] == [s.span for s in given[3:]] and kept[-1].span == given[-1].span
    assert repr(kept) == repr(given)
    with pytest.raises(IndexError):
        kept[6]
    with pytest.raises(IndexError):
        kept[-7]
    columns = ([s.keyword for s in given], [s.name for s in given], [s.span for s in given])
    assert kept.fields(0, 99) == columns  # what their JSON is written from, none made
    assert kept.fields(1, 4) == tuple(column[1:4] for column in columns)


def test_spans_are_plain_ints_that_keep_their_offsets() -> None:
    """A span packs its offsets in one int: equal by value, (0, 0) is the int 0 (false, so an
    optional span is tested with ``is not None``), and no offset beyond 4 GiB."""
    assert make_span(3, 7) == make_span(3, 7) != make_span(3, 8)
    assert (span_start(make_span(3, 7)), span_end(make_span(3, 7))) == (3, 7)
    assert span_end(make_span(16 * MB, 16 * MB + 5)) == 16 * MB + 5
    assert make_span(0, 0) == 0 and type(make_span(0, 0)) is int
    with pytest.raises(ValueError, match="beyond what a span holds"):
        make_span(0, 1 << 32)


def test_spans_packed_as_an_array_are_those_packed_one_by_one() -> None:
    """``make_spans`` packs as ``make_span`` does, ``span_bounds`` unpacks, 4 GiB still the end."""
    starts, ends = np.array([0, 3, 16 * MB, (1 << 32) - 2]), np.array([0, 7, 16 * MB + 5, (1 << 32) - 1])
    packed = make_spans(starts, ends)
    assert packed.tolist() == [make_span(a, b) for a, b in zip(starts.tolist(), ends.tolist(), strict=True)]
    assert [bounds.tolist() for bounds in span_bounds(packed.tolist())] == [starts.tolist(), ends.tolist()]
    with pytest.raises(ValueError, match="beyond what a span holds"):
        make_spans(np.array([0]), np.array([1 << 32]))


def test_nameless_scalars_past_the_limit_are_counted_as_the_precise_parser_counts_them() -> None:
    """``scalar = ;`` (bench/hardening.py's error-per-line input) past the listing limit is one
    match and one count, exactly what the precise path reports; a comment in it reads precisely."""
    text = "DEFINITION\n" + "scalar = ;\n" * 300 + "scalar=;\nscalar /* c */ = ;\nscalar = 1;\n"
    limits = Limits(max_diagnostics=50)
    fast, precise = read(text, limits=limits), read(text, limits=Limits(max_diagnostics=50, fast_paths=False))
    assert fast.unlisted == precise.unlisted and sum(fast.unlisted.values()) == 254
    assert [(d.code, d.start) for d in fast.diagnostics] == [(d.code, d.start) for d in precise.diagnostics]


def test_a_sarif_log_is_held_once_while_it_is_written() -> None:
    """A file of an error per line: its SARIF log (1.5 kB a result) was a list of results joined
    at the end, the log held twice at its peak; written onto one growing text, once."""
    data = ("DEFINITION\n" + "scalar = ;\n" * 3000).encode()
    report = validation_report([read(data, "errors.sdl", Limits(max_diagnostics=3000))])
    with traced() as peak:
        size = len(render_sarif(report, RenderContext()))
    assert size > 3000 * 1000
    assert peak() < 1.3 * size
