"""Issue #16's targets, each beside its figure and a baseline measured in the same run.

    python bench/targets.py [--repeat 15] [--seconds 5] [--rounds 3] [--files 10000] [--skip http,files]

One table: the target, what it asks, the figure measured here, the same-run baseline it is
compared with, the figure the issue states for Autodesk's AnimX where it names one (not built
here: fixed reference numbers), and whether the target is met. The baselines:

* curves: the numpy path (``numpy_values``/``numpy_points``, the evaluator before the compiled
  loops), on the same curve and times;
* reading: ``json.loads`` of the same document as JSON (both in process, the compiled loops
  warmed up as the server does at start);
* HTTP: ``GET /healthz`` on the same server (2 workers, 16 clients);
* many files: ``animsdl validate --jobs 1`` on the same folder (whose output ``--jobs 2`` must
  equal byte for byte).

Rates are the best of ``--repeat`` runs (the machine is shared: the best run is the one least
disturbed); HTTP rates are the best of ``--rounds`` runs of ``--seconds`` per case (each round
prints its rates, CPU per request and how the connections fell between the two workers, which
bounds a round's rate: all on one worker is one core's worth), the CPU per request their
median. Asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[0] = str(ROOT)  # the repository root, not this folder (bench/http.py would shadow http)

import httpx  # noqa: E402

from animsdl.documents import document_model, to_json  # noqa: E402
from animsdl.sdl.evaluate import kernels  # noqa: E402
from animsdl.sdl.evaluate.hermite import CurveEvaluator  # noqa: E402
from animsdl.sdl.evaluate.nurbs import Nurbs  # noqa: E402
from animsdl.sdl.evaluate.paths import PathEvaluator  # noqa: E402
from animsdl.sdl.model import (  # noqa: E402
    Curve,
    Extrapolation,
)
from animsdl.sdl.offsets import make_span  # noqa: E402
from animsdl.sdl.reading import read, warm_up  # noqa: E402
from bench.evaluate import _curve  # noqa: E402
from bench.http import CYLINDER, _load, _percentile, _wrk, connections_per_worker, server_cpu_seconds  # noqa: E402
from bench.sdlgen import generate  # noqa: E402
from tests.server import running_server  # noqa: E402

#: AnimX on this machine, as the issue states it (M samples/s): sorted grid, random, cycling grid.
ANIMX = {"sorted": 39.5, "random": 17.4, "cycling": 24.0}


@dataclass(frozen=True)
class Row:
    target: str
    goal: str
    figure: str
    baseline: str
    reference: str
    met: bool


def _best(function: Callable[[], object], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def _rate(count: int, seconds: float) -> str:
    return f"{count / seconds / 1e6:.1f} M/s"


def _call(function: Callable[..., object], times: np.ndarray, ordered: bool) -> Callable[[], object]:
    return lambda: function(times, ordered=ordered)


def curves(repeat: int) -> list[Row]:
    assert kernels.warm_up(), "numba is a dependency: the loops must compile"
    rng = np.random.default_rng(2026)
    curve, _ = _curve(rng, 100)  # 100 vertices, PRE_LINEAR, POST_CYCLE
    evaluator = CurveEvaluator(curve)
    first, last = evaluator.first, evaluator.last
    period = last - first
    grid = np.linspace(first, last, 1_000_000)
    scattered = rng.uniform(first - 20, last + 20, 1_000_000)
    cycled = np.linspace(first, first + 10 * period, 1_000_000)
    cycled_random = rng.uniform(first, first + 10 * period, 1_000_000)
    rows = []
    cases = [
        ("curve: 100 vertices, 1M sorted grid times", grid, True, 150.0, "sorted", 1.0),
        ("curve: 1M random times", scattered, False, 26.0, "random", 1.0),
        ("curve: cycling, 10 periods, 1M grid times", cycled, True, 1.5 * ANIMX["cycling"], "cycling", 1.5),
        (
            "curve: cycling, 10 periods, 1M random times",
            cycled_random,
            False,
            1.5 * ANIMX["random"],
            "random",
            1.5,
        ),
    ]
    for label, times, ordered, goal, animx, factor in cases:
        assert np.array_equal(
            evaluator(times, ordered=ordered), evaluator.numpy_values(times, ordered=ordered)
        )
        ours = _best(_call(evaluator, times, ordered), repeat)
        numpy_only = _best(_call(evaluator.numpy_values, times, ordered), repeat)
        rate = len(times) / ours / 1e6
        asked = f">= {goal:.1f} M/s" + (f" ({factor:g}x AnimX)" if factor != 1 else "")
        rows.append(
            Row(
                label,
                asked,
                f"{rate:.1f} M/s",
                f"numpy {_rate(len(times), numpy_only)}",
                f"AnimX {ANIMX[animx]:g} M/s",
                rate >= goal,
            )
        )
    n, degree = 50, 3
    knots = [0.0] * degree + list(np.arange(1.0, n - degree)) + [float(n - degree)] * degree
    cvs = np.column_stack([np.cumsum(rng.normal(size=(n, 3)), axis=0), rng.uniform(0.5, 2.0, n)])
    nurbs = Curve("p", make_span(0, 0), make_span(0, 0), degree=degree, knots=np.array(knots), cvs=cvs)
    path = PathEvaluator(Nurbs(nurbs), Extrapolation.CONSTANT, Extrapolation.CONSTANT)
    percents = rng.uniform(0, 100, 1_000_000)
    assert np.array_equal(path(percents), path.numpy_points(percents))
    ours = _best(lambda: path(percents), repeat)
    numpy_only = _best(lambda: path.numpy_points(percents), repeat)
    rate = len(percents) / ours / 1e6
    rows.append(
        Row(
            "motion path: 50-CV cubic, 1M random percentages",
            ">= 20 M/s",
            f"{rate:.1f} M/s",
            f"numpy {_rate(len(percents), numpy_only)}",
            "",
            rate >= 20,
        )
    )
    return rows


def reading(repeat: int) -> list[Row]:
    assert warm_up(), "numba is a dependency: the loops must compile"
    data = generate(25_000_000).encode()
    result = read(data, "bench.sdl")
    as_json = to_json(document_model(result))
    ours = _best(lambda: read(data, "bench.sdl"), max(1, repeat // 5))
    baseline = _best(lambda: json.loads(as_json), max(1, repeat // 5))
    rate = len(data) / ours / 1e6
    cylinder = CYLINDER
    small = _best(lambda: read(cylinder, "cylinder.sdl"), 200 * repeat)
    small_json = to_json(document_model(read(cylinder, "cylinder.sdl")))
    small_baseline = _best(lambda: json.loads(small_json), 200 * repeat)
    return [
        Row(
            f"reading: bench/parse.py's file ({len(data) / 1e6:.0f} MB), in process",
            ">= 50 MB/s",
            f"{rate:.1f} MB/s",
            f"json.loads {len(as_json) / baseline / 1e6:.1f} MB/s ({ours / baseline:.2f}x its time)",
            "",
            rate >= 50,
        ),
        Row(
            "reading: cylinder.sdl (3.5 KB) read and checked",
            "<= 0.40 ms",
            f"{small * 1000:.2f} ms",
            f"json.loads of its document {small_baseline * 1000:.3f} ms",
            "",
            small <= 0.4e-3,
        ),
    ]


@dataclass(frozen=True)
class Round:
    rate: float
    p99: float
    cpu_ms: float
    #: The connections each worker held halfway through (``connections_per_worker``).
    split: list[int]


def http(seconds: float, clients: int, rounds: int) -> list[Row]:
    wrk = subprocess.run(["which", "wrk"], capture_output=True).returncode == 0
    deep = generate(8_400_000, depth=300).encode()

    def measure(base: str, method: str, path: str, body: bytes | None, vary: bool) -> Round:
        split: list[int] = []
        halfway = threading.Timer(seconds / 2, lambda: split.extend(connections_per_worker(base)))
        cpu = server_cpu_seconds(base)
        halfway.start()
        if wrk:
            rate, _, p99 = _wrk(base, method, path, body, vary, clients, seconds)
        else:
            import asyncio

            rate, latencies = asyncio.run(_load(base, method, path, body, vary, clients, seconds))
            p99 = _percentile(latencies, 0.99)
        halfway.join()
        return Round(rate, p99, (server_cpu_seconds(base) - cpu) / (rate * seconds) * 1000, split)

    with running_server(workers=2) as base:
        # Each round opens its connections anew: uvicorn's two workers share one listening
        # socket, and how wrk's connections fall between them (all on one, at worst) changes
        # from run to run and bounds the rate (one core or two). The best round of each case
        # is compared: the one least disturbed and best spread, for both alike.
        measured: dict[str, list[Round]] = {"healthz": [], "validate": []}
        for _ in range(rounds):
            measured["healthz"].append(measure(base, "GET", "/healthz", None, False))
            measured["validate"].append(measure(base, "POST", "/v1/validate", CYLINDER, True))
        for case, results in measured.items():
            print(
                f"{case:>8}: "
                + "; ".join(
                    f"{r.rate:.0f} req/s, {r.cpu_ms:.2f} ms CPU, connections {r.split}" for r in results
                )
            )
        healthz = max(r.rate for r in measured["healthz"])
        best = max(measured["validate"], key=lambda r: r.rate)
        rate, p99 = best.rate, best.p99
        per_request = statistics.median(r.cpu_ms for r in measured["validate"])
        with httpx.Client(base_url=base, timeout=120) as client:
            client.post("/v1/parse", content=CYLINDER, headers={"content-type": "text/plain"})

            runs = iter(range(1_000_000))

            def post(path: str, body: bytes) -> None:
                response = client.post(path, content=body, headers={"content-type": "text/plain"})
                assert response.status_code == 200, response.text[:200]

            def parse_deep() -> None:
                # Bytes never sent before (a comment of their own): the server reads them.
                post("/v1/parse", deep + f"// run {next(runs)}\n".encode())

            def parse_after_validate() -> None:
                # The page's order: the verdict first, then the model of the same bytes, which
                # the server has read already (its read cache).
                body = deep + f"// run {next(runs)}\n".encode()
                post("/v1/validate", body)
                start = time.perf_counter()
                post("/v1/parse", body)
                warm.append(time.perf_counter() - start)

            parse_seconds = _best(parse_deep, 3)
            warm: list[float] = []
            for _ in range(3):
                parse_after_validate()
            warm_seconds = min(warm)
    return [
        Row(
            f"HTTP: validate never-seen cylinder bodies, 2 workers, best of {rounds}",
            ">= 0.5x healthz",
            f"{rate:.0f} req/s = {rate / healthz:.2f}x, server CPU {per_request:.2f} ms/req (median)",
            f"healthz {healthz:.0f} req/s (best of {rounds})",
            "",
            rate >= 0.5 * healthz,
        ),
        Row(
            f"HTTP: p99 of the above at {clients} clients",
            "< 50 ms",
            f"{p99 * 1000:.1f} ms",
            "",
            "",
            p99 < 0.05,
        ),
        Row(
            f"HTTP: /v1/parse of {len(deep) / 1e6:.1f} MB, 300-deep hierarchy, end to end",
            "< 1 s",
            f"{parse_seconds:.2f} s",
            "",
            "",
            parse_seconds < 1.0,
        ),
        Row(
            "  (the same, its bytes read already by /v1/validate)",
            "",
            f"{warm_seconds:.2f} s",
            f"never-seen bytes {parse_seconds:.2f} s",
            "",
            warm_seconds < 1.0,
        ),
    ]


def many_files(count: int) -> list[Row]:
    cylinder = CYLINDER.decode()
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        (root / "lib.sdl").write_text("DEFINITION\nscalar speed = 2;\n")
        for i in range(count):
            text = cylinder + f"\n// file {i}\n"
            if i % 100 == 0:  # some files include a shared one, resolved on disk
                text = '#include "lib.sdl"\n' + text
            (root / f"f{i:05}.sdl").write_text(text)
        command = [str(Path(sys.executable).with_name("animsdl")), "validate"]
        outputs, seconds = [], []
        for jobs in ("1", "2"):
            start = time.perf_counter()
            done = subprocess.run([*command, "--jobs", jobs, folder], capture_output=True, check=False)
            seconds.append(time.perf_counter() - start)
            outputs.append(done.stdout)
        # What the machine allows at the moment: two independent one-job runs at once.
        start = time.perf_counter()
        pair = [
            subprocess.Popen([*command, "--jobs", "1", folder], stdout=subprocess.DEVNULL) for _ in range(2)
        ]
        for process in pair:
            process.wait()
        capacity = 2 * seconds[0] / (time.perf_counter() - start)
    same = outputs[0] == outputs[1]
    speed_up = seconds[0] / seconds[1]
    return [
        Row(
            f"validate --jobs 2, {count:,} small files",
            ">= 1.8x --jobs 1, same output",
            f"{seconds[1]:.1f} s = {speed_up:.2f}x" + ("" if same else " (OUTPUT DIFFERS)"),
            f"--jobs 1 {seconds[0]:.1f} s",
            "",
            same and speed_up >= 1.8,
        ),
        Row(
            "  (the machine now: two independent --jobs 1 runs at once)",
            "(2.0x on 2 free cores)",
            f"{capacity:.2f}x the work of one",
            "",
            "",
            capacity >= 1.8,
        ),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeat", type=int, default=15)
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--clients", type=int, default=16)
    parser.add_argument("--rounds", type=int, default=3, help="HTTP: rounds of healthz then validate")
    parser.add_argument("--files", type=int, default=10_000)
    parser.add_argument("--skip", default="", help="comma-separated: curves, reading, http, files")
    args = parser.parse_args()
    skip = set(args.skip.split(","))
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    rows: list[Row] = []
    if "curves" not in skip:
        rows += curves(args.repeat)
    if "reading" not in skip:
        rows += reading(args.repeat)
    if "http" not in skip:
        rows += http(args.seconds, args.clients, args.rounds)
    if "files" not in skip:
        rows += many_files(args.files)
    titles = ("target", "asks", "figure", "same-run baseline", "stated reference")
    fields = ("target", "goal", "figure", "baseline", "reference")
    widths = [max(len(t), *(len(getattr(r, f)) for r in rows)) for t, f in zip(titles, fields, strict=True)]
    header = " | ".join(t.ljust(w) for t, w in zip(titles, widths, strict=True))
    print(f"| {header} | met |")
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|-----|")
    for row in rows:
        cells = (row.target, row.goal, row.figure, row.baseline, row.reference)
        line = " | ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True))
        print(f"| {line} | {'yes' if row.met else 'NO':<3} |")
    print()
    print(
        f"met: {sum(r.met for r in rows)} of {len(rows)}; load average at the end: {os.getloadavg()[0]:.1f}"
    )


if __name__ == "__main__":
    main()
