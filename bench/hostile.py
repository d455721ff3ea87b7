"""Cost of hostile input: files with an error on every line, and long ``#include`` chains.

    python bench/hostile.py [--megabytes 16] [--chain 500] [--kinds missing-value,bad-char]

Each case runs in a fresh child process (so one case's memory never counts against another),
which validates the input as the service does (read, the validation report, its JSON and text
renderings) and reports its wall and CPU time and its peak resident memory (``ru_maxrss``) less
that of a child which only imported the same modules; a second child measures the same work's
peak traced memory (tracemalloc), which leaves the interpreter and the libraries out. Figures
are per MB of input: the targets are at most 1 s per MB and at most 20 times the input in
memory. Prints a table; asserts nothing (the tests never time anything).

Run it against another checkout with ``PYTHONPATH=<checkout>/service``: it only uses what every
version of ``animsdl.operations`` offers.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

#: One line each, ``{i}`` its number: a file is this line over and over, after the head.
ERROR_LINES = {
    # SDL201: a value is missing.
    "missing-value": ("DEFINITION\n", "scalar a{i} = ;\n"),
    # SDL101: a character that starts no token.
    "bad-char": ("DEFINITION\n", "scalar a{i} = 1 @;\n"),
    # SDL201: the ';' is missing at the end of the line.
    "missing-semicolon": ("DEFINITION\n", "scalar a{i} = 1\n"),
    # SDL302 with a did-you-mean against every scalar declared.
    "undefined": ("DEFINITION\n", "scalar a{i} = b{i};\n"),
    # SDL301 with a related location.
    "duplicate": ("DEFINITION\nscalar d = 1;\n", "scalar d = 1;\n"),
    # SDL104: a number that overflows.
    "overflow": ("DEFINITION\n", "scalar a{i} = 1e999;\n"),
    # SDL202: a brace that closes nothing.
    "stray-brace": ("DEFINITION\n", "}}\n"),
    # SDL340 (info): a declaration kept as text.
    "skipped": ("DEFINITION\n", "light spot{i} (1, 2);\n"),
    # SDL407 with a did-you-mean, and SDL302 for the action.
    "channel": ("HIERARCHY\n", '{{ type "Dag Node" (); channel "X Translat" (act{i}); }}\n'),
}

_CHILD = r"""
import json, resource, sys, time, tracemalloc
from animsdl.operations import Reading, Source, render_report, validate
from animsdl.render import RenderContext

