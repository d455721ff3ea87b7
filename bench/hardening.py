"""Work and memory that the input decides: the worst cost per MB and per byte that was found.

    python bench/hardening.py [--scale 1.0] [--only NAME]

Each case is an input built to be expensive (what the hardening issue and the fuzzers found,
and what a hostile client would try) and an operation that the CLI and the API run on it:
``validate`` (read, report, SARIF), ``parse`` (the document model as JSON) and ``evaluate``
(every channel over the default range, as JSON, with the service's sample limit). Every case
runs in a fresh child process, so its CPU time and its peak resident memory (``ru_maxrss``, less
that of a child that only imports animsdl: the baseline measured in the same run) are its own.

Prints one row per case: input size, CPU seconds, seconds per MB, extra memory and memory per
input byte, then the worst of each with the case that gives it, against the targets (1 s per MB,
20 bytes of memory per input byte; below 64 KiB a fixed allowance of 0.05 s and 64 MiB counts
instead, since start-up costs are not proportional to anything). Asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.sdlgen import generate  # noqa: E402

MB = 1 << 20
TARGET_SECONDS_PER_MB = 1.0
TARGET_BYTES_PER_BYTE = 20.0
SMALL = 64 * 1024
SMALL_SECONDS, SMALL_MEMORY = 0.05, 64 * MB

_PATH_TIMING = (
    "parameter_curve t ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( "
    "pv(1, 0, TAN_LINEAR, (1, 3.4482758620689653), TAN_LINEAR, (1, 3.4482758620689653)), "
    "pv(30, 100, TAN_LINEAR, (1, 3.4482758620689653), TAN_LINEAR, (1, 3.4482758620689653)) ) );\n"
)


def _paths(count: int, degree: int, cvs: int, magnitude: float = 1.0) -> dict[str, bytes]:
    """``count`` motion paths of ``degree`` with ``cvs`` CVs each (one CV differs per path, so no
    cache can help), each driving a channel."""
    knots = (
        [0.0] * (degree - 1)
        + [float(k) for k in range(cvs - degree + 1)]
        + [float(cvs - degree)] * (degree - 1)
    )
    parts = ["DEFINITION\n", _PATH_TIMING]
    hierarchy = ["HIERARCHY\n"]
    for p in range(count):
        points = ", ".join(
            f"cv(({(i + p / 1000) * magnitude!r}, {((i * 7) % 5) * magnitude!r}, {((i * 3) % 4) * magnitude!r}), 1)"
            for i in range(cvs)
        )
        parts.append(
            f"curve p{p} ( degree = {degree}, knots = ( {', '.join(map(repr, knots))} ), cvs = ( {points} ) );\n"
        )
        parts.append(f"motion_curve m{p} ( p{p}, in = PRE_CONSTANT, out = POST_CONSTANT );\n")
        hierarchy.append(f'{{ type "Dag Node" ( n{p} ); channel "X Translate" ( m{p} [X] ( t ) ); }}\n')
    return {"paths.sdl": ("".join(parts) + "".join(hierarchy)).encode()}


def _errors_per_line(size: int, line: str = "scalar = ;\n") -> dict[str, bytes]:
    """``line``, a statement with an error, again and again: past the listing limit each is only
    counted, but each is still read token by token (``x;`` is two tokens in three bytes)."""
    return {"errors.sdl": ("DEFINITION\n" + line * (size // len(line))).encode()}


def _declarations(size: int, line: str) -> dict[str, bytes]:
    """``line`` with ``{n}`` numbered, again and again: as many declarations as fit ``size``, each
    a model in the document (a few bytes of SDL each, hundreds as pydantic objects)."""
    count = size // len(line.format(n=10**5))
    return {"declarations.sdl": ("DEFINITION\n" + "".join(line.format(n=n) for n in range(count))).encode()}


def _model_section(size: int) -> dict[str, bytes]:
    """A valid file whose MODEL section (rendering SDL, skipped) holds ``size`` of geometry, as
    an Alias file with its models does: it was read token by token (over 1 s/MB)."""
    line = "  cv((12.5, 3.25, -7.125), 1),\n"
    cvs = line * (size // len(line))
    return {
        "model.sdl": f"DEFINITION\nscalar s = 1;\nMODEL\n{{ curve c ( degree = 3, cvs = (\n{cvs}  cv((0, 0, 0), 1) ) );\n}}\n".encode()
    }


def _empty_blocks(size: int) -> dict[str, bytes]:
    return {"blocks.sdl": ("HIERARCHY\n" + "{}\n" * (size // 3)).encode()}


def _glued_blocks(size: int) -> dict[str, bytes]:
    return {"glued.sdl": ("HIERARCHY\n" + "{}" * (size // 2) + "\n").encode()}


def _stray_braces(size: int, line: str) -> dict[str, bytes]:
    """``line`` (braces that close nothing, SDL202 each, between blocks) again and again: each
    stray brace matched the whole rest of the run once (quadratic: 6 KB took 0.4 s)."""
    return {"stray.sdl": ("DEFINITION\nHIERARCHY\n" + line * max(1, size // len(line))).encode()}


def _nested_blocks(size: int, depth: int = 900) -> dict[str, bytes]:
    """Empty blocks ``depth`` deep, again and again: the deepest stack the reader allows."""
    tower = "{" * depth + "}" * depth + "\n"
    return {"nested.sdl": ("HIERARCHY\n" + tower * max(1, size // len(tower))).encode()}


def _deep(depth: int) -> dict[str, bytes]:
    chain = "".join(f'{{ type "Dag Node" ( n{i} ); ' for i in range(depth)) + "}" * depth
    return {"deep.sdl": ("HIERARCHY\n" + chain + "\n").encode()}


def _include_chain(files: int, declarations: int) -> dict[str, bytes]:
    batch = {}
    for i in range(files):
        include = f'#include "f{i + 1}.sdl"\n' if i + 1 < files else ""
        body = "".join(f"scalar s{i}_{j} = {j};\n" for j in range(declarations))
        batch[f"f{i}.sdl"] = (include + "DEFINITION\n" + body).encode()
    return batch


def _scene(size: int) -> dict[str, bytes]:
    return {"scene.sdl": generate(size, depth=300).encode()}


def _no_channel_huge_count() -> dict[str, bytes]:
    return {"nochannel.sdl": b"DEFINITION\nscalar s = 1;\n"}


#: name -> (inputs, operation, extra arguments of the operation)
CASES: dict[str, tuple[Callable[[float], dict[str, bytes]], str, dict[str, object]]] = {
    "scene 4 MB, validate": (lambda k: _scene(int(4 * MB * k)), "validate", {}),
    "scene 4 MB, parse": (lambda k: _scene(int(4 * MB * k)), "parse", {}),
    "scene 4 MB, evaluate": (lambda k: _scene(int(4 * MB * k)), "evaluate", {}),
    "an error per line 2 MB, validate": (lambda k: _errors_per_line(int(2 * MB * k)), "validate", {}),
    "an error per line 2 MB, parse": (lambda k: _errors_per_line(int(2 * MB * k)), "parse", {}),
    # Found by trying statement shapes past the listing limit: the costliest per MB.
    "'x;' lines 2 MB, validate": (lambda k: _errors_per_line(int(2 * MB * k), "x;\n"), "validate", {}),
    "'x;' lines 2 MB, parse": (lambda k: _errors_per_line(int(2 * MB * k), "x;\n"), "parse", {}),
    "'scalar aN = 1;' lines 2 MB, parse": (
        lambda k: _declarations(int(2 * MB * k), "scalar a{n} = 1;\n"),
        "parse",
        {},
    ),
    "'motion_curve mN ( c );' lines 2 MB, parse": (
        lambda k: _declarations(int(2 * MB * k), "motion_curve m{n} ( c );\n"),
        "parse",
        {},
    ),
    "one-vertex parameter curves 2 MB, parse": (
        lambda k: _declarations(int(2 * MB * k), "parameter_curve p{n} ( cvs = ( pv(1, 0) ) );\n"),
        "parse",
        {},
    ),
    # The shortest shapes a fuzzer writes (no blanks): the fixed cost of a declaration (its
    # object, name and spans, about 320 bytes) over fewer bytes of file.
    "'pc pN(cvs=());' lines 2 MB, parse": (
        lambda k: _declarations(int(2 * MB * k), "pc p{n}(cvs=());\n"),
        "parse",
        {},
    ),
    "'pc pN(cvs=(pv(1,0)));' lines 2 MB, parse": (
        lambda k: _declarations(int(2 * MB * k), "pc p{n}(cvs=(pv(1,0)));\n"),
        "parse",
        {},
    ),
    # Every listed diagnostic (up to ANIMSDL_MAX_DIAGNOSTICS a file) is a model and a SARIF
    # result: the listing, not the file, then sets the cost.
    "10,000 '@' lines (20 KB), validate": (
        lambda k: _errors_per_line(max(3, int(20_000 * k)), "@\n"),
        "validate",
        {},
    ),
    "50 files of 10,000 '@' lines (1 MB), validate": (
        lambda k: {
            f"f{n}.sdl": _errors_per_line(20_000, "@\n")["errors.sdl"] for n in range(max(1, int(50 * k)))
        },
        "validate",
        {},
    ),
    "'@' lines 2 MB, validate": (lambda k: _errors_per_line(int(2 * MB * k), "@\n"), "validate", {}),
    "'triple t = (1,2);' lines 2 MB, validate": (
        lambda k: _errors_per_line(int(2 * MB * k), "triple t = (1,2);\n"),
        "validate",
        {},
    ),
    # Valid files: triples and named CVs were read token by token (1.7 and 3 s/MB) until they
    # had fast paths.
    "'triple tN = (1, 2, 3);' lines 2 MB, validate": (
        lambda k: _declarations(int(2 * MB * k), "triple t{n} = (1, 2, 3);\n"),
        "validate",
        {},
    ),
    "'cv uN ((1, 2, 3), 1);' lines 2 MB, validate": (
        lambda k: _declarations(int(2 * MB * k), "cv u{n} ((1, 2, 3), 1);\n"),
        "validate",
        {},
    ),
    "a MODEL section of geometry 2 MB, validate": (lambda k: _model_section(int(2 * MB * k)), "validate", {}),
    "'{}' lines 2 MB, parse": (lambda k: _empty_blocks(int(2 * MB * k)), "parse", {}),
    "'{}' lines 2 MB, validate": (lambda k: _empty_blocks(int(2 * MB * k)), "validate", {}),
    "'{}' lines 2 MB, evaluate": (lambda k: _empty_blocks(int(2 * MB * k)), "evaluate", {}),
    "'{}{}...' 2 MB, parse": (lambda k: _glued_blocks(int(2 * MB * k)), "parse", {}),
    "'{}{}...' 2 MB, validate": (lambda k: _glued_blocks(int(2 * MB * k)), "validate", {}),
    "'{{{...}}}' 900 deep, 2 MB, parse": (lambda k: _nested_blocks(int(2 * MB * k)), "parse", {}),
    "'{{{...}}}' 900 deep, 2 MB, validate": (lambda k: _nested_blocks(int(2 * MB * k)), "validate", {}),
    "stray '}' lines 2 MB, validate": (lambda k: _stray_braces(int(2 * MB * k), "}\n"), "validate", {}),
    "'} ; }' and '{ }' lines 2 MB, validate": (
        lambda k: _stray_braces(int(2 * MB * k), "} ; }\n{ }\n"),
        "validate",
        {},
    ),
    "30 blocks and a stray '}' a line, 2 MB, validate": (
        lambda k: _stray_braces(int(2 * MB * k), "{}" * 30 + "}\n"),
        "validate",
        {},
    ),
    "1,000-deep hierarchy, parse": (lambda k: _deep(1000), "parse", {}),
    "500 files chained by #include, validate": (
        lambda k: _include_chain(int(500 * k) or 1, 200),
        "validate",
        {},
    ),
    "degree-33 paths x 20, evaluate": (lambda k: _paths(max(1, int(20 * k)), 33, 34), "evaluate", {}),
    "degree-33 paths x 20, parse": (lambda k: _paths(max(1, int(20 * k)), 33, 34), "parse", {}),
    "CVs near 1e300 x 20, evaluate": (lambda k: _paths(max(1, int(20 * k)), 3, 40, 1e300), "evaluate", {}),
    # As many paths as make a megabyte or two: past the small-input allowance, so per MB counts.
    "degree-33 paths x 1,000, evaluate": (lambda k: _paths(max(1, int(1000 * k)), 33, 34), "evaluate", {}),
    "CVs near 1e300 x 1,000, evaluate": (
        lambda k: _paths(max(1, int(1000 * k)), 3, 40, 1e300),
        "evaluate",
        {},
    ),
    "no channel, count=5,000,000, evaluate": (
        lambda k: _no_channel_huge_count(),
        "evaluate",
        {"count": 5_000_000},
    ),
}

#: Cases whose cost is the answer asked for, bounded by the service's limits, not by the input.
ANSWER_BOUND = frozenset({"no channel, count=5,000,000, evaluate"})

_CHILD = r"""
import json, resource, sys, time
from pathlib import Path
from animsdl import operations
from animsdl.documents import json_chunks
from animsdl.operations import Reading, SampleRequest, SamplingError, Source
from animsdl.render import RenderContext

