"""The machine report formats: SARIF 2.1.0, JUnit XML and GitHub workflow commands."""

from __future__ import annotations

import json
import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
from jsonschema.validators import validator_for

from animsdl.cli import main
from animsdl.documents import (
    DiagnosticModel,
    FileReport,
    Position,
    Range,
    Summary,
    ValidationReport,
    validation_report,
)
from animsdl.render import MEDIA_TYPES, REPORT_FORMATS, RenderContext
from animsdl.render.github import render_github
from animsdl.render.junit import render_junit
from animsdl.render.sarif import render_sarif
from animsdl.sdl.catalogue import RULES
from animsdl.sdl.reading import read

from .conftest import FIXTURES

SCHEMA = json.loads((Path(__file__).parent / "schemas" / "sarif-schema-2.1.0.json").read_text())
CONTEXT = RenderContext("https://sdl.example.org")
IK_MANUAL = "fixtures/invalid/ik-manual.sdl"
LEVELS = {"error": "error", "warning": "warning", "info": "note"}


def fixture(name: str, *, prefix: bytes = b"") -> tuple[bytes, str]:
    """A fixture's bytes (with ``prefix`` prepended) and its path relative to tests/."""
    path = FIXTURES / name
    return prefix + path.read_bytes(), str(path.relative_to(FIXTURES.parent))


def report_of(*names: str, prefix: bytes = b"") -> ValidationReport:
    return validation_report([read(*fixture(name, prefix=prefix)) for name in names])


def every_fixture() -> ValidationReport:
    """Every fixture file, valid and invalid, read on its own into one report."""
    paths = sorted(FIXTURES.rglob("*.sdl"))
    return validation_report(
        [read(path.read_bytes(), str(path.relative_to(FIXTURES.parent))) for path in paths]
    )


def sarif(report: ValidationReport) -> dict[str, Any]:
    log: dict[str, Any] = json.loads(render_sarif(report, CONTEXT))
    return log


def schema_errors(log: dict[str, Any]) -> list[str]:
    validator_class = validator_for(SCHEMA)
    validator = validator_class(SCHEMA, format_checker=validator_class.FORMAT_CHECKER)
    return [f"{list(error.absolute_path)}: {error.message}" for error in validator.iter_errors(log)]


def junit(report: ValidationReport) -> ET.Element:
    return ET.fromstring(render_junit(report, CONTEXT))


def at(line: int, column: int, offset: int) -> Position:
    return Position(line=line, column=column, offset=offset)


def diagnostic(message: str, *, line: int = 1, hint: str | None = None) -> DiagnosticModel:
    return DiagnosticModel(
        code="SDL201",
        severity="error",
        message=message,
        hint=hint,
        url="/rules/SDL201",
        range=Range(start=at(line, 2, 10), end=at(line, 4, 12)),
    )


def hand_built(path: str, *diagnostics: DiagnosticModel) -> ValidationReport:
    """A report of one file with these errors, built without reading anything."""
    file = FileReport(
        path=path,
        valid=False,
        diagnostics=list(diagnostics),
        summary=Summary(errors=len(diagnostics), warnings=0, infos=0),
    )
    return ValidationReport(valid=False, files=[file])


# -- the registry ----------------------------------------------------------------------------


def test_the_three_formats_are_registered_with_their_media_types() -> None:
    assert REPORT_FORMATS["sarif"] is render_sarif
    assert REPORT_FORMATS["junit"] is render_junit
    assert REPORT_FORMATS["github"] is render_github
    assert (MEDIA_TYPES["sarif"], MEDIA_TYPES["junit"], MEDIA_TYPES["github"]) == (
        "application/sarif+json",
        "application/xml",
        "text/plain; charset=utf-8",
    )
    assert {"text", "json"} <= set(REPORT_FORMATS) == set(MEDIA_TYPES)


# -- SARIF -----------------------------------------------------------------------------------


def test_sarif_of_a_clean_file_is_valid_with_an_empty_results_list() -> None:
    log = sarif(report_of("valid/cylinder.sdl"))
    assert schema_errors(log) == []
    assert log["$schema"] == "https://schemastore.azurewebsites.net/schemas/json/sarif-2.1.0.json"
    assert log["version"] == "2.1.0"
    (run,) = log["runs"]
    assert run["results"] == []


def test_sarif_of_a_broken_file_is_valid() -> None:
    log = sarif(report_of("invalid/ik-manual.sdl"))
    assert schema_errors(log) == []
    assert [r["ruleId"] for r in log["runs"][0]["results"]] == ["SDL201", "SDL201"]