folder, names, mode = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3]
sources = [Source(name, open(f"{folder}/{name}", "rb").read()) for name in names]
size = sum(len(s.data) for s in sources)
if mode == "baseline":
    print(json.dumps({"rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}))
    raise SystemExit
if mode == "traced":
    tracemalloc.start()
wall, cpu = time.perf_counter(), time.process_time()
report = validate(sources, Reading())
written = sum(len(render_report(report, f, RenderContext())) for f in ("json", "text"))
wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
peak = tracemalloc.get_traced_memory()[1] if mode == "traced" else 0
first = report.files[0].summary
print(json.dumps({
    "size": size, "wall": wall, "cpu": cpu, "peak": peak,
    "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
    "summary": [first.errors, first.warnings, first.infos], "written": written,
}))
"""


def _error_file(folder: Path, kind: str, size: int) -> list[str]:
    """Written as it is made: this process stays small, since a child's peak resident memory
    starts from its parent's (Linux keeps ``ru_maxrss`` across fork and exec)."""
    head, line = ERROR_LINES[kind]
    with open(folder / f"{kind}.sdl", "w", encoding="utf-8") as out:
        out.write(head)
        total, i = len(head), 0
        while total < size:
            text = line.format(i=i)
            out.write(text)
            total += len(text)
            i += 1
    return [f"{kind}.sdl"]


def _chain(folder: Path, length: int) -> list[str]:
    """``f0.sdl`` includes ``f1.sdl`` ... each about 4.4 KB: a hundred scalars, each one more than
    the one before (the first one more than the last of the file below), four curves and a node
    whose channels use them and the file below's first curve. Every file needs its includes and
    sees the declarations of all the files below it."""
    names = [f"f{i}.sdl" for i in range(length)]
    for i, name in enumerate(names):
        lines = [f'#include "{names[i + 1]}"' if i + 1 < length else "", "DEFINITION"]
        lines.append(f"scalar s{i}_0 = {f's{i + 1}_99 + 1' if i + 1 < length else '0'};")
        lines.extend(f"scalar s{i}_{k} = s{i}_{k - 1} + 1;" for k in range(1, 100))
        for c in range(4):
            vertices = ",\n".join(
                f"    parameter_vertex({t}.0, {(t * 7 + c) % 13}.0, TAN_FLAT, (1.0, 0.0), "
                "TAN_FLAT, (1.0, 0.0))"
                for t in range(1, 6)
            )
            lines.append(
                f"parameter_curve c{i}_{c} ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = (\n{vertices} ) );"
            )
        below = f"c{i + 1}_0" if i + 1 < length else f"c{i}_1"
        lines.append("HIERARCHY")
        channels = " ".join(f'channel "{axis} Translate" ( c{i}_{c} );' for c, axis in enumerate("XYZ"))
        scalars = " ".join(f'channel "{axis} Rotate" ( s{i}_{k} );' for k, axis in enumerate("XYZ"))
        lines.append(f'{{ type "Dag Node" ( n{i} ); {channels} {scalars} channel "X Scale" ( {below} ); }}')
        (folder / name).write_text("\n".join(lines) + "\n")
    return names


def _run(folder: Path, names: list[str], mode: str) -> dict[str, object]:
    done = subprocess.run(
        [sys.executable, "-c", _CHILD, str(folder), json.dumps(names), mode],
        capture_output=True,
        text=True,
        check=True,
    )
    result: dict[str, object] = json.loads(done.stdout)
    return result


def _measure(label: str, folder: Path, names: list[str], baseline: int) -> None:
    timed = _run(folder, names, "timed")
    traced = _run(folder, names, "traced")
    size = float(str(timed["size"]))
    megabytes = size / 1e6
    wall, cpu = float(str(timed["wall"])), float(str(timed["cpu"]))
    rss = (int(str(timed["rss"])) - baseline) / size
    peak = int(str(traced["peak"])) / size
    print(
        f"| {label:<22} | {megabytes:6.1f} | {wall:7.1f} | {wall / megabytes:6.2f} | {cpu / megabytes:6.2f} "
        f"| {rss:6.1f} | {peak:6.1f} | {timed['summary']} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--megabytes", type=float, default=16.0, help="size of each error file (MiB)")
    parser.add_argument("--chain", type=int, default=500, help="files in the #include chain")
    parser.add_argument("--kinds", default=",".join(ERROR_LINES), help="error lines to try")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="animsdl-bench-") as name:
        folder = Path(name)
        baseline = int(str(_run(folder, [], "baseline")["rss"]))
        print(
            f"| {'input':<22} | {'MB':>6} | {'wall s':>7} | {'s/MB':>6} | {'cpu/MB':>6} | {'rss x':>6} ",
            end="",
        )
        print(f"| {'traced':>6} | summary (errors, warnings, infos) |")
        print(f"|{'-' * 24}|{'-' * 8}|{'-' * 9}|{'-' * 8}|{'-' * 8}|{'-' * 8}|{'-' * 8}|{'-' * 35}|")
        if args.chain:
            _measure(f"include chain of {args.chain}", folder, _chain(folder, args.chain), baseline)
        for kind in filter(None, args.kinds.split(",")):
            names = _error_file(folder, kind, int(args.megabytes * (1 << 20)))
            _measure(kind, folder, names, baseline)
            (folder / names[0]).unlink()


if __name__ == "__main__":
    main()
