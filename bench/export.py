"""Export figures: per file and target, each channel's method, keys and largest error, and the
time the export took beside the time the bake of the same file took in the same run.

    python bench/export.py [PATH ...]

Each path is an SDL file; by default every fixture of ``tests/fixtures/valid/`` and the shared
corpus. Every file is exported over its default range (from frame 0 on, as glTF needs) with the
default tolerances, to GLB and to USDA; prints a markdown table of channels and one of totals,
asserts nothing (``tests/test_export.py`` checks the errors against the tolerances).
"""

from __future__ import annotations

import functools
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

ROOT = Path(__file__).resolve().parent.parent
sys.path[0] = str(ROOT)  # the repository root, not this folder (bench/http.py would shadow http)

from animsdl import operations  # noqa: E402
from animsdl.operations import ExportOptions, Reading, Source  # noqa: E402

CORPUS = Path("/work/shared/corpus")
T = TypeVar("T")


def _files(arguments: list[str]) -> list[Path]:
    if arguments:
        return [Path(a) for a in arguments]
    files = sorted((ROOT / "tests" / "fixtures" / "valid").glob("*.sdl"))
    return files + (sorted(CORPUS.glob("*.sdl")) if CORPUS.exists() else [])


def _timed(function: Callable[[], T]) -> tuple[T, float]:
    """The call's result and the milliseconds it took."""
    start = time.perf_counter()
    result = function()
    return result, (time.perf_counter() - start) * 1000


def main(arguments: list[str]) -> None:
    rows: list[str] = []
    totals: list[str] = []
    reading = Reading(on_disk=True)
    for path in _files(arguments):
        source = Source(str(path), path.read_bytes())
        baking, bake_ms = _timed(functools.partial(operations.bake_source, source, reading))
        if not baking.valid:
            totals.append(f"| {path.name} | refused (errors) | | | | | | | | |")
            continue
        first = operations.export_source(source, reading, ExportOptions(to="usda"))
        assert first.document is not None
        start = max(0.0, first.document.start)
        end = max(start, first.document.end)
        for to in ("glb", "usda"):
            options = ExportOptions(to=to, start=start, end=end)
            exporting, spent = _timed(functools.partial(operations.export_source, source, reading, options))
            assert exporting.document is not None
            document = exporting.document
            largest = max((c.max_error for c in document.channels if c.target != "rotation"), default=0.0)
            turn = max((c.max_error for c in document.channels if c.target == "rotation"), default=0.0)
            s = document.summary
            totals.append(
                f"| {path.name} | {to} | {s.exact} | {s.fitted} | {s.sampled} | {s.left_out} "
                f"| {largest:.2e} | {turn:.2e} | {spent:.0f} | {bake_ms:.0f} |"
            )
            for c in document.channels:
                rows.append(
                    f"| {path.name} | {to} | {c.node} | {c.channel} | {c.target} | {c.method} "
                    f"| {c.interpolation} | {c.keys} | {c.max_error:.2e} | {c.jumps} |"
                )
    print("| file | to | node | channel | target | method | interpolation | keys | largest error | jumps |")
    print("|---|---|---|---|---|---|---|---:|---:|---:|")
    print("\n".join(rows))
    print()
    print(
        "| file | to | exact | fitted | sampled | left out | largest error (units) "
        "| largest rotation error (degrees) | export ms | bake ms (baseline) |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    print("\n".join(totals))


if __name__ == "__main__":
    main(sys.argv[1:])
