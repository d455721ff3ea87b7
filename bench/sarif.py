"""What SARIF's snippets, context regions and message arguments cost, against the same report
without them and against the JSON report.

    python bench/sarif.py [--results 10000] [--repeat 3]

Two inputs: ``--results`` lines of ``scalar = ;`` (one error each, short lines) and one line of
16 MiB holding a few errors (the case the excerpt caps are for). For each, in this process: the
wall time of the JSON report (a baseline), of SARIF from the report as read (snippets, context
regions, message ids and arguments), and of SARIF from the same report read back from its JSON
(which keeps neither the file's text nor the arguments: the results as they were before them);
medians, and each answer's size per result. Prints a table; asserts nothing.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from animsdl.documents import ValidationReport, to_json, validation_report
from animsdl.render import RenderContext
from animsdl.render.sarif import render_sarif
from animsdl.sdl.reading import read
from bench.timing import median_seconds

CONTEXT = RenderContext("https://animsdl.example.org", source_root="/srv/shots")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--results", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    inputs = {
        f"{args.results} short lines": "DEFINITION\n" + "scalar = ;\n" * args.results,
        "one 16 MiB line": "DEFINITION " + "scalar = ; " * 8 + "x" * (16 << 20) + ";",
    }
    print(f"| {'input':<18} | {'run':<42} | {'results':>7} | {'ms':>8} | {'bytes/result':>12} |")
    print(f"|{'-' * 20}|{'-' * 44}|{'-' * 9}|{'-' * 10}|{'-' * 14}|")
    for label, text in inputs.items():
        report = validation_report([read(text.encode(), "shots/e.sdl")])
        bare = ValidationReport.model_validate_json(to_json(report))
        results = sum(len(f.diagnostics) for f in report.files)
        runs: list[tuple[str, Callable[[], str]]] = [
            ("JSON report (baseline)", partial(to_json, report)),
            ("SARIF without snippets or arguments", partial(render_sarif, bare, CONTEXT)),
            ("SARIF with snippets, contexts, arguments", partial(render_sarif, report, CONTEXT)),
        ]
        for run, function in runs:
            seconds = median_seconds(function, args.repeat)
            size = len(function())
            print(
                f"| {label:<18} | {run:<42} | {results:>7} | {seconds * 1000:8.1f} | {size / max(results, 1):12.0f} |"
            )


if __name__ == "__main__":
    main()
