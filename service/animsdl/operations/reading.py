"""How the files of one request are read: the limits, where ``#include`` targets are found, and
the cache of recently read files.

Every operation reads through ``read_files``, so the CLI, the API and the webhook agree on what a
batch is: files sent together have distinct paths and resolve their ``#include`` lines among
themselves, or on disk beside each file when ``Reading.on_disk`` is set (the CLI), each file
read once however it is named.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

from ..sdl.batch import BatchPlan, FindInclude, Source, plan_batch, read_batch
from ..sdl.reading import DEFAULT_LIMITS, Limits, Result
from .cache import ReadCache
from .deadline import Deadline
from .paths import distinct_labels, once_on_disk

__all__ = ["Reading", "plan_files", "read_files", "within_report"]


@dataclass(frozen=True, slots=True)
class Reading:
    limits: Limits = DEFAULT_LIMITS
    #: ``#include`` targets are looked for on disk beside the including file (the C
    #: preprocessor's rule), not only among the files sent; paths are then file paths, not labels.
    on_disk: bool = False
    #: Where a single file sent alone is looked up by content before it is read.
    cache: ReadCache | None = None


def read_files(
    sources: Sequence[Source], reading: Reading, deadline: Deadline | None = None, *, report: bool = False
) -> list[Result]:
    """One result per source, in order: per file on disk, or ``DuplicatePath`` for sent files
    with the same path (``paths``); past ``deadline`` the batch stops before its next file
    (``DeadlineExceeded``). ``report``: the sources are one report's files, so those past its
    listing limit are read listing nothing (``BatchPlan.read``)."""
    between = deadline.check if deadline is not None else None
    if reading.on_disk:
        plan = plan_files(sources, reading)
        final = plan.read(range(len(plan.files)), reading.limits, between, report=report)
        return [final[number] for number in range(plan.sources)]
    distinct_labels(sources)
    if len(sources) == 1 and reading.cache is not None:
        if deadline is not None:
            deadline.check()
        return [reading.cache.read(sources[0].data, sources[0].path, reading.limits)]
    return read_batch(sources, reading.limits, between=between, report=report)


def within_report(results: Iterable[Result], limits: Limits) -> Iterator[Result]:
    """The results of one report's files, in its order, listing at most
    ``limits.max_report_diagnostics`` diagnostics over them all: the first files' are listed,
    the rest counted (``Result.listing_at_most``). In the report's order, not the order files
    are read in, so the report is the same however its files were read (``--jobs``)."""
    left = limits.max_report_diagnostics
    for result in results:
        result = result.listing_at_most(left, limits.max_report_diagnostics)
        left -= sum(d.code != "SDL209" for d in result.diagnostics)
        yield result


def plan_files(sources: Sequence[Source], reading: Reading) -> BatchPlan:
    """The batch's include graph, found as ``read_files`` finds it (files on disk once, their
    targets beside them; else ``DuplicatePath`` for two sent files with one path)."""
    if reading.on_disk:
        files = once_on_disk(sources)
        finder = _on_disk([s.path for s in files])
        return plan_batch(files, locate=finder, load=_from_disk, labels=False)
    distinct_labels(sources)
    return plan_batch(sources)


def _on_disk(paths: Sequence[str]) -> FindInclude:
    """``#include`` targets beside the including file, as the C preprocessor finds them."""
    given = {os.path.abspath(p): p for p in paths if p != "-"}

    def locate(including: str, target: str) -> tuple[str | None, str | None]:
        folder = os.path.dirname(including) if including != "-" else os.curdir
        candidate = os.path.abspath(os.path.join(folder, target))
        if candidate in given:
            return given[candidate], None
        return (candidate, None) if os.path.isfile(candidate) else (None, "missing")

    return locate


def _from_disk(path: str) -> bytes | None:
    try:
        with open(path, "rb") as handle:
            return handle.read()
    except OSError:
        return None
