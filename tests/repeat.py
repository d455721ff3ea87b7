"""Run the timing-prone tests several times in a row and fail on any difference between runs.

``make test-repeat`` calls this: the server, Redis, page and slow tests (the ones that start
processes, drive a browser or push large inputs) run ``--runs`` times, each in a fresh pytest
process. Every test's outcome is recorded from pytest's JUnit XML; the table printed at the end
has one row per test whose outcome was not "passed" in every run, and the exit status is 1 when
there is any.

    python -m tests.repeat --runs 5 [-- extra pytest arguments]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ElementTree
from collections import defaultdict
from pathlib import Path

MARKERS = "slow or server or browser or redis"


def _outcomes(report: Path) -> dict[str, str]:
    outcomes: dict[str, str] = {}
    for case in ElementTree.parse(report).getroot().iter("testcase"):
        name = f"{case.get('classname')}::{case.get('name')}"
        verdicts = [child.tag for child in case if child.tag in ("failure", "error", "skipped")]
        outcomes[name] = verdicts[0] if verdicts else "passed"
    return outcomes


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("pytest_args", nargs="*", help="passed on to pytest (after --)")
    options = parser.parse_args(argv)
    table: dict[str, list[str]] = defaultdict(lambda: ["absent"] * options.runs)
    with tempfile.TemporaryDirectory() as scratch:
        for run in range(options.runs):
            report = Path(scratch) / f"run{run}.xml"
            command = [
                sys.executable,
                "-m",
                "pytest",
                "-q",
                "-p",
                "no:cacheprovider",
                "-m",
                MARKERS,
                f"--junitxml={report}",
                *options.pytest_args,
            ]
            code = subprocess.run(command, check=False).returncode
            if not report.exists():
                print(f"run {run + 1}: pytest exited {code} without a report", file=sys.stderr)
                return 1
            for name, outcome in _outcomes(report).items():
                table[name][run] = outcome
            print(f"run {run + 1} of {options.runs}: pytest exited {code}", flush=True)
    unstable = {name: row for name, row in table.items() if any(outcome != "passed" for outcome in row)}
    for name, row in sorted(unstable.items()):
        print(f"{' '.join(f'{outcome:7}' for outcome in row)}  {name}")
    print(
        f"{len(table)} tests x {options.runs} runs: {len(table) - len(unstable)} passed every run, {len(unstable)} did not"
    )
    return 1 if unstable or not table else 0


if __name__ == "__main__":
    raise SystemExit(main())
