"""What the document model costs (``animsdl parse``), against the core's read of the same file.

    python bench/documents.py [--megabytes 5] [--blocks 666666] [--repeat 3]

Two inputs: a generated realistic scene (bench/sdlgen.py) and ``HIERARCHY`` followed by lines of
``{}`` (the most nodes per byte a file can hold). For each, in this process: the CPU time of the
core's ``read`` alone (the baseline), of ``document_model`` + ``to_json`` on top of it, and of the
three together (medians; CPU time, since the machine may be shared), their peak traced memory
(tracemalloc, in separate untimed runs; "on top" counts from what the read keeps), and the
answer's size; then ``animsdl parse`` in a child process, its CPU time and its peak resident
memory (``ru_maxrss``, which counts the interpreter and its libraries too). Prints a table;
asserts nothing.
"""

from __future__ import annotations

import argparse
import gc
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from animsdl.documents import document_model, to_json
from animsdl.sdl.reading import Result, read
from bench.sdlgen import generate


def _seconds(function: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        gc.collect()
        start = time.process_time()
        function()
        times.append(time.process_time() - start)
    return statistics.median(times)


def _peak(function: Callable[[], object]) -> int:
    """The peak traced memory of ``function`` above what was traced when it started."""
    gc.collect()
    tracemalloc.start()
    try:
        function()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def _child(path: str) -> tuple[float, int, int]:
    """CPU seconds, peak resident bytes and answer bytes of ``animsdl parse`` in a new process."""
    command = [str(Path(sys.executable).with_name("animsdl")), "parse", path]
    with tempfile.TemporaryFile() as out:
        process = subprocess.Popen(command, stdout=out)
        _, _, usage = os.wait4(process.pid, 0)
        return usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024, out.seek(0, os.SEEK_END)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--megabytes", type=float, default=5.0)
    parser.add_argument("--blocks", type=int, default=666_666)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    inputs = {
        "generated scene": generate(int(args.megabytes * 1_000_000)).encode(),
        "lines of {}": ("HIERARCHY\n" + "{}\n" * args.blocks).encode(),
    }
    head = f"| {'input':<16} | {'MB':>5} | {'run':<34} | {'CPU s/MB':>8} | {'peak x file':>11} | {'answer x file':>13} |"
    print(head)
    print(f"|{'-' * 18}|{'-' * 7}|{'-' * 36}|{'-' * 10}|{'-' * 13}|{'-' * 15}|")
    for label, data in inputs.items():
        megabytes = len(data) / 1e6
        result = read(data, "bench.sdl")
        answer = len(to_json(document_model(result)))

        def core(data: bytes = data) -> object:
            return read(data, "bench.sdl")

        def documents(result: Result = result) -> object:
            return to_json(document_model(result))

        def whole(data: bytes = data) -> object:
            return to_json(document_model(read(data, "bench.sdl")))

        with tempfile.NamedTemporaryFile(suffix=".sdl") as file:
            file.write(data)
            file.flush()
            cpu, resident, written = _child(file.name)
        rows = [
            ("read (the core; baseline)", _seconds(core, args.repeat), _peak(core), None),
            ("document model + JSON, on top", _seconds(documents, args.repeat), _peak(documents), answer),
            ("read + document model + JSON", _seconds(whole, args.repeat), _peak(whole), answer),
            ("animsdl parse, child process (RSS)", cpu, resident, written),
        ]
        del result
        for run, seconds, peak, size in rows:
            ratio = f"{size / len(data):13.1f}" if size is not None else f"{'':>13}"
            print(
                f"| {label:<16} | {megabytes:5.2f} | {run:<34} | {seconds / megabytes:8.2f} |"
                f" {peak / len(data):11.1f} | {ratio} |"
            )


if __name__ == "__main__":
    main()
