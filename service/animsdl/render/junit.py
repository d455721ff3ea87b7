"""JUnit XML, the test-report format GitLab merge requests and Jenkins show.

Contract: one ``<testsuite name="animsdl">`` inside ``<testsuites>``; each checked file is one
``<testcase>`` (named by its path), and each *error* is one ``<failure>`` of it, typed by the code,
so a file passes exactly when it is valid. Warnings and infos do not fail a test case: they are
listed in its ``<system-out>``. ``tests`` counts files and ``failures`` counts failure elements, on
both the suites and the suite. ElementTree does the XML escaping; characters XML 1.0 cannot hold
at all (control characters, lone surrogates) are written as the escapes every output uses
(``\\x00``, ``\\udc80``: every character that is not printable), so the document always parses.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

from ..documents import DiagnosticModel, FileReport, ValidationReport
from ..sdl.escapes import escape_text
from .text import diagnostic_line

if TYPE_CHECKING:
    from . import RenderContext

__all__ = ["render_junit"]

_DECLARATION = '<?xml version="1.0" encoding="UTF-8"?>\n'


def _xml_text(text: str) -> str:
    """One line as text XML 1.0 can hold: every character it refuses is not printable."""
    return escape_text(text)


def _position(path: str, d: DiagnosticModel) -> str:
    return f"{path}:{d.range.start.line}:{d.range.start.column}"


def _testcase(file: FileReport) -> tuple[ET.Element, int]:
    """The file's test case and its number of failures."""
    path = _xml_text(file.path)
    case = ET.Element("testcase", classname="animsdl", name=path, file=path)
    notes: list[str] = []
    for d in file.diagnostics:
        if d.severity == "error":
            message = _xml_text(f"{_position(file.path, d)}: {d.message}")
            failure = ET.SubElement(case, "failure", type=d.code, message=message)
            failure.text = _xml_text(diagnostic_line(file.path, d))
        else:
            notes.append(_xml_text(diagnostic_line(file.path, d)))
    if notes:
        ET.SubElement(case, "system-out").text = "\n".join(notes)
    return case, len(case.findall("failure"))


def render_junit(report: ValidationReport, context: RenderContext) -> str:
    """The report as a JUnit XML document: the declaration, the root element, a final newline."""
    cases = [_testcase(file) for file in report.files]
    failures = sum(count for _, count in cases)
    counts = {"name": "animsdl", "tests": str(len(cases)), "failures": str(failures), "errors": "0"}
    root = ET.Element("testsuites", counts)
    suite = ET.SubElement(root, "testsuite", {**counts, "skipped": "0", "time": "0"})
    suite.extend(case for case, _ in cases)
    ET.indent(root)
    return _DECLARATION + ET.tostring(root, encoding="unicode") + "\n"
