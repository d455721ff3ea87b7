"""``animsdl validate --jobs N``: the files read by a pool of processes, the output unchanged."""

from __future__ import annotations

from pathlib import Path

import pytest

from animsdl.cli import main
from animsdl.operations import Reading, Source, validate, validate_in_jobs
from animsdl.operations.jobs import _parts
from animsdl.operations.reading import plan_files
from animsdl.sdl.reading import DEFAULT_LIMITS, Limits

from .conftest import FIXTURES

_LIBRARY = "DEFINITION\nscalar speed = 2;\n"
_USES = "DEFINITION\nscalar here = {0} * 2;\n"


def _folder(root: Path) -> list[Path]:
    """A hundred and twenty files in a folder, most alone, some in groups that include one
    another across the folder's order: a chain, a cycle, a missing target, a file beside the
    folder, invalid files; and a subfolder."""
    scenes = root / "scenes"
    (scenes / "deep").mkdir(parents=True)
    (root / "lib").mkdir()
    (root / "lib" / "walk.sdl").write_text(_LIBRARY)
    cylinder = (FIXTURES / "valid" / "cylinder.sdl").read_text()
    broken = (FIXTURES / "invalid" / "ik-manual.sdl").read_text()
    for i in range(100):
        (scenes / f"f{i:03}.sdl").write_text(broken if i % 17 == 0 else cylinder)
    # A chain whose links lie far apart in the folder's order: a000 -> m050 -> z099 -> deep/end.
    (scenes / "a000.sdl").write_text('#include "m050.sdl"\n' + _USES.format("middle"))
    (scenes / "m050.sdl").write_text('#include "z099.sdl"\nDEFINITION\nscalar middle = last + 1;\n')
    (scenes / "z099.sdl").write_text('#include "deep/end.sdl"\nDEFINITION\nscalar last = speed;\n')
    (scenes / "deep" / "end.sdl").write_text('#include "../../lib/walk.sdl"\nDEFINITION\nscalar end = 1;\n')
    # A cycle, and a file both of them include.
    (scenes / "b010.sdl").write_text(
        '#include "y080.sdl"\n#include "shared.sdl"\nDEFINITION\nscalar b = 1;\n'
    )
    (scenes / "y080.sdl").write_text(
        '#include "b010.sdl"\n#include "shared.sdl"\nDEFINITION\nscalar y = 1;\n'
    )
    (scenes / "shared.sdl").write_text(_LIBRARY)
    (scenes / "missing.sdl").write_text('#include "nowhere.sdl"\n' + _USES.format("speed"))
    (scenes / "outside.sdl").write_text('#include "../lib/walk.sdl"\n' + _USES.format("speed"))
    return [scenes]


def _run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str]:
    status = main(list(args))
    out, err = capsys.readouterr()
    assert not err
    return status, out


@pytest.mark.parametrize("format", ["text", "json", "sarif", "junit", "github"])
def test_the_output_of_any_jobs_is_that_of_one_byte_for_byte(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, format: str
) -> None:
    (folder,) = _folder(tmp_path)
    alone = _run(capsys, "validate", "--format", format, "--jobs", "1", str(folder))
    for jobs in ("2", "3"):
        assert _run(capsys, "validate", "--format", format, "--jobs", jobs, str(folder)) == alone
    assert alone[0] == 1  # the invalid files are reported


def test_includes_resolve_in_a_pool_as_with_one_job(tmp_path: Path) -> None:
    (folder,) = _folder(tmp_path)
    paths = sorted(str(p) for p in folder.rglob("*.sdl"))
    sources = [Source(p, Path(p).read_bytes()) for p in paths]
    reading = Reading(on_disk=True)
    plan = plan_files(sources, reading)
    assert len(_parts(plan, 2)) > 2  # several processes, several parts each
    pooled = validate_in_jobs(sources, reading, 2)
    assert pooled == validate(sources, reading)
    by_name = {Path(f.path).name: f for f in pooled.files}
    assert by_name["a000.sdl"].valid and by_name["outside.sdl"].valid
    cycle = {d.code for name in ("b010.sdl", "y080.sdl") for d in by_name[name].diagnostics}
    assert "SDL107" in cycle
    assert {d.code for d in by_name["missing.sdl"].diagnostics} >= {"SDL106"}


def test_the_reports_listing_limit_is_applied_in_the_files_order_whatever_the_jobs(tmp_path: Path) -> None:
    """A report lists ``max_report_diagnostics`` over all its files, the first files' first: the
    same diagnostics whether one process read the files or several, in whatever order."""
    (folder,) = _folder(tmp_path)
    paths = sorted(str(p) for p in folder.rglob("*.sdl"))
    sources = [Source(p, Path(p).read_bytes()) for p in paths]
    reading = Reading(Limits(max_report_diagnostics=20), on_disk=True)
    pooled = validate_in_jobs(sources, reading, 2)
    assert pooled == validate_in_jobs(sources, reading, 1) == validate(sources, reading)
    listed = [sum(d.code != "SDL209" for d in f.diagnostics) for f in pooled.files]
    assert sum(listed) == 20
    everything = validate(sources, Reading(on_disk=True))
    # Every file's errors and warnings are still counted (a closing SDL209 is one more info).
    counted = [(f.summary.errors, f.summary.warnings, f.valid) for f in pooled.files]
    assert counted == [(f.summary.errors, f.summary.warnings, f.valid) for f in everything.files]
    cut = next(n for n, f in enumerate(pooled.files) if f.diagnostics and f.diagnostics[-1].code == "SDL209")
    assert [f.diagnostics for f in pooled.files[:cut]] == [f.diagnostics for f in everything.files[:cut]]
    assert "per report" in pooled.files[cut].diagnostics[-1].message


def test_jobs_must_be_a_positive_number(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stopped:
        main(["validate", "--jobs", "0", str(FIXTURES / "valid" / "cylinder.sdl")])
    assert stopped.value.code == 2
    assert "--jobs" in capsys.readouterr().err


def test_a_parts_files_past_the_reports_limit_are_read_listing_nothing(
    tmp_path: Path, listing: dict[str, int]
) -> None:
    """Within a part, once its first files list the report's limit the rest are read listing
    nothing (whatever the parts before, the report lists nothing of them): the same report."""
    paths = []
    for n in range(4):
        path = tmp_path / f"f{n}.sdl"
        path.write_text("DEFINITION\n" + "@\n" * 30)
        paths.append(str(path))
    sources = [Source(p, Path(p).read_bytes()) for p in paths]
    reading = Reading(Limits(max_report_diagnostics=40), on_disk=True)
    pooled = validate_in_jobs(sources, reading, 1)
    full = DEFAULT_LIMITS.max_diagnostics
    assert listing == {"f0.sdl": full, "f1.sdl": full, "f2.sdl": 0, "f3.sdl": 0}
    assert pooled == validate(sources, reading)
    assert [sum(d.code != "SDL209" for d in f.diagnostics) for f in pooled.files] == [31, 9, 0, 0]