def test_sarif_of_every_fixture_together_is_valid() -> None:
    report = every_fixture()
    log = sarif(report)
    assert schema_errors(log) == []
    run = log["runs"][0]
    diagnostics = [d for file in report.files for d in file.diagnostics]
    assert [r["level"] for r in run["results"]] == [LEVELS[d.severity] for d in diagnostics]
    rules = run["tool"]["driver"]["rules"]
    assert all(rules[r["ruleIndex"]]["id"] == r["ruleId"] for r in run["results"])


def test_sarif_lists_one_rule_per_catalogue_code_with_help_under_the_public_url() -> None:
    driver = sarif(report_of("valid/cylinder.sdl"))["runs"][0]["tool"]["driver"]
    assert driver["name"] == "animsdl" and driver["version"]
    assert driver["informationUri"] == "https://sdl.example.org/docs"
    assert [rule["id"] for rule in driver["rules"]] == list(RULES)
    for rule, entry in zip(RULES.values(), driver["rules"], strict=True):
        assert entry["helpUri"] == f"https://sdl.example.org/rules/{rule.code}"
        assert entry["shortDescription"]["text"] == rule.title
        assert entry["fullDescription"]["text"] == rule.description
        assert entry["help"]["text"] == rule.help and rule.help in entry["help"]["markdown"]
        assert entry["defaultConfiguration"]["level"] == LEVELS[rule.severity.value]
        assert entry["properties"]["tags"] == ["animation-sdl"]


def test_sarif_rule_names_are_the_catalogues_pascal_case_names() -> None:
    rules = sarif(report_of("valid/cylinder.sdl"))["runs"][0]["tool"]["driver"]["rules"]
    assert {rule["id"]: rule["name"] for rule in rules} == {code: r.name for code, r in RULES.items()}


def test_sarif_public_url_with_a_trailing_slash_gives_no_double_slash() -> None:
    log = json.loads(render_sarif(report_of("valid/cylinder.sdl"), RenderContext("https://sdl.example.org/")))
    assert log["runs"][0]["tool"]["driver"]["rules"][0]["helpUri"] == "https://sdl.example.org/rules/SDL001"


@pytest.mark.parametrize(
    ("path", "uri"),
    [
        ("./models/ik.sdl", "models/ik.sdl"),
        ("models\\ik.sdl", "models/ik.sdl"),
        ("models/walk cycle.sdl", "models/walk%20cycle.sdl"),
        ("-", "-"),
    ],
)
def test_sarif_uris_are_relative_posix_under_srcroot(path: str, uri: str) -> None:
    location = sarif(hand_built(path, diagnostic("x")))["runs"][0]["results"][0]["locations"][0]
    assert location["physicalLocation"]["artifactLocation"] == {"uri": uri, "uriBaseId": "%SRCROOT%"}


