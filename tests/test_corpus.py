"""The fixture corpus: every file's diagnostics (position, code, severity) are pinned.

``tests/fixtures/valid`` holds files without errors (warnings and infos allowed),
``tests/fixtures/invalid`` at least one file per catalogue code. Each ``NAME.sdl`` has a
``NAME.expected`` with one ``line:column CODE severity`` per diagnostic, in report order, and
optionally ``NAME.options.json`` with limits to read it with.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from animsdl.sdl.batch import Source, read_batch
from animsdl.sdl.catalogue import RULES
from animsdl.sdl.reading import Limits, Result, read

from .conftest import FIXTURES

VALID = sorted((FIXTURES / "valid").glob("*.sdl"))
INVALID = sorted((FIXTURES / "invalid").glob("*.sdl"))
#: Folders of files read together (``#include`` between them); ``batch.expected`` has one
#: ``path line:column CODE severity`` per diagnostic, ``labels.json`` optionally maps the path a
#: file is sent under to its name in the folder.
BATCHES = sorted(p for folder in ("valid", "invalid") for p in (FIXTURES / folder).iterdir() if p.is_dir())


def _read(path: Path) -> Result:
    options = path.with_suffix(".options.json")
    limits = Limits(**json.loads(options.read_text())) if options.exists() else Limits()
    return read(path.read_bytes(), path.name, limits)


def _actual(result: Result) -> list[str]:
    lines = []
    for d in result.diagnostics:
        position = result.source.position(d.start)
        lines.append(f"{position.line}:{position.column} {d.code} {d.severity.value}")
    return lines


def _expected(path: Path) -> list[str]:
    return path.with_suffix(".expected").read_text().splitlines()


@pytest.mark.parametrize("path", VALID + INVALID, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_fixture_reports_exactly_its_expected_diagnostics(path: Path) -> None:
    assert _actual(_read(path)) == _expected(path)


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.stem)
def test_valid_fixture_has_no_error(path: Path) -> None:
    assert _read(path).valid


def _read_batch(folder: Path) -> list[Result]:
    labels_file = folder / "labels.json"
    if labels_file.exists():
        labels = json.loads(labels_file.read_text())
    else:
        labels = {
            p.relative_to(folder).as_posix(): p.relative_to(folder).as_posix()
            for p in sorted(folder.rglob("*.sdl"))
        }
    return read_batch([Source(label, (folder / name).read_bytes()) for label, name in labels.items()])


def _batch_lines(folder: Path) -> list[str]:
    lines = []
    for result in _read_batch(folder):
        lines.extend(f"{result.path} {line}" for line in _actual(result))
    return lines


@pytest.mark.parametrize("folder", BATCHES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_batch_fixture_reports_exactly_its_expected_diagnostics(folder: Path) -> None:
    assert _batch_lines(folder) == (folder / "batch.expected").read_text().splitlines()
    if folder.parent.name == "valid":
        assert all(r.valid for r in _read_batch(folder))


def test_every_catalogue_code_has_an_invalid_fixture() -> None:
    covered = {line.split()[1] for path in INVALID for line in _expected(path)}
    covered |= {
        line.split()[2] for folder in BATCHES for line in (folder / "batch.expected").read_text().splitlines()
    }
    assert set(RULES) - covered == set()


def test_invalid_fixtures_are_named_after_a_code_they_report() -> None:
    for path in INVALID:
        code = path.stem.split("-")[0].upper()
        if code.startswith("SDL"):
            assert code in {line.split()[1] for line in _expected(path)}, path.name


def test_fixture_diagnostics_are_sorted_by_position() -> None:
    for path in VALID + INVALID:
        starts = [d.start for d in _read(path).diagnostics if d.code != "SDL209"]
        assert starts == sorted(starts), path.name


@pytest.mark.parametrize("path", VALID + INVALID, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_fast_paths_change_nothing_but_speed(path: Path) -> None:
    from animsdl.documents import document_model, to_json

    fast = _read(path)
    options = path.with_suffix(".options.json")
    base = json.loads(options.read_text()) if options.exists() else {}
    precise = read(path.read_bytes(), path.name, Limits(**base, fast_paths=False))
    assert _actual(precise) == _actual(fast)
    assert to_json(document_model(precise)) == to_json(document_model(fast))
