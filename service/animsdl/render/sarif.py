"""SARIF 2.1.0, the static-analysis format GitHub code scanning (and many editors) ingest.

Contract: the output is one SARIF log with one run. The driver lists every rule of the catalogue,
in catalogue order, so a result's ``ruleIndex`` is stable across reports and a consumer can show
the rule's help even for codes this report does not contain. ``results`` is always present, empty
for a clean report. Artifact URIs are relative to ``%SRCROOT%`` (the current directory for a path
given as absolute; a file outside it keeps an absolute ``file:`` URI), because code scanning only
matches repository-relative locations. Columns count Unicode code points, like the report.

Each result carries a ``partialFingerprints`` entry that ignores where the problem is: it hashes
the code, the file, the logical location and the message (with line numbers and offsets taken
out), plus how many identical problems came before it in the file. Inserting lines above a
problem therefore keeps its fingerprint, so code scanning tracks the alert instead of reopening it.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from collections import Counter
from typing import TYPE_CHECKING, Any
from urllib.parse import quote

from .. import __version__
from ..documents import DiagnosticModel, Range, ValidationReport, rule_url
from ..sdl.catalogue import RULES, Rule

if TYPE_CHECKING:
    from . import RenderContext

__all__ = ["render_sarif"]

_SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"

_LEVELS = {"error": "error", "warning": "warning", "info": "note"}
_RULE_INDEX = {code: index for index, code in enumerate(RULES)}
#: Parts of a message that change when lines move ("first at line 3", "at byte offset 11").
_MOVABLE = re.compile(r"\b(line|offset) \d+")
_FINGERPRINT_KEY = "animsdl/v1"
_WORD = re.compile(r"[A-Za-z0-9]+")

Json = dict[str, Any]


def _rule_name(title: str) -> str:
    """``"expected token missing"`` → ``"ExpectedTokenMissing"`` (acronyms stay as written)."""
    return "".join(word[:1].upper() + word[1:] for word in _WORD.findall(title))


def _rule(rule: Rule, public_url: str) -> Json:
    help_uri = public_url + rule_url(rule.code)
    return {
        "id": rule.code,
        "name": _rule_name(rule.title),
        "shortDescription": {"text": rule.title},
        "fullDescription": {"text": rule.description},
        "help": {
            "text": rule.help,
            "markdown": f"{rule.description}\n\n{rule.help}\n\n[{rule.code}: {rule.title}]({help_uri})",
        },
        "helpUri": help_uri,
        "defaultConfiguration": {"level": _LEVELS[rule.severity.value]},
        "properties": {"tags": ["animation-sdl"]},
    }


def _artifact_location(path: str) -> Json:
    """A relative POSIX URI under ``%SRCROOT%``; an absolute path is taken relative to the current
    directory, and one that no relative path reaches (outside it, another drive) stays a ``file:`` URI."""
    posix = path.replace("\\", "/")
    if os.path.isabs(posix):
        try:
            relative = os.path.relpath(posix).replace("\\", "/")
        except ValueError:
            relative = ".."
        if relative == ".." or relative.startswith("../"):
            absolute = posix if posix.startswith("/") else "/" + posix
            return {"uri": "file://" + quote(absolute, safe="/:", errors="surrogatepass")}
        posix = relative
    while posix.startswith("./"):
        posix = posix[2:]
    return {"uri": quote(posix, errors="surrogatepass"), "uriBaseId": "%SRCROOT%"}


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


def _location(artifact: Json, span: Range) -> Json:
    return {"physicalLocation": {"artifactLocation": artifact, "region": _region(span)}}


def _fingerprint(uri: str, d: DiagnosticModel, seen: Counter[tuple[str, ...]]) -> str:
    identity = (d.code, uri, d.where or "", _MOVABLE.sub(r"\1", d.message))
    occurrence = seen[identity]
    seen[identity] += 1
    return hashlib.sha256("\0".join((*identity, str(occurrence))).encode(errors="surrogatepass")).hexdigest()


def _result(d: DiagnosticModel, artifact: Json, fingerprint: str) -> Json:
    text = f"{d.message} Hint: {d.hint}" if d.hint else d.message
    result: Json = {"ruleId": d.code}
    if d.code in _RULE_INDEX:
        result["ruleIndex"] = _RULE_INDEX[d.code]
    result.update(
        level=_LEVELS[d.severity],
        message={"text": text},
        locations=[_location(artifact, d.range)],
        partialFingerprints={_FINGERPRINT_KEY: fingerprint},
    )
    if d.where:
        result["locations"][0]["logicalLocations"] = [{"fullyQualifiedName": d.where}]
    if d.related:
        result["relatedLocations"] = [
            {"id": number, **_location(artifact, r.range), "message": {"text": r.message}}
            for number, r in enumerate(d.related, start=1)
        ]
    return result


def render_sarif(report: ValidationReport, context: RenderContext) -> str:
    """The report as a SARIF 2.1.0 log: the JSON document and a final newline, nothing else."""
    public_url = context.public_url.rstrip("/")
    results: list[Json] = []
    for file in report.files:
        artifact = _artifact_location(file.path)
        seen: Counter[tuple[str, ...]] = Counter()
        for d in file.diagnostics:
            results.append(_result(d, artifact, _fingerprint(artifact["uri"], d, seen)))
    driver = {
        "name": "animsdl",
        "version": __version__,
        "informationUri": f"{public_url}/docs",
        "rules": [_rule(rule, public_url) for rule in RULES.values()],
    }
    log = {
        "$schema": _SCHEMA,
        "version": "2.1.0",
        "runs": [{"tool": {"driver": driver}, "columnKind": "unicodeCodePoints", "results": results}],
    }
    return json.dumps(log, indent=2) + "\n"
