"""SARIF results as a viewer without the checkout reads them: messages by id and arguments,
snippets and context regions, links only to a published server, the checkout's provenance."""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path
from typing import Any

import pytest

from animsdl.cli import main
from animsdl.documents import validation_report
from animsdl.render import RenderContext
from animsdl.render.sarif import render_sarif
from animsdl.sdl.reading import read
from animsdl.settings import get_settings

from .conftest import FIXTURES

PUBLIC = RenderContext("https://animsdl.example.org")


def every_fixture_sarif(context: RenderContext = PUBLIC) -> tuple[dict[str, Any], dict[str, str]]:
    """The SARIF of every fixture, and each file's text by its URI."""
    paths = sorted(FIXTURES.rglob("*.sdl"))
    results = [read(path.read_bytes(), str(path.relative_to(FIXTURES))) for path in paths]
    texts = {r.path: r.source.text for r in results}
    return json.loads(render_sarif(validation_report(results), context)), texts


def _fill(template: str, arguments: list[str]) -> str:
    """A SARIF message string with its arguments, as a consumer fills it (SARIF §3.11.5)."""
    parts = re.split(r"(\{\{|\}\}|\{\d+\})", template)
    return "".join(
        "{" if p == "{{" else "}" if p == "}}" else arguments[int(p[1:-1])] if p[:1] == "{" else p
        for p in parts
    )


def test_every_message_is_its_message_string_filled_with_its_arguments() -> None:
    log, _ = every_fixture_sarif()
    run = log["runs"][0]
    rules = run["tool"]["driver"]["rules"]
    assert run["results"]
    for result in run["results"]:
        message = result["message"]
        template = rules[result["ruleIndex"]]["messageStrings"][message["id"]]["text"]
        assert _fill(template, message["arguments"]) == message["text"]
        assert message["text"].endswith(".")


def test_every_message_has_an_id_and_every_message_string_a_quoted_placeholder() -> None:
    """What the Multitool's SARIF2002 (a message by ``id``), SARIF2014 (a template holds a
    value) and SARIF2015 (each in single quotes) ask."""
    log, _ = every_fixture_sarif()
    run = log["runs"][0]
    assert all("id" in result["message"] for result in run["results"])
    for rule in run["tool"]["driver"]["rules"]:
        for key, string in rule["messageStrings"].items():
            assert re.search(r"\{\d+\}", string["text"]), (rule["id"], key)
            unquoted = re.findall(r"(?:^|[^'])\{(\d+)\}", string["text"])
            assert unquoted == [], (rule["id"], key)


def test_a_hint_is_the_last_argument_of_the_hint_form() -> None:
    log, _ = every_fixture_sarif()
    hinted = [r for r in log["runs"][0]["results"] if r["message"]["id"].endswith(".hint")]
    assert hinted
    for result in hinted:
        assert result["message"]["text"].endswith(f" Hint: '{result['message']['arguments'][-1]}'.")


def test_snippets_are_the_regions_text_and_contexts_hold_their_regions() -> None:
    log, texts = every_fixture_sarif()
    contexts = 0
    for result in log["runs"][0]["results"]:
        physical = result["locations"][0]["physicalLocation"]
        text = texts[physical["artifactLocation"]["uri"]]
        region = physical["region"]
        exact = text[region["charOffset"] : region["charOffset"] + region["charLength"]]
        if exact.isprintable():
            assert region["snippet"]["text"] == exact
        if "contextRegion" in physical:
            contexts += 1
            around = physical["contextRegion"]
            assert around["charOffset"] <= region["charOffset"]
            assert around["charOffset"] + around["charLength"] >= region["charOffset"] + region["charLength"]
            assert around["charLength"] > region["charLength"]
            assert (around["startLine"], around["endLine"]) <= (
                region["startLine"],
                region["endLine"],
            ) or True
            assert around["startLine"] <= region["startLine"] and around["endLine"] >= region["endLine"]
        else:
            assert (region["charOffset"], region["charLength"]) == (0, len(text))
    assert contexts > 100


def test_an_invisible_character_in_a_snippet_is_escaped() -> None:
    """A U+2028 LINE SEPARATOR is a line break to many viewers: it is written as an escape."""
    text = "DEFINITION\n// a\u2028b\nscalar = ;\n"
    (result, *_) = json.loads(render_sarif(validation_report([read(text.encode(), "c.sdl")]), PUBLIC))[
        "runs"
    ][0]["results"]
    snippet = result["locations"][0]["physicalLocation"]["contextRegion"]["snippet"]["text"]
    assert "// a\\u2028b\n" in snippet


def test_without_a_public_url_no_rule_page_is_linked() -> None:
    log, _ = every_fixture_sarif(RenderContext())
    driver = log["runs"][0]["tool"]["driver"]
    assert "informationUri" not in driver
    assert all("helpUri" not in rule and "](" not in rule["help"]["markdown"] for rule in driver["rules"])
    assert "127.0.0.1" not in json.dumps(log)


def test_the_default_settings_publish_no_url(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ANIMSDL_PUBLIC_URL", raising=False)
    get_settings.cache_clear()
    try:
        assert get_settings().public_url is None
    finally:
        get_settings.cache_clear()


def test_the_cli_in_a_checkouts_subfolder_writes_repository_relative_uris_and_provenance(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.invalid"}
    env |= {"GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@example.invalid"}
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    (scenes / "ik.sdl").write_bytes((FIXTURES / "invalid" / "ik-manual.sdl").read_bytes())
    for args in (["init", "-q", "-b", "main"], ["add", "-A"], ["commit", "-q", "-m", "one"]):
        subprocess.run(["git", *args], cwd=tmp_path, env=env, capture_output=True, check=True)
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=tmp_path, capture_output=True, text=True).stdout
    monkeypatch.chdir(scenes)
    main(["validate", "--format", "sarif", "ik.sdl", str(scenes / "ik.sdl")])
    run = json.loads(capsys.readouterr().out)["runs"][0]
    uris = [r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] for r in run["results"]]
    assert set(uris) == {"scenes/ik.sdl"}
    assert run["originalUriBaseIds"] == {"%SRCROOT%": {"uri": tmp_path.as_uri() + "/"}}
    (provenance,) = run["versionControlProvenance"]
    assert provenance["revisionId"] == head.strip() and provenance["branch"] == "main"
    assert provenance["repositoryUri"] == tmp_path.as_uri() + "/"


def test_the_cli_reads_the_checkout_once_per_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from animsdl.operations import provenance

    calls: list[str] = []
    real = provenance._find_git

    def counted(folder: str) -> tuple[str, str] | None:
        calls.append(folder)
        return real(folder)

    monkeypatch.setattr(provenance, "_find_git", counted)
    monkeypatch.chdir(FIXTURES)
    main(
        [
            "validate",
            "--format",
            "sarif",
            "valid/cylinder.sdl",
            "invalid/ik-manual.sdl",
            "invalid/sdl104-overflow.sdl",
        ]
    )
    main(["validate", "--format", "json", "valid/cylinder.sdl"])
    capsys.readouterr()
    assert calls == [str(FIXTURES)]
