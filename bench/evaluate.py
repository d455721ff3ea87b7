"""Evaluation speed against the scalar reference, measured in the same run.

    python bench/evaluate.py [--repeat 5]

Cases (the issue's): a 100-vertex parameter curve on 1,000,000 grid times and on 1,000,000
random times; a 50-CV cubic motion path on 1,000,000 percentages of arc length; the whole
``cylinder.sdl`` (8 channels) on 100,000 frames. The baseline is ``tests/reference.py``, the plain
scalar implementation the tests check against (run on a subset: it is slow), so the ratio says
how much the vectorised evaluator gains. Prints a table; asserts nothing.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[0] = str(ROOT)  # the repository root, not this folder (bench/http.py would shadow http)

from animsdl.sdl.evaluate.channels import Evaluator, channels_in_order  # noqa: E402
from animsdl.sdl.evaluate.hermite import CurveEvaluator  # noqa: E402
from animsdl.sdl.evaluate.nurbs import Nurbs  # noqa: E402
from animsdl.sdl.evaluate.paths import PathEvaluator  # noqa: E402
from animsdl.sdl.model import (  # noqa: E402
    Curve,
    Extrapolation,
    ParameterCurve,
    Tangent,
)
from animsdl.sdl.offsets import make_span  # noqa: E402
from animsdl.sdl.reading import read  # noqa: E402
from tests import reference  # noqa: E402


def _best(function: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def _curve(rng: np.random.Generator, count: int) -> tuple[ParameterCurve, list[reference.Vertex]]:
    times = np.cumsum(rng.uniform(0.5, 3.0, count))
    values = rng.normal(0, 10, count)
    slopes = rng.normal(0, 2, count)
    vertices = [
        reference.Vertex(float(t), float(v), "TAN_SMOOTH", 1.0, float(m), "TAN_SMOOTH", 1.0, float(m))
        for t, v, m in zip(times, values, slopes, strict=True)
    ]
    pairs = np.column_stack([np.ones(count), slopes])
    kinds = np.full(count, Tangent.SMOOTH, np.int8)
    curve = ParameterCurve.from_columns(
        "c",
        make_span(0, 0),
        make_span(0, 0),
        Extrapolation.LINEAR,
        Extrapolation.CYCLE,
        times,
        values,
        kinds,
        kinds.copy(),
        pairs,
        pairs.copy(),
    )
    return curve, vertices


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    rows: list[tuple[str, int, float, float]] = []

    curve, vertices = _curve(rng, 100)
    evaluator = CurveEvaluator(curve)
    first, last = float(curve.times[0]), float(curve.times[-1])
    grid = np.linspace(first, last, 1_000_000)
    scattered = rng.uniform(first - 20, last + 20, 1_000_000)
    subset = scattered[:20_000]
    ref_seconds = _best(
        lambda: [reference.parameter_curve(vertices, "LINEAR", "CYCLE", float(t)) for t in subset], 1
    )
    ref_rate = len(subset) / ref_seconds
    rows.append(
        (
            "100-vertex curve, 1,000,000 grid times",
            len(grid),
            _best(lambda: evaluator(grid, ordered=True), args.repeat),
            ref_rate,
        )
    )
    rows.append(
        (
            "100-vertex curve, 1,000,000 random times",
            len(scattered),
            _best(lambda: evaluator(scattered), args.repeat),
            ref_rate,
        )
    )

    n, degree = 50, 3
    knots = [0.0] * degree + list(np.arange(1.0, n - degree)) + [float(n - degree)] * degree
    cvs = np.column_stack([np.cumsum(rng.normal(size=(n, 3)), axis=0), rng.uniform(0.5, 2.0, n)])
    nurbs_curve = Curve("p", make_span(0, 0), make_span(0, 0), degree=degree, knots=np.array(knots), cvs=cvs)
    setup_start = time.perf_counter()
    path = PathEvaluator(Nurbs(nurbs_curve), Extrapolation.CONSTANT, Extrapolation.CONSTANT)
    path(np.linspace(0.0, 100.0, 30))
    setup = time.perf_counter() - setup_start
    table_start = time.perf_counter()
    path(np.linspace(0.0, 100.0, 100_000))
    table = time.perf_counter() - table_start
    percents = rng.uniform(0, 100, 1_000_000)
    slow = reference.ReferencePath(degree, knots, cvs)
    few = percents[:20]
    path_ref = len(few) / _best(lambda: [slow.at_length(p / 100 * slow.length) for p in few], 1)
    rows.append(
        (
            "50-CV cubic path, 1,000,000 percentages",
            len(percents),
            _best(lambda: path(percents), args.repeat),
            path_ref,
        )
    )

    cylinder = read((ROOT / "tests" / "fixtures" / "valid" / "cylinder.sdl").read_bytes())
    assert cylinder.document is not None
    doc = cylinder.document
    channels = [r.channel for r in channels_in_order(doc)]
    frames = np.linspace(1.0, 30.0, 100_000)

    def whole_file() -> None:
        whole = Evaluator(doc)
        for channel in channels:
            whole.channel(channel, frames, ordered=True)

    few_frames = frames[:: len(frames) // 10][:10]
    cyl_path = reference.ReferencePath(
        3, [0, 0, 0, 1, 1, 1], np.array([[0, 0, 0, 1], [3, 3, 3, 1], [-4, 2, -6, 1], [-3, 2, 3, 1.0]])
    )

    def cylinder_reference() -> None:
        curves = {n: d for n, d in doc.declarations.items() if isinstance(d, ParameterCurve)}

        def value(name: str, t: float) -> float:
            c = curves[name]
            vs = [
                reference.Vertex(
                    float(c.times[i]),
                    float(c.values[i]),
                    f"TAN_{Tangent(c.in_types[i]).name}",
                    *map(float, c.in_tangents[i]),
                    f"TAN_{Tangent(c.out_types[i]).name}",
                    *map(float, c.out_tangents[i]),
                )
                for i in range(len(c.times))
            ]
            return reference.parameter_curve(vs, c.pre.name, c.post.name, t)

        for t in few_frames:
            percent = value("param_curve.Timing", float(t))
            for _ in range(3):
                cyl_path.at_length(min(max(percent, 0.0), 100.0) / 100 * cyl_path.length)
            for name in (
                "param_curve.X_Scale",
                "param_curve.X_Position",
                "param_curve.Y_Position",
                "param_curve.Z_Position",
            ):
                value(name, float(t))
            value("param_curve.Z_Rotate", value("timewarp", float(t)))

    cylinder_ref = len(few_frames) * len(channels) / _best(cylinder_reference, 1)
    rows.append(
        (
            "cylinder.sdl, 8 channels x 100,000 frames",
            len(frames) * len(channels),
            _best(whole_file, args.repeat),
            cylinder_ref,
        )
    )

    print(
        f"| {'case':<44} | {'samples':>10} | {'seconds':>8} | {'samples/s':>12} | {'reference/s':>11} | {'speed-up':>9} |"
    )
    print(f"|{'-' * 46}|{'-' * 12}|{'-' * 10}|{'-' * 14}|{'-' * 13}|{'-' * 11}|")
    for label, count, seconds, ref in rows:
        rate = count / seconds
        print(
            f"| {label:<44} | {count:>10,} | {seconds:8.4f} | {rate:>12,.0f} | {ref:>11,.0f} | {rate / ref:>8,.0f}x |"
        )
    print()
    print(f"path set-up (arc length, then 30 percentages): {setup * 1000:.1f} ms")
    print(f"first batch of 100,000 percentages (builds the inverse table): {table * 1000:.1f} ms")
    print(
        f"each row is the best of {args.repeat} runs; the reference is one run on a subset of the same inputs"
    )


if __name__ == "__main__":
    main()
