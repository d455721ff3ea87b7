"""Validation of many files by a pool of processes (``animsdl validate --jobs N``).

The include graph is found first, in this process, exactly as one job finds it
(``plan_files``); its groups (files that include one another, directly or not, with the files
found on disk for them) are then read apart, each whole in one process, and a file's result
depends only on its group (``BatchPlan``). The reports come back in the order of the files,
so the output is the one of ``--jobs 1`` byte for byte (the report's listing limit is applied
here, in the files' order, once all are back).

Consecutive groups go to a process together, in parts of about ``_PART_FILES`` files, so that
each part's sending and its reports' return cost little beside reading it, and a few parts per
process even out the load. Processes are started by fork where the platform has it (a
command line program holds no threads that fork could break): a new interpreter per process
would cost what reading a few hundred small files costs.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor

from ..documents import ValidationReport, validation_report
from ..sdl.batch import BatchPlan, Source
from ..sdl.reading import Limits, Result
from .reading import Reading, plan_files, within_report

__all__ = ["validate_in_jobs"]

#: Files per part sent to one process at a time (fewer when that leaves a process idle, but
#: never fewer than ``_MIN_PART``: a batch of a few files is read here, without a pool).
_PART_FILES = 256
_MIN_PART = 16


def validate_in_jobs(sources: Sequence[Source], reading: Reading, jobs: int) -> ValidationReport:
    """``validate`` by up to ``jobs`` processes; the same report, whatever ``jobs``."""
    plan = plan_files(sources, reading)
    parts = _parts(plan, jobs)
    plans = [plan.part(p) for p in parts]
    if jobs <= 1 or len(parts) <= 1:
        pieces = [_read_part(p, reading.limits) for p in plans]
    else:
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("fork" if "fork" in methods else None)
        with ProcessPoolExecutor(max_workers=min(jobs, len(parts)), mp_context=context) as pool:
            pieces = list(pool.map(_read_part, plans, [reading.limits] * len(plans)))
    by_number: dict[int, Result] = {}
    for numbers, piece in zip(parts, pieces, strict=True):
        # A part's sources are its smallest numbers (sources come before files found on disk).
        by_number.update(zip(sorted(numbers), piece, strict=False))
    results = (by_number.pop(number) for number in range(plan.sources))
    return validation_report(list(within_report(results, reading.limits)))


def _parts(plan: BatchPlan, jobs: int) -> list[list[int]]:
    """Consecutive groups joined into parts of ``_MIN_PART`` to ``_PART_FILES`` files (four
    parts per process when there are enough files)."""
    size = min(_PART_FILES, max(_MIN_PART, -(-len(plan.files) // max(1, 4 * jobs))))
    parts: list[list[int]] = []
    current: list[int] = []
    for group in plan.groups():
        current.extend(group)
        if len(current) >= size:
            parts.append(current)
            current = []
    if current:
        parts.append(current)
    return parts


def _read_part(part: BatchPlan, limits: Limits) -> list[Result]:
    """The results of a part's sources, in order, without their documents (what one process
    sends back: the report's models are made once the report's listing limit is applied).

    The part's sources are read as a report's files: past what the first of them list, the
    report can list nothing of the rest whatever the parts before, so they are read listing
    nothing (``BatchPlan.read``): less to read and to send back, the same report."""
    final = part.read(range(len(part.files)), limits, report=True)
    return [final.pop(number).without_document() for number in range(part.sources)]
