"""SARIF 2.1.0, the static-analysis format GitHub code scanning (and many editors) ingest.

Contract: the output is one SARIF log with one run. The driver lists every rule of the catalogue,
in catalogue order, so a result's ``ruleIndex`` is stable across reports and a consumer can show
the rule's help even for codes this report does not contain; a rule's ``name`` is the catalogue's
Pascal-case name, its ``messageStrings`` its message templates, and ``helpUri`` (with the link in
its help) is written only when a public URL is configured. ``results`` is always present, empty
for a clean report. Every artifact URI is a relative reference under ``%SRCROOT%``, absolute paths
included (a file outside the root climbs out with ``..``; one on another Windows drive is under a
base id of that drive), because code scanning only matches repository-relative locations; where
the root is a folder on disk, ``originalUriBaseIds`` says which. Columns count Unicode code points,
like the report. A result's message has ``id`` and ``arguments`` (the catalogue's template and its
fields, ``Rule.render``) and the ``text`` they make, ending with a period; with a hint, the
template's ``<id>.hint`` form takes the hint as its last argument (in single quotes, like every
field). A region carries a ``snippet`` and the location a ``contextRegion`` (``sdl.excerpts``:
bounded, escaped) when the report has the file's text. ``versionControlProvenance`` is written
when the context knows the repository.

Each result carries a ``partialFingerprints`` entry that ignores where the problem is: it hashes
the code, the file, the logical location and the message (with line numbers and offsets taken
out), plus how many identical problems came before it in the file. Inserting lines above a
problem therefore keeps its fingerprint, so code scanning tracks the alert instead of reopening it.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
from collections import Counter
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any
from urllib.parse import quote

from pydantic_core import to_json

from .. import __version__
from ..documents import DiagnosticModel, Range, ValidationReport, rule_url
from ..sdl.catalogue import RULES, Rule
from ..sdl.diagnostics import SourceMap
from ..sdl.excerpts import context as excerpt_context
from ..sdl.excerpts import snippet as excerpt_snippet

if TYPE_CHECKING:
    from . import Provenance, RenderContext

__all__ = ["render_sarif", "sarif_chunks"]

#: The schema URI the SARIF SDK itself writes for 2.1.0 (and its Multitool resolves offline).
_SCHEMA = "https://schemastore.azurewebsites.net/schemas/json/sarif-2.1.0.json"
_SRCROOT = "%SRCROOT%"

_LEVELS = {"error": "error", "warning": "warning", "info": "note"}
_RULE_INDEX = {code: index for index, code in enumerate(RULES)}
#: Parts of a message that change when lines move ("first at line '3'", "at byte offset '11'").
_MOVABLE = re.compile(r"\b(line|offset) '\d+'")
_FINGERPRINT_KEY = "animsdl/v1"

Json = dict[str, Any]


def _message_string(pieces: tuple[str | int, ...]) -> str:
    """A catalogue template as a SARIF message string: ``{n}`` placeholders, literal braces
    doubled, a final period (the message text ends with it too)."""
    text = "".join(
        piece.replace("{", "{{").replace("}", "}}") if isinstance(piece, str) else f"{{{piece}}}"
        for piece in pieces
    )
    return text if _ends_sentence(pieces) else text + "."


def _ends_sentence(pieces: tuple[str | int, ...]) -> bool:
    return bool(pieces) and isinstance(pieces[-1], str) and pieces[-1].endswith(".")


def _message_strings(rule: Rule) -> Json:
    """Each template by its variant, and its ``.hint`` form (the hint its last argument, in
    single quotes like every field)."""
    strings: Json = {}
    for variant in rule.messages:
        pieces = rule.pieces(variant)
        base = _message_string(pieces)
        strings[variant] = {"text": base}
        strings[f"{variant}.hint"] = {"text": f"{base} Hint: '{{{_argument_count(pieces)}}}'."}
    return strings


def _argument_count(pieces: tuple[str | int, ...]) -> int:
    return max((piece + 1 for piece in pieces if isinstance(piece, int)), default=0)


@functools.lru_cache(maxsize=8)
def _rules(public_url: str | None) -> tuple[Json, ...]:
    """Every rule of the catalogue as the driver lists it: the same in every log of one public
    URL, so made once (their message strings took 1.5 ms a log). Only written, never changed."""
    return tuple(_rule(rule, public_url) for rule in RULES.values())


def _rule(rule: Rule, public_url: str | None) -> Json:
    help_uri = public_url + rule_url(rule.code) if public_url else None
    markdown = f"{rule.description}\n\n{rule.help}"
    entry: Json = {
        "id": rule.code,
        "name": rule.name,
        "shortDescription": {"text": rule.title},
        "fullDescription": {"text": rule.description},
        "messageStrings": _message_strings(rule),
        "help": {
            "text": rule.help,
            "markdown": f"{markdown}\n\n[{rule.code}: {rule.title}]({help_uri})" if help_uri else markdown,
        },
    }
    if help_uri:
        entry["helpUri"] = help_uri
    entry["defaultConfiguration"] = {"level": _LEVELS[rule.severity.value]}
    entry["properties"] = {"tags": ["animation-sdl"]}
    return entry


def _message(d: DiagnosticModel) -> Json:
    """The message as ``text``, and as ``id`` and ``arguments`` when the report kept them; the
    text is the template filled with the arguments, so the two never disagree."""
    # Read from where pydantic keeps it: ``d._template`` goes through its ``__getattr__`` (4 µs).
    template = (d.__pydantic_private__ or {}).get("_template")
    if template is None or d.code not in RULES:
        return {"text": f"{d.message} Hint: {d.hint}" if d.hint else d.message}
    variant, arguments = template
    pieces = RULES[d.code].pieces(variant)
    text = "".join(piece if isinstance(piece, str) else arguments[piece] for piece in pieces)
    text = text if _ends_sentence(pieces) else text + "."
    if d.hint:
        hint = d.hint[:-1] if d.hint.endswith(".") else d.hint
        return {"text": f"{text} Hint: '{hint}'.", "id": f"{variant}.hint", "arguments": [*arguments, hint]}
    return {"text": text, "id": variant, "arguments": list(arguments)}


def _artifact_location(path: str, root: str | None, drives: dict[str, str]) -> Json:
    """``path`` as a relative POSIX reference. With a ``root`` (a folder on disk) it is taken from
    the current directory and made relative to the root, climbing out with ``..`` where it lies
    outside; on another Windows drive it is under the base id ``DRIVE_<letter>`` (recorded in
    ``drives``). Without a root the path is a label: a leading ``/``, drive or ``./`` is dropped."""
    base = _SRCROOT
    if root is not None:
        absolute = os.path.abspath(path)
        try:
            posix = os.path.relpath(absolute, root).replace("\\", "/")
        except ValueError:
            drive, rest = os.path.splitdrive(absolute)
            base = "DRIVE_" + drive.rstrip(":").upper()
            drives[base] = _file_uri(drive + "/")
            posix = rest.replace("\\", "/")
    else:
        posix = os.path.splitdrive(path.replace("\\", "/"))[1]
    posix = posix.lstrip("/")
    while posix.startswith("./"):
        posix = posix[2:]
    return {"uri": quote(posix, errors="surrogatepass"), "uriBaseId": base}


def _file_uri(folder: str) -> str:
    """A folder on disk as an absolute ``file:`` URI ending with ``/``."""
    posix = folder.replace("\\", "/")
    posix = posix if posix.startswith("/") else "/" + posix
    return "file://" + quote(posix if posix.endswith("/") else posix + "/", safe="/:", errors="surrogatepass")


def _region(span: Range) -> Json:
    """1-based and end-exclusive, like the report; an end not after the start is zero-width."""
    start = (max(span.start.line, 1), max(span.start.column, 1))
    end = max((span.end.line, span.end.column), start)
    return {
        "startLine": start[0],
        "startColumn": start[1],
        "endLine": end[0],
        "endColumn": end[1],
        "charOffset": max(span.start.offset, 0),
        "charLength": max(span.end.offset - span.start.offset, 0),
    }


def _physical(artifact: Json, span: Range, source: SourceMap | None) -> Json:
    """The artifact and region; with the file's text the region's ``snippet`` and the lines
    around it as ``contextRegion`` (unless no context is larger than the region)."""
    region = _region(span)
    if source is None:
        return {"artifactLocation": artifact, "region": region}
    offset, length = region["charOffset"], region["charLength"]
    region["snippet"] = {"text": excerpt_snippet(source, offset, offset + length)}
    around = excerpt_context(source, offset, offset + length, (region["startLine"], region["endLine"]))
    if around is None:
        return {"artifactLocation": artifact, "region": region}
    context = {
        "startLine": around.start.line,
        "startColumn": around.start.column,
        "endLine": around.end.line,
        "endColumn": around.end.column,
        "charOffset": around.start.offset,
        "charLength": around.end.offset - around.start.offset,
        "snippet": {"text": around.text},
    }
    return {"artifactLocation": artifact, "region": region, "contextRegion": context}


def _fingerprint(uri: str, d: DiagnosticModel, seen: Counter[tuple[str, ...]]) -> str:
    identity = (d.code, uri, d.where or "", _MOVABLE.sub(r"\1", d.message))
    occurrence = seen[identity]
    seen[identity] += 1
    return hashlib.sha256("\0".join((*identity, str(occurrence))).encode(errors="surrogatepass")).hexdigest()


#: Where the results go in the log written without them: a string no result text can hold.
_RESULTS = "\0animsdl-results\0"
#: Results written by one call of the compiled writer, and so in one piece of the log.
_BATCH = 64
#: A result's lines in the log: ``to_json(indent=2)`` writes a list's items at two spaces, the
#: log holds them at eight (log, runs, the run, results).
_INDENT = "\n      "


def render_sarif(report: ValidationReport, context: RenderContext) -> str:
    """The report as a SARIF 2.1.0 log: the JSON document and a final newline, nothing else;
    ``sarif_chunks`` joined.

    The pieces go straight onto the end of one string, not into a list joined at the end, which
    held the log twice over (10,000 results are 15 MB of text): CPython extends a string nothing
    else refers to (``+=`` on a local), so the log is held once.
    """
    text = ""
    for chunk in sarif_chunks(report, context):
        text += chunk
    return text


def sarif_chunks(report: ValidationReport, context: RenderContext) -> Iterator[str]:
    """The SARIF log in pieces, for a writer that sends them as they come: the log up to its
    results, the results ``_BATCH`` at a time, then the rest of the log and the final newline.

    The text is ``json.dumps(log, indent=2)``'s, but the results are written by pydantic's
    compiled writer a batch at a time as they are made: the standard encoder writes indented
    JSON in pure Python (a few dozen pieces per result, 9 KB and 64 µs a result, all held until
    the end), and so did a hand-made writer of the same text (30 µs a result).
    """
    public_url = context.public_url.rstrip("/") if context.public_url else None
    drives: dict[str, str] = {}
    artifacts = [_artifact_location(file.path, context.source_root, drives) for file in report.files]
    driver: Json = {"name": "animsdl", "version": __version__}
    if public_url:
        driver["informationUri"] = f"{public_url}/docs"
    driver["rules"] = _rules(public_url)
    run: Json = {"tool": {"driver": driver}}
    if context.provenance is not None:
        run["versionControlProvenance"] = [_provenance(context.provenance)]
    bases = {_SRCROOT: context.source_root} if context.source_root is not None else {}
    if bases or drives:
        run["originalUriBaseIds"] = {
            **{name: {"uri": _file_uri(folder)} for name, folder in bases.items()},
            **{name: {"uri": uri} for name, uri in drives.items()},
        }
    run |= {"columnKind": "unicodeCodePoints", "results": _RESULTS}
    log = {"$schema": _SCHEMA, "version": "2.1.0", "runs": [run]}
    # The same text as the standard encoder's, written by the compiled one: the log around the
    # results holds every rule of the catalogue (4.6 ms indented by ``json.dumps``, 0.4 here).
    before, after = _indented(log).split(_indented(_RESULTS))
    if not any(file.diagnostics for file in report.files):
        yield before + "[]" + after + "\n"
        return
    yield before + "["
    separator = ""
    batch: list[Json] = []
    for file, artifact in zip(report.files, artifacts, strict=True):
        seen: Counter[tuple[str, ...]] = Counter()
        for d in file.diagnostics:
            batch.append(_result(d, file._source, artifact, _fingerprint(artifact["uri"], d, seen)))
            if len(batch) == _BATCH:
                yield separator + _results_text(batch)
                separator, batch = ",", []
    if batch:
        yield separator + _results_text(batch)
    yield "\n      ]" + after + "\n"


def _indented(value: object) -> str:
    """``json.dumps(value, indent=2)``'s text (ASCII, escapes as it writes them), compiled."""
    return to_json(value, indent=2, ensure_ascii=True).decode()


