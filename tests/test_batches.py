"""Batches lose nothing: two files of one request with one path are refused (every door), and a
file named twice on the command line is read once."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import httpx
import pytest

from animsdl import operations
from animsdl.app import create_app
from animsdl.cli import main
from animsdl.operations import DuplicatePath, Reading, Source
from animsdl.operations.paths import label_key
from animsdl.settings import Settings

from .signed import CYLINDER, IK_MANUAL

CLEAN = CYLINDER.encode()
BROKEN = IK_MANUAL.encode()


@pytest.mark.parametrize(
    ("given", "key"),
    [
        ("a.sdl", "a.sdl"),
        ("./a.sdl", "a.sdl"),
        ("././a.sdl", "a.sdl"),
        ("shot//lib///a.sdl", "shot/lib/a.sdl"),
        ("shot\\lib\\a.sdl", "shot/lib/a.sdl"),
        ("shot/./lib/../a.sdl", "shot/a.sdl"),
        ("shot/a.sdl/", "shot/a.sdl"),
        ("//abs/a.sdl", "/abs/a.sdl"),
        ("\\\\abs\\a.sdl", "/abs/a.sdl"),
        ("../up.sdl", "../up.sdl"),
        ("A.sdl", "A.sdl"),
    ],
)
def test_the_path_a_label_stands_for(given: str, key: str) -> None:
    assert label_key(given) == key


def test_validate_refuses_two_sources_with_one_path() -> None:
    sources = [Source("a.sdl", BROKEN), Source("b.sdl", CLEAN), Source("./a.sdl", CLEAN)]
    with pytest.raises(DuplicatePath) as raised:
        operations.validate(sources, Reading())
    assert raised.value.path == "a.sdl" and raised.value.given == ("a.sdl", "./a.sdl")
    assert "'a.sdl'" in str(raised.value) and "'./a.sdl'" in str(raised.value)


def test_distinct_paths_are_each_reported_once() -> None:
    sources = [Source("a.sdl", BROKEN), Source("shot/a.sdl", CLEAN)]
    report = operations.validate(sources, Reading())
    assert [(f.path, f.valid) for f in report.files] == [("a.sdl", False), ("shot/a.sdl", True)]


@pytest.mark.anyio
@pytest.mark.parametrize("second", ["a.sdl", "./a.sdl", ".\\a.sdl"])
async def test_multipart_files_with_one_path_are_a_400_naming_it(second: str) -> None:
    app = create_app(Settings())
    async with httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://t") as api:
        files = [("file", ("a.sdl", BROKEN)), ("file", (second, CLEAN))]
        response = await api.post("/v1/validate?fail_on=error", files=files)
        assert response.status_code == 400, response.text
        assert response.headers["content-type"] == "application/problem+json"
        problem = response.json()
        assert (problem["type"], problem["path"]) == ("/problems/malformed-request", "a.sdl")
        assert repr(second) in problem["detail"]
        distinct = [("file", ("a.sdl", BROKEN)), ("file", ("b/a.sdl", CLEAN))]
        report = (await api.post("/v1/validate", files=distinct)).json()
        assert [f["path"] for f in report["files"]] == ["a.sdl", "b/a.sdl"]


@pytest.mark.anyio
@pytest.mark.parametrize("named", ["file1.sdl", "./file1.sdl"])
async def test_a_part_without_a_filename_is_never_named_like_a_named_part(named: str) -> None:
    app = create_app(Settings())
    async with httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://t") as api:
        # httpx sends form fields (no filename) before files: the unnamed part comes first.
        response = await api.post(
            "/v1/validate", data={"file": BROKEN.decode()}, files=[("file", (named, CLEAN))]
        )
        assert response.status_code == 200, response.text
        files = [(f["path"], f["valid"]) for f in response.json()["files"]]
        assert files == [("file2.sdl", False), (named, True)]


def _run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    status = main(list(args))
    out, err = capsys.readouterr()
    return status, out, err


def test_a_file_named_twice_on_the_command_line_is_read_once(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "a.sdl").write_bytes(BROKEN)
    (tmp_path / "shot").mkdir()
    (tmp_path / "shot" / "b.sdl").write_bytes(CLEAN)
    os.symlink(tmp_path / "a.sdl", tmp_path / "link.sdl")
    os.link(tmp_path / "a.sdl", tmp_path / "hard.sdl")
    monkeypatch.chdir(tmp_path)
    names = [
        "a.sdl",
        "./a.sdl",
        "shot/b.sdl",
        "shot/../a.sdl",
        "link.sdl",
        "hard.sdl",
        "shot//b.sdl",
        str(tmp_path / "a.sdl"),
    ]
    status, out, _ = _run(capsys, "validate", "--format", "json", *names)
    report = json.loads(out)
    assert [(f["path"], f["valid"]) for f in report["files"]] == [("a.sdl", False), ("shot/b.sdl", True)]
    assert status == 1


def test_standard_input_named_like_a_different_file_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "a.sdl").write_bytes(BROKEN)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(CLEAN)))
    status, out, err = _run(capsys, "validate", "a.sdl", "-", "--stdin-name", "./a.sdl")
    assert status == 2 and out == ""
    assert "two files of the request have the path" in err and "'./a.sdl'" in err
