"""Parse+validate speed and memory on a large realistic file, against json.loads in the same run.

    python bench/parse.py [--megabytes 25] [--repeat 3]

Generates about 25 MB of Animation SDL (bench/sdlgen.py: thousands of parameter curves of 10 to
50 vertices, NURBS paths with thousands of CVs, a deep hierarchy), then times:

* ``read`` (decode, parse, every check): with the fast paths and the compiled loop of bulk lists
  warmed up (``syntax.bulk``: the server), with the fast paths alone (regular expressions and
  numpy: the command line), and without them (the precise parser alone, as before the fast
  paths existed);
* ``json.loads`` of the same content written as the service's JSON document model, the baseline:
  the ratio says how many times json.loads's time ``read`` takes on the same data.

Peak memory is measured with tracemalloc in a separate, untimed run. Prints a table; asserts
nothing (speed is measured here, never in the tests).
"""

from __future__ import annotations

import argparse
import json
import sys
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from animsdl.documents import document_model, to_json
from animsdl.sdl.reading import Limits, read, warm_up
from animsdl.sdl.syntax import bulk
from bench.sdlgen import generate
from bench.timing import median_seconds


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--megabytes", type=float, default=25.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    data = generate(int(args.megabytes * 1_000_000)).encode()
    size = len(data) / 1e6
    result = read(data, "bench.sdl")
    assert result.valid and not result.diagnostics, [d.message for d in result.diagnostics[:3]]
    as_json = to_json(document_model(result))
    json_size = len(as_json) / 1e6

    fast = median_seconds(lambda: read(data, "bench.sdl"), args.repeat)
    assert warm_up(), "numba is a dependency: the loops must compile"
    compiled = median_seconds(lambda: read(data, "bench.sdl"), args.repeat)
    bulk._ACTIVE = None  # the precise parser and the memory measured as the command line reads
    precise = median_seconds(
        lambda: read(data, "bench.sdl", Limits(fast_paths=False)), max(1, args.repeat - 1)
    )
    baseline = median_seconds(lambda: json.loads(as_json), args.repeat)

    tracemalloc.start()
    read(data, "bench.sdl")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()

    doc = result.document
    assert doc is not None
    vertices = sum(len(getattr(d, "times", ())) for d in doc.declarations.values())
    print(
        f"input: {size:.1f} MB of Animation SDL, {len(doc.declarations)} declarations, "
        f"{vertices} vertices, {len(doc.nodes())} hierarchy nodes; as JSON {json_size:.1f} MB"
    )
    print()
    print(f"| {'run':<48} | {'seconds':>8} | {'MB/s':>7} | {'x json.loads':>12} |")
    print(f"|{'-' * 50}|{'-' * 10}|{'-' * 9}|{'-' * 14}|")
    rows = [
        ("json.loads of the same data as JSON (baseline)", baseline, json_size),
        ("read: parse + validate, compiled loop warmed up", compiled, size),
        ("read: parse + validate, fast paths", fast, size),
        ("read: parse + validate, precise parser only", precise, size),
    ]
    for label, seconds, megabytes in rows:
        print(f"| {label:<48} | {seconds:8.3f} | {megabytes / seconds:7.1f} | {seconds / baseline:12.2f} |")
    print()
    print(f"peak traced memory of one read: {peak / 1e6:.1f} MB = {peak / len(data):.2f} x the file size")
    print(f"fast paths: {precise / fast:.1f} x faster than the precise parser alone")
    print(f"compiled loop: {fast / compiled:.1f} x faster than the fast paths alone")


if __name__ == "__main__":
    main()