def _results_text(results: list[Json]) -> str:
    """Results as the log holds them: each on its own lines at its level, a comma between."""
    return _indented(results)[1:-2].replace("\n", _INDENT)


def _result(d: DiagnosticModel, source: SourceMap | None, artifact: Json, fingerprint: str) -> Json:
    """A result: rule, level, message, the location, the fingerprint, related locations."""
    result: Json = {"ruleId": d.code}
    if d.code in _RULE_INDEX:
        result["ruleIndex"] = _RULE_INDEX[d.code]
    result["level"] = _LEVELS[d.severity]
    result["message"] = _message(d)
    location: Json = {"physicalLocation": _physical(artifact, d.range, source)}
    if d.where:
        location["logicalLocations"] = [{"fullyQualifiedName": d.where}]
    result["locations"] = [location]
    result["partialFingerprints"] = {_FINGERPRINT_KEY: fingerprint}
    if d.related:
        result["relatedLocations"] = [
            {
                "id": number,
                "physicalLocation": _physical(artifact, r.range, source),
                "message": {"text": r.message},
            }
            for number, r in enumerate(d.related, start=1)
        ]
    return result


def _provenance(provenance: Provenance) -> Json:
    """The repository and revision; its root is ``%SRCROOT%`` (a checkout's top, or the root
    the webhook's labels are relative to)."""
    details: Json = {"repositoryUri": provenance.repository_uri}
    if provenance.revision_id:
        details["revisionId"] = provenance.revision_id
    if provenance.branch:
        details["branch"] = provenance.branch
    details["mappedTo"] = {"uriBaseId": _SRCROOT}
    return details