folder, operation, options = Path(sys.argv[1]), sys.argv[2], json.loads(sys.argv[3])
sources = [Source(p.name, p.read_bytes()) for p in sorted(folder.iterdir())]
first = [s for s in sources if s.path == "f0.sdl"] or sources[:1]
started = time.process_time()
outcome = "ok"
size = 0
if operation == "validate":
    report = operations.validate(sources, Reading())
    # Like the front doors: each piece written as it comes, never the whole log held.
    size = sum(len(chunk) for form in ("json", "sarif") for chunk in operations.render_report_chunks(report, form, RenderContext()))
elif operation == "parse":
    try:
        size = sum(len(chunk) for chunk in json_chunks(operations.parse(first[0], Reading())))
    except operations.ModelTooLarge as error:
        outcome = "refused: " + str(error)[:60]
else:
    try:
        sampling = operations.evaluate(first[0], Reading(), SampleRequest(**options), max_samples=5_000_000)
        size = sum(len(chunk) for chunk in sampling.json_chunks())
    except SamplingError as error:
        outcome = "refused: " + str(error)[:60]
seconds = time.process_time() - started
print(json.dumps({"seconds": seconds, "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, "output": size, "outcome": outcome}))
"""
_BASELINE = "import json, resource; import animsdl.operations; print(json.dumps({'rss': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}))"


def _run(code: str, *args: str) -> dict[str, object]:
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join((str(ROOT / "service"), str(ROOT)))}
    done = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, check=True, env=environment
    )
    result: dict[str, object] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=float, default=1.0, help="multiply every input's size")
    parser.add_argument("--only", help="run the cases whose name contains this")
    options = parser.parse_args()
    baseline = int(_run(_BASELINE)["rss"])  # type: ignore[call-overload]
    print(f"baseline: a child that imports animsdl peaks at {baseline / MB:.0f} MB (subtracted below)\n")
    print(
        f"| {'case':<42} | {'input':>9} | {'cpu s':>7} | {'s/MB':>7} | {'memory':>9} | {'bytes/byte':>10} | outcome |"
    )
    print(f"|{'-' * 44}|{'-' * 11}|{'-' * 9}|{'-' * 9}|{'-' * 11}|{'-' * 12}|---------|")
    worst_time: tuple[float, str] = (0.0, "")
    worst_memory: tuple[float, str] = (0.0, "")
    worst_small: tuple[float, float, str] = (0.0, 0.0, "")
    over: list[str] = []
    for name, (make, operation, extra) in CASES.items():
        if options.only and options.only not in name:
            continue
        inputs = make(options.scale)
        size = sum(len(v) for v in inputs.values())
        with tempfile.TemporaryDirectory() as folder:
            for file, data in inputs.items():
                (Path(folder) / file).write_bytes(data)
            row = _run(_CHILD, folder, operation, json.dumps(extra))
        seconds = float(row["seconds"])
        memory = max(0, int(row["rss"]) - baseline)  # type: ignore[call-overload]
        per_mb = seconds / (size / MB)
        per_byte = memory / size
        small = size < SMALL
        if name in ANSWER_BOUND:
            pass  # what it costs is what was asked for, not what was sent
        elif small:
            worst_small = max(worst_small, (seconds, memory / MB, name))
        else:
            worst_time = max(worst_time, (per_mb, name))
            worst_memory = max(worst_memory, (per_byte, name))
        if name not in ANSWER_BOUND and (
            (seconds > SMALL_SECONDS if small else per_mb > TARGET_SECONDS_PER_MB)
            or (memory > SMALL_MEMORY if small else per_byte > TARGET_BYTES_PER_BYTE)
        ):
            over.append(name)
        print(
            f"| {name:<42} | {size / MB:>7.2f}MB | {seconds:>7.2f} | {per_mb:>7.2f} | {memory / MB:>7.1f}MB | "
            f"{per_byte:>10.1f} | {row['outcome']} |",
            flush=True,
        )
    print(
        f"\nworst time:   {worst_time[0]:.2f} s per MB ({worst_time[1]}); target {TARGET_SECONDS_PER_MB} s per MB"
    )
    print(
        f"worst memory: {worst_memory[0]:.1f} bytes per input byte ({worst_memory[1]}); target {TARGET_BYTES_PER_BYTE}"
    )
    print("over the targets: " + (", ".join(over) if over else "none"))
    print("answer-bound, apart: " + ", ".join(sorted(ANSWER_BOUND)))


if __name__ == "__main__":
    main()