def test_sarif_absolute_paths_are_made_relative_to_the_source_root(tmp_path: Path) -> None:
    context = RenderContext("https://sdl.example.org", source_root=str(tmp_path))
    for path, uri in [
        (tmp_path / "scenes" / "ik.sdl", "scenes/ik.sdl"),
        (tmp_path.parent / "o.sdl", "../o.sdl"),
    ]:
        log = json.loads(render_sarif(hand_built(str(path), diagnostic("x")), context))
        artifact = log["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["artifactLocation"]
        assert artifact == {"uri": uri, "uriBaseId": "%SRCROOT%"}
        assert log["runs"][0]["originalUriBaseIds"] == {"%SRCROOT%": {"uri": tmp_path.as_uri() + "/"}}
        assert schema_errors(log) == []


def test_sarif_absolute_labels_without_a_root_lose_their_leading_slash() -> None:
    """Over HTTP a path is a label (SDL108 says so): it is written relative, never as file:."""
    log = sarif(hand_built("/etc/scenes/ik.sdl", diagnostic("x")))
    artifact = log["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["artifactLocation"]
    assert artifact == {"uri": "etc/scenes/ik.sdl", "uriBaseId": "%SRCROOT%"}
    assert "originalUriBaseIds" not in log["runs"][0]


def test_sarif_regions_count_code_points_from_one() -> None:
    run = sarif(every_fixture())["runs"][0]
    assert run["columnKind"] == "unicodeCodePoints"
    for result in run["results"]:
        region = result["locations"][0]["physicalLocation"]["region"]
        assert min(region["startLine"], region["startColumn"], region["endLine"], region["endColumn"]) >= 1
        assert (region["endLine"], region["endColumn"]) >= (region["startLine"], region["startColumn"])
        assert region["charOffset"] >= 0 and region["charLength"] >= 0


def test_sarif_region_of_the_first_ik_manual_error() -> None:
    (first, _) = sarif(report_of("invalid/ik-manual.sdl"))["runs"][0]["results"]
    location = first["locations"][0]
    assert location["physicalLocation"]["region"] == {
        "startLine": 27,
        "startColumn": 61,
        "endLine": 27,
        "endColumn": 62,
        "charOffset": 1061,
        "charLength": 1,
        "snippet": {"text": ":"},
    }
    assert location["physicalLocation"]["artifactLocation"]["uri"] == IK_MANUAL
    assert location["logicalLocations"] == [{"fullyQualifiedName": "ik.1"}]
    message = "expected ';' after the type statement, found ':'. Hint: replace ':' with ';'."
    assert first["message"]["text"] == message
    assert first["ruleIndex"] == list(RULES).index("SDL201")


def test_sarif_zero_width_range_ends_where_it_starts() -> None:
    (result,) = sarif(report_of("invalid/sdl001-binary.sdl"))["runs"][0]["results"]
    region = result["locations"][0]["physicalLocation"]["region"]
    end = (region["endLine"], region["endColumn"], region["charLength"])
    assert end == (region["startLine"], region["startColumn"], 0)


@pytest.mark.parametrize(
    ("name", "level"),
    [
        ("invalid/ik-manual.sdl", "error"),
        ("invalid/sdl405-unknown-item-type.sdl", "warning"),
        ("invalid/sdl340-skipped.sdl", "note"),
        # SDL304 defaults to an error; this file reports it as a warning.
        ("invalid/sdl304-missing-extrapolation.sdl", "warning"),
    ],
)
def test_sarif_level_follows_the_diagnostics_own_severity(name: str, level: str) -> None:
    results = sarif(report_of(name))["runs"][0]["results"]
    assert results and {r["level"] for r in results} == {level}


def test_sarif_related_locations_carry_ids_and_messages() -> None:
    (result,) = sarif(report_of("invalid/sdl301-duplicate-name.sdl"))["runs"][0]["results"]
    (related,) = result["relatedLocations"]
    assert related["id"] == 1 and related["message"] == {"text": "first declared here"}
    assert related["physicalLocation"]["region"]["startLine"] == 2


@pytest.mark.parametrize(
    "name",
    [
        "invalid/ik-manual.sdl",
        "invalid/sdl206-repeated-section.sdl",  # the message names a line: "first at line 1"
        "invalid/sdl001-binary.sdl",  # the message names a byte offset
    ],
)
def test_sarif_fingerprints_survive_lines_inserted_above(name: str) -> None:
    before = sarif(report_of(name))["runs"][0]["results"]
    after = sarif(report_of(name, prefix=b"\n\n"))["runs"][0]["results"]
    assert [r["partialFingerprints"] for r in before] == [r["partialFingerprints"] for r in after]

    def start_lines(results: list[dict[str, Any]]) -> list[int]:
        return [r["locations"][0]["physicalLocation"]["region"]["startLine"] for r in results]

    assert [line + 2 for line in start_lines(before)] == start_lines(after)


def test_sarif_identical_problems_get_distinct_fingerprints() -> None:
    report = hand_built("a.sdl", diagnostic("same", line=3), diagnostic("same", line=9))
    results = sarif(report)["runs"][0]["results"]
    keys = [r["partialFingerprints"]["animsdl/v1"] for r in results]
    assert len(set(keys)) == 2 and all(len(key) == 64 for key in keys)


# -- JUnit -----------------------------------------------------------------------------------


def counts(element: ET.Element | None) -> tuple[str | None, ...]:
    assert element is not None
    return tuple(element.get(name) for name in ("name", "tests", "failures", "errors"))


def test_junit_of_a_clean_file_is_one_passing_test_case() -> None:
    root = junit(report_of("valid/cylinder.sdl"))
    (suite,) = root.findall("testsuite")
    assert root.tag == "testsuites" and counts(root) == counts(suite) == ("animsdl", "1", "0", "0")
    assert (suite.get("skipped"), suite.get("time")) == ("0", "0")
    (case,) = suite.findall("testcase")
    path = "fixtures/valid/cylinder.sdl"
    assert case.attrib == {"classname": "animsdl", "name": path, "file": path}
    assert list(case) == []


def test_junit_of_a_broken_file_has_one_failure_per_error() -> None:
    root = junit(report_of("invalid/ik-manual.sdl"))
    assert counts(root) == counts(root.find("testsuite")) == ("animsdl", "1", "2", "0")
    failures = root.findall("testsuite/testcase/failure")
    assert [f.get("type") for f in failures] == ["SDL201", "SDL201"]
    message = "expected ';' after the type statement, found ':'"
    assert failures[0].get("message") == f"{IK_MANUAL}:27:61: {message}"
    assert failures[0].text == f"{IK_MANUAL}:27:61: error: {message} (replace ':' with ';') [SDL201]"


def test_junit_of_several_files_counts_files_and_errors_and_lists_the_rest() -> None:
    root = junit(
        report_of(
            "invalid/ik-manual.sdl",
            "valid/cylinder.sdl",
            "invalid/sdl405-unknown-item-type.sdl",
            "invalid/sdl340-skipped.sdl",
        )
    )
    assert counts(root) == counts(root.find("testsuite")) == ("animsdl", "4", "2", "0")
    assert len(root.findall("testsuite")) == 1
    cases = root.findall("testsuite/testcase")
    assert [len(case.findall("failure")) for case in cases] == [2, 0, 0, 0]
    warning, info = (case.findtext("system-out") or "" for case in cases[2:])
    assert ": warning: " in warning and "[SDL405]" in warning
    assert ": info: " in info and "[SDL340]" in info


def test_junit_is_the_whole_document_and_escapes_what_xml_cannot_hold() -> None:
    message = 'a <b> & "c"\x01 \ud800 end'
    text = render_junit(hand_built("odd<&>.sdl", diagnostic(message)), CONTEXT)
    assert text.startswith('<?xml version="1.0" encoding="UTF-8"?>\n<testsuites ')
    root = ET.fromstring(text)
    (case,) = root.findall("testsuite/testcase")
    assert case.get("name") == "odd<&>.sdl"
    assert case.findtext("failure") == 'odd<&>.sdl:1:2: error: a <b> & "c"\\x01 \\ud800 end [SDL201]'
    assert text.encode("utf-8")


# -- GitHub workflow commands ----------------------------------------------------------------


def test_github_lines_for_ik_manual() -> None:
    assert render_github(report_of("invalid/ik-manual.sdl"), CONTEXT).splitlines() == [
        f"::error file={IK_MANUAL},line=27,col=61,endLine=27,endColumn=62,title=SDL201::"
        "expected ';' after the type statement, found ':' (replace ':' with ';')",
        f"::error file={IK_MANUAL},line=29,col=28,endLine=29,endColumn=29,title=SDL201::"
        "expected ')' after the action 'ik_', found ';'",
    ]


def test_github_commands_follow_the_severity_and_end_with_a_newline() -> None:
    report = report_of("invalid/sdl405-unknown-item-type.sdl", "invalid/sdl340-skipped.sdl")
    text = render_github(report, CONTEXT)
    assert text.endswith("\n")
    assert [line.split(" ", 1)[0] for line in text.splitlines()] == ["::warning", "::notice"]


def test_github_of_a_clean_report_is_empty() -> None:
    assert render_github(report_of("valid/cylinder.sdl"), CONTEXT) == ""


def test_github_escapes_data_and_properties_like_the_toolkit() -> None:
    report = hand_built("dir,a:b%c\r\n.sdl", diagnostic("100% sure: a,b\r\nnext", hint="x:y"))
    assert render_github(report, CONTEXT) == (
        "::error file=dir%2Ca%3Ab%25c%0D%0A.sdl,line=1,col=2,endLine=1,endColumn=4,title=SDL201::"
        "100%25 sure: a,b%0D%0Anext (x:y)\n"
    )


@pytest.mark.parametrize("output", ["text", "github", "junit"])
def test_line_outputs_write_control_characters_of_paths_as_escapes(output: str) -> None:
    """A NUL or a NEXT LINE in a file name would end a line, or hide text, in these outputs."""
    report = validation_report([read(b"DEFINITION\nscalar s = ;\n", "odd\x00name\u0085\x1b[2J.sdl")])
    text = REPORT_FORMATS[output](report, CONTEXT)
    assert "odd\\x00name\\u0085\\x1b[2J.sdl" in text
    assert not {"\x00", "\x1b", "\u0085"} & set(text)
    if output == "text":
        assert text.splitlines()[1].startswith("odd\\x00name\\u0085\\x1b[2J.sdl:2:12: error: ")


# -- the command line ------------------------------------------------------------------------


def cli(capsys: pytest.CaptureFixture[str], output: str) -> tuple[int, str, str]:
    status = main(["validate", "--format", output, str(FIXTURES / "invalid" / "ik-manual.sdl")])
    out, err = capsys.readouterr()
    return status, out, err


def test_cli_sarif_is_the_log_alone(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(FIXTURES.parent.parent)
    status, out, err = cli(capsys, "sarif")
    log = json.loads(out)
    assert status == 1 and err == "" and schema_errors(log) == []
    results = log["runs"][0]["results"]
    uris = {r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] for r in results}
    assert uris == {"tests/fixtures/invalid/ik-manual.sdl"} and not os.path.isabs(next(iter(uris)))


def test_cli_junit_is_the_document_alone(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = cli(capsys, "junit")
    assert status == 1 and err == ""
    assert counts(ET.fromstring(out)) == ("animsdl", "1", "2", "0")


def test_cli_github_is_the_commands_alone(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = cli(capsys, "github")
    lines = out.splitlines()
    assert status == 1 and err == "" and len(lines) == 2
    assert all(line.startswith("::error file=") and ",line=" in line for line in lines)
