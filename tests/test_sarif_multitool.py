"""The SARIF of every fixture and of the corpus, checked by Microsoft's SARIF Multitool.

The Multitool (npm ``@microsoft/sarif-multitool``, a self-contained .NET program: nothing but
npm is needed, and it runs without ICU in .NET's invariant mode) is installed by the session
fixture into a cache folder. Where it cannot be installed the test is skipped with the reason,
unless ``ANIMSDL_REQUIRE_TOOLS`` (or ``ANIMSDL_REQUIRE_BROWSER``, both set by ``.ci/run``) says
it must run: then it fails.

The files are checked where the recipe of docs/ci.md runs: a git work tree whose ``origin`` is a
URL, with ``ANIMSDL_PUBLIC_URL`` set. Both hosts are reserved names (RFC 2606), which the
Multitool's reachability check (SARIF2006) leaves alone, so the test needs no network. Nothing is
tolerated but what is named where it is allowed (see docs/ci.md): the context of a region that is
the whole file (``_whole_file_without_context``), which cannot be written; and without a public
URL the links to pages no server holds (``test_without_a_public_url_the_multitool_misses_only_the_links``).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit

import pytest

from animsdl.cli import main
from animsdl.settings import get_settings

from .conftest import FIXTURES

pytestmark = pytest.mark.slow

VERSION = "5.7.0"
CACHE = Path(os.environ.get("ANIMSDL_TOOLS_CACHE") or Path.home() / ".cache" / "animsdl-tests")
FOLDER = CACHE / f"sarif-multitool-{VERSION}"
BINARY = FOLDER / "node_modules" / "@microsoft" / "sarif-multitool-linux" / "Sarif.Multitool"
CORPUS = Path("/work/shared/corpus")
PUBLIC_URL = "https://animsdl.example.org"
ORIGIN = "https://git.example.org/studio/shots.git"


def _unavailable(reason: str) -> None:
    if os.environ.get("ANIMSDL_REQUIRE_TOOLS") or os.environ.get("ANIMSDL_REQUIRE_BROWSER"):
        pytest.fail(f"the SARIF Multitool is required here: {reason}")
    pytest.skip(f"the SARIF Multitool cannot be installed: {reason}")


@pytest.fixture(scope="session")
def multitool() -> Path:
    """The Multitool's program, installed once into the cache (atomically: a session running at
    the same time finds either nothing or the whole installation)."""
    if not (sys.platform.startswith("linux") and os.uname().machine in ("x86_64", "amd64")):
        _unavailable(
            f"the npm package ships a linux-x64 program, this is {sys.platform} {os.uname().machine}"
        )
    if not BINARY.exists():
        npm = shutil.which("npm")
        if npm is None:
            _unavailable("npm is not installed")
        staging = CACHE / f".sarif-multitool-{VERSION}-{os.getpid()}"
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir(parents=True)
        package = f"@microsoft/sarif-multitool@{VERSION}"
        command = [str(npm), "install", "--prefix", str(staging), "--no-save", "--no-audit", "--no-fund"]
        done = subprocess.run(
            [*command, "--ignore-scripts", package], capture_output=True, text=True, timeout=900, check=False
        )
        if done.returncode != 0:
            shutil.rmtree(staging, ignore_errors=True)
            _unavailable(f"npm install {package} failed: {done.stderr.strip()[-500:]}")
        try:
            staging.rename(FOLDER)
        except OSError:
            shutil.rmtree(staging, ignore_errors=True)
    BINARY.chmod(BINARY.stat().st_mode | 0o100)
    return BINARY


def _git(where: Path, *args: str) -> None:
    identity = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.invalid"}
    identity |= {"GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@example.invalid"}
    subprocess.run(["git", *args], cwd=where, env={**os.environ, **identity}, capture_output=True, check=True)


@pytest.fixture
def public_url(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    monkeypatch.setenv("ANIMSDL_PUBLIC_URL", PUBLIC_URL)
    get_settings.cache_clear()
    yield
    get_settings.cache_clear()


def _inputs() -> list[Path]:
    """Every fixture file and every corpus file."""
    found = sorted(FIXTURES.rglob("*.sdl"))
    return found + sorted(CORPUS.glob("*.sdl")) if CORPUS.is_dir() else found


def _checkout(tmp_path: Path) -> Path:
    """The inputs in a git work tree with one commit and an origin (as a CI job sees them)."""
    tree = tmp_path / "shots"
    for path in _inputs():
        relative = path.relative_to(FIXTURES if path.is_relative_to(FIXTURES) else CORPUS.parent)
        (tree / relative).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(path, tree / relative)
    _git(tree, "init", "-q", "-b", "main")
    _git(tree, "remote", "add", "origin", ORIGIN)
    _git(tree, "add", "-A")
    _git(tree, "commit", "-q", "-m", "scenes")
    return tree


def _multitool_findings(binary: Path, logs: list[Path], where: Path) -> list[dict[str, Any]]:
    """Everything the Multitool reports on ``logs``, with every Ghas and Sarif rule at every level."""
    output = where / "multitool.sarif"
    command = [str(binary), "validate", "--rule-kind", "Ghas;Sarif", "--level", "Error;Warning;Note"]
    done = subprocess.run(
        [*command, "--output", str(output), *map(str, logs)],
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
        env={**os.environ, "DOTNET_SYSTEM_GLOBALIZATION_INVARIANT": "1"},
    )
    assert output.exists(), f"the Multitool wrote no log ({done.returncode}): {done.stdout}{done.stderr}"
    run = json.loads(output.read_text(encoding="utf-8-sig"))["runs"][0]
    assert not [
        n for n in run["invocations"][0].get("toolExecutionNotifications", []) if n.get("level") == "error"
    ]
    results: list[dict[str, Any]] = run.get("results", [])
    return results


def _allowed(finding: dict[str, Any]) -> bool:
    return _whole_file_without_context(finding)


def _whole_file_without_context(finding: dict[str, Any]) -> bool:
    """SARIF2011 (no ``contextRegion``) on a location whose region is the whole file: its
    context would be the region itself, which SARIF1008 forbids, so none is written."""
    pointer = (finding["message"].get("arguments") or [""])[0]
    if finding["ruleId"] != "SARIF2011":
        return False
    log = json.loads(
        Path(
            urlsplit(finding["locations"][0]["physicalLocation"]["artifactLocation"]["uri"]).path
        ).read_text()
    )
    result = log["runs"][0]["results"][int(re.fullmatch(r"runs\[0\]\.results\[(\d+)\].*", pointer)[1])]
    physical = result["locations"][0]["physicalLocation"]
    source = Path(unquote(physical["artifactLocation"]["uri"])).read_bytes().decode("utf-8", "replace")
    region = physical["region"]
    return "contextRegion" not in physical and (region["charOffset"], region["charLength"]) == (
        0,
        len(source),
    )


def test_the_multitool_finds_nothing_in_the_sarif_of_every_fixture_and_the_corpus(
    multitool: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    public_url: None,
) -> None:
    tree = _checkout(tmp_path)
    monkeypatch.chdir(tree)
    logs: list[Path] = []
    for number, path in enumerate(sorted(tree.rglob("*.sdl"))):
        main(["validate", "--format", "sarif", "--fail-on", "never", str(path.relative_to(tree))])
        logs.append(tmp_path / f"{number:03}-{path.stem}.sarif")
        logs[-1].write_text(capsys.readouterr().out)
    assert len(logs) >= 70
    log = json.loads(logs[0].read_text())
    assert log["runs"][0]["versionControlProvenance"][0]["repositoryUri"] == ORIGIN
    findings = _multitool_findings(multitool, logs, tmp_path)
    unexpected = [
        f"{f['ruleId']} {f.get('level', 'warning')}: {f['message'].get('arguments')}"
        for f in findings
        if not _allowed(f)
    ]
    assert unexpected == []


def test_without_a_public_url_the_multitool_misses_only_the_links(
    multitool: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """No ``ANIMSDL_PUBLIC_URL``: no rule page is linked (no link to a server that is not there),
    and the Multitool asks for what it would have held, which cannot be given honestly: SARIF2005
    wants the driver's ``informationUri`` (unless its policy is changed) and SARIF2012 notes every
    rule whose ``helpUri`` is null, whatever else it has (the rules' ``help`` text does not
    count). The tool has no public home of its own to name instead: the only pages there are are
    the server's. Nothing else, and the wording notes (SARIF2014, SARIF2015) are gone here too."""
    monkeypatch.delenv("ANIMSDL_PUBLIC_URL", raising=False)
    get_settings.cache_clear()
    tree = _checkout(tmp_path)
    monkeypatch.chdir(tree)
    main(["validate", "--format", "sarif", "--fail-on", "never", "invalid/ik-manual.sdl"])
    log = tmp_path / "ik-manual.sarif"
    log.write_text(capsys.readouterr().out)
    findings = _multitool_findings(multitool, [log], tmp_path)
    kinds = {(f["ruleId"], f["message"]["id"]) for f in findings if not _allowed(f)}
    assert kinds == {("SARIF2005", "Warning_ProvideToolnformationUri"), ("SARIF2012", "Note_ProvideHelpUri")}
