"""Validate and parse: files in, documents out.

The CLI, the HTTP routes and the webhook all call these; each adds only its own transport work
(arguments and exit codes, bodies and status codes, signatures).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

from ..documents import DocumentModel, ValidationReport, document_model, validation_report
from ..render import REPORT_FORMATS, RenderContext, report_chunks
from ..sdl.batch import Source
from .deadline import Deadline
from .reading import Reading, read_files, within_report

__all__ = ["ModelTooLarge", "parse", "render_report", "render_report_chunks", "validate"]

#: Characters of node ids a document model may hold per byte of its file, and at least: ids are
#: dotted paths (``0.0.0...``), so a tower of empty blocks 900 deep is 1,800 bytes whose model
#: writes 810,000 characters of ids three times over (id, parent, children). Any file of
#: ordinary depth is far below (the 8.4 MB bench file's 300-level chain: 0.1 per byte).
ID_CHARACTERS_PER_BYTE = 64
ID_CHARACTERS_AT_LEAST = 1 << 20


class ModelTooLarge(ValueError):
    """A file whose document model would be out of all proportion to it (its node ids)."""

    def __init__(self, path: str, characters: int, limit: int) -> None:
        super().__init__(
            f"the document model of {path!r} would hold at least {characters:,} characters of node "
            f"ids, more than {limit:,} ({ID_CHARACTERS_PER_BYTE} a byte of the file): its hierarchy "
            "is too deep for its size to be written; validating the file reports it"
        )
        self.characters = characters
        self.limit = limit


def validate(
    sources: Sequence[Source], reading: Reading, *, deadline: Deadline | None = None
) -> ValidationReport:
    """The validation report of files read together (their ``#include`` lines resolve), listing
    at most ``max_report_diagnostics`` diagnostics over them all; past ``deadline``,
    ``DeadlineExceeded`` before the next file is read."""
    results = (r.without_document() for r in read_files(sources, reading, deadline, report=True))
    return validation_report(list(within_report(results, reading.limits)))


def parse(
    source: Source,
    reading: Reading,
    *,
    includes: Sequence[Source] = (),
    deadline: Deadline | None = None,
    vertices: bool = True,
) -> DocumentModel:
    """The document model of one file (with the arc length of every sound curve); its
    ``#include`` lines resolve among ``includes``, the other files of its batch. Without
    ``vertices`` the parameter curves' vertices are left empty (a small first model).
    ``ModelTooLarge`` when its node ids alone would be far more than the file (see above)."""
    result = read_files([source, *includes], reading, deadline)[0]
    if result.document is not None:
        characters = result.document.hierarchy.id_characters_at_least()
        limit = max(ID_CHARACTERS_AT_LEAST, ID_CHARACTERS_PER_BYTE * len(source.data))
        if characters > limit:
            raise ModelTooLarge(result.path, characters, limit)
    return document_model(result, vertices=vertices)


def render_report(report: ValidationReport, format: str, context: RenderContext) -> str:
    """The report in one of ``REPORT_FORMATS`` (text, json, sarif, junit, github)."""
    return REPORT_FORMATS[format](report, context)


def render_report_chunks(report: ValidationReport, format: str, context: RenderContext) -> Iterator[str]:
    """``render_report``'s text in pieces, made as they are taken: a front door writes each as it
    comes, so a SARIF log (many times the file for a file full of errors) is never held whole."""
    return report_chunks(report, format, context)
