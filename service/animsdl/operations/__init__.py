"""The operations every front door calls: validate, parse, evaluate, format, diff, bake, export and the catalogue, as plain
functions from sources and options to documents.

Front doors (the CLI, the HTTP API, the webhook, the page's server side) reach the core only
through here; ``make lint`` checks it. The core types a caller needs to say what it wants
(``Source``, ``Limits``, ``SampleRequest``), what a bake gives back (``Baked``, ``BakeReport``,
``ChannelBake``) and the errors it may get back are re-exported.
"""

from __future__ import annotations

from ..sdl.baking import Baked, BakeReport, BakingError, ChannelBake
from ..sdl.batch import Source
from ..sdl.reading import DEFAULT_LIMITS, Limits, warm_up
from ..sdl.sampling import SampleRequest, SamplingError, parse_times
from .bake import Baking, bake_source
from .cache import ReadCache
from .check import ModelTooLarge, parse, render_report, render_report_chunks, validate
from .deadline import Deadline, DeadlineExceeded, until
from .diff import DEFAULT_TOLERANCE, DIFF_FORMATS, CompareRequest, DiffOutcome, DiffSide, TimeRange, diff
from .evaluate import Sampling, TooManySamples, evaluate
from .export import EXPORT_MEDIA_TYPES, EXPORT_TARGETS, ExportError, Exporting, ExportOptions, export_source
from .format import format_source
from .jobs import validate_in_jobs
from .paths import DuplicatePath, label_key
from .provenance import local_render_context, webhook_provenance
from .reading import Reading
from .rules import UnknownRule, rule, rules

__all__ = [
    "DEFAULT_LIMITS",
    "DEFAULT_TOLERANCE",
    "DIFF_FORMATS",
    "EXPORT_MEDIA_TYPES",
    "EXPORT_TARGETS",
    "BakeReport",
    "Baked",
    "Baking",
    "BakingError",
    "ChannelBake",
    "CompareRequest",
    "Deadline",
    "DeadlineExceeded",
    "DiffOutcome",
    "DiffSide",
    "DuplicatePath",
    "ExportError",
    "ExportOptions",
    "Exporting",
    "Limits",
    "ModelTooLarge",
    "ReadCache",
    "Reading",
    "SampleRequest",
    "Sampling",
    "SamplingError",
    "Source",
    "TimeRange",
    "TooManySamples",
    "UnknownRule",
    "bake_source",
    "diff",
    "evaluate",
    "export_source",
    "format_source",
    "label_key",
    "local_render_context",
    "parse",
    "parse_times",
    "render_report",
    "render_report_chunks",
    "rule",
    "rules",
    "until",
    "validate",
    "validate_in_jobs",
    "warm_up",
    "webhook_provenance",
]
