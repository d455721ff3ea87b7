"""The ``animsdl`` command: formats, exit statuses, standard input (service contract §2)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from animsdl.cli import main

from .conftest import FIXTURES

CYLINDER = str(FIXTURES / "valid" / "cylinder.sdl")
IK_MANUAL = str(FIXTURES / "invalid" / "ik-manual.sdl")
WARNING_ONLY = str(FIXTURES / "invalid" / "sdl405-unknown-item-type.sdl")


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    status = main(list(args))
    out, err = capsys.readouterr()
    return status, out, err


def test_validate_text_is_one_gcc_style_line_per_diagnostic(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "validate", IK_MANUAL, CYLINDER)
    lines = out.splitlines()
    assert status == 1
    assert (
        lines[0]
        == f"{IK_MANUAL}:27:61: error: expected ';' after the type statement, found ':' (replace ':' with ';') [SDL201]"
    )
    assert lines[1].startswith(f"{IK_MANUAL}:29:28: error: ")
    assert lines[-1] == "2 files checked, 1 invalid: 2 errors, 0 warnings, 0 infos"


def test_validate_json_is_the_report_alone(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "validate", "--format", "json", IK_MANUAL)
    report = json.loads(out)
    assert status == 1 and report["valid"] is False
    (file,) = report["files"]
    assert file["summary"] == {"errors": 2, "warnings": 0, "infos": 0}
    first = file["diagnostics"][0]
    assert first["range"]["start"] == {"line": 27, "column": 61, "offset": 1061}
    assert (first["code"], first["where"], first["url"]) == ("SDL201", "ik.1", "/rules/SDL201")


@pytest.mark.parametrize(
    ("path", "fail_on", "status"),
    [
        (CYLINDER, "error", 0),
        (CYLINDER, "warning", 0),
        (IK_MANUAL, "never", 0),
        (IK_MANUAL, "error", 1),
        (WARNING_ONLY, "error", 0),
        (WARNING_ONLY, "warning", 1),
        (WARNING_ONLY, "never", 0),
    ],
)
def test_exit_status_follows_fail_on(
    capsys: pytest.CaptureFixture[str], path: str, fail_on: str, status: int
) -> None:
    for output in ("text", "json"):
        assert run(capsys, "validate", "--format", output, "--fail-on", fail_on, path)[0] == status


def test_unreadable_file_is_status_2_and_the_rest_is_still_reported(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    status, out, err = run(capsys, "validate", "--format", "json", str(tmp_path / "missing.sdl"), CYLINDER)
    assert status == 2
    assert "cannot read" in err and "missing.sdl" in err
    assert [f["path"] for f in json.loads(out)["files"]] == [CYLINDER]


def test_a_windows_1252_file_is_checked_in_full_with_one_warning(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "validate", str(FIXTURES / "invalid" / "sdl003-windows-1252.sdl"))
    assert status == 0 and "sdl003-windows-1252.sdl:2:8: warning: the file is not UTF-8" in out


def test_usage_error_is_status_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["validate", "--format", "yaml", CYLINDER])
    assert exit_info.value.code == 2


def test_standard_input_with_a_name(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import io

    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(Path(IK_MANUAL).read_bytes())))
    status, out, _ = run(capsys, "validate", "--stdin-name", "piped.sdl", "-")
    assert status == 1 and out.startswith("piped.sdl:27:61: error:")


def test_parse_prints_the_document_model(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "parse", "--pretty", CYLINDER)
    model = json.loads(out)
    assert status == 0 and out.startswith("{\n  ")
    cv = model["hierarchy"][4]
    assert (cv["id"], cv["parent"], cv["depth"], cv["children"]) == ("0.2.0", "0.2", 2, [])
    assert {a["kind"] for a in model["actions"]} == {"parameter_curve", "motion_curve"}


def test_parse_of_a_broken_file_is_status_1(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "parse", IK_MANUAL)
    assert status == 1 and json.loads(out)["valid"] is False


def test_max_depth_option(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "deep.sdl"
    path.write_text("HIERARCHY\n" + "{" * 12 + "}" * 12)
    assert run(capsys, "validate", str(path))[0] == 0
    status, out, _ = run(capsys, "validate", "--max-depth", "10", str(path))
    assert status == 1 and "[SDL208]" in out


def test_rules_lists_the_catalogue(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "rules")
    assert status == 0 and out.splitlines()[0].startswith("SDL001  error")
    status, out, _ = run(capsys, "rules", "--format", "json")
    rules = json.loads(out)["rules"]
    by_code = {r["code"]: r for r in rules}
    assert by_code["SDL304"]["severities"] == ["error", "warning"]
    assert by_code["SDL201"]["url"] == "/rules/SDL201"


def test_the_installed_command_runs() -> None:
    command = Path(sys.executable).with_name("animsdl")
    completed = subprocess.run(
        [str(command), "validate", CYLINDER], capture_output=True, text=True, check=False
    )
    assert completed.returncode == 0
    assert completed.stdout == "1 file checked, 0 invalid: 0 errors, 0 warnings, 0 infos\n"


def test_eval_samples_as_json(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(
        capsys, "eval", CYLINDER, "--times", "1,15.5,40", "--channel", "X Scale", "--actions"
    )
    samples = json.loads(out)
    assert status == 0
    assert samples["times"] == [1.0, 15.5, 40.0]
    assert samples["channels"] == [
        {
            "node": "0",
            "name": "cylinder",
            "item_type": "Dag Node",
            "channel": "X Scale",
            "values": [1.0, 2.5, 4.0],
            "errors": [],
        }
    ]
    assert len(samples["actions"]) == 7


def test_eval_samples_as_csv_over_a_range(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(
        capsys,
        "eval",
        CYLINDER,
        "--start",
        "1",
        "--end",
        "2",
        "--count",
        "3",
        "--node",
        "0.0",
        "--format",
        "csv",
    )
    assert status == 0
    assert out.splitlines()[0] == "time,0.0/Z Rotate"
    assert [line.split(",")[0] for line in out.splitlines()[1:]] == ["1.0", "1.5", "2.0"]


@pytest.mark.parametrize(
    "options",
    [
        ["--times", "-72,-70.5", "--channel", "X Scale"],
        ["--channel", "X Scale", "--times", "-72,-70.5"],
        ["--times=-72,-70.5", "--channel", "X Scale"],
        ["--start", "-72", "--end", "-7.05e1", "--step", "1.5", "--channel", "X Scale"],
        ["--start", "-.72e2", "--end", "-70.5", "--count", "2", "--channel", "X Scale"],
    ],
)
def test_eval_takes_negative_times_after_a_space(
    capsys: pytest.CaptureFixture[str], options: list[str]
) -> None:
    """A value starting with a minus sign is a value, not an option: ``--times -72,-70.5``."""
    status, out, _ = run(capsys, "eval", CYLINDER, *options)
    assert status == 0
    assert json.loads(out)["times"] == [-72.0, -70.5]


def test_a_file_after_a_double_dash_may_look_like_a_negative_number(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("-1.sdl").write_bytes(Path(CYLINDER).read_bytes())
    status, out, _ = run(capsys, "eval", "--times", "-1", "--channel", "X Scale", "--", "-1.sdl")
    assert status == 0 and json.loads(out)["path"] == "-1.sdl"


def test_eval_of_a_broken_file_still_samples_and_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "eval", IK_MANUAL, "--times", "1")
    samples = json.loads(out)
    assert status == 1
    assert [c["values"] for c in samples["channels"]] == [[0.0], [0.5], [2.0]]


@pytest.mark.parametrize(
    "options",
    [
        ["--step", "0"],
        ["--start", "5", "--end", "1"],
        ["--node", "4.4"],
        ["--times", "1,x"],
        ["--step", "1", "--count", "2"],
    ],
)
def test_eval_refuses_absurd_requests_with_status_2(
    capsys: pytest.CaptureFixture[str], options: list[str]
) -> None:
    try:
        status, _, err = run(capsys, "eval", CYLINDER, *options)
    except SystemExit as exit_info:
        status, err = int(exit_info.code or 0), capsys.readouterr().err
    assert status == 2 and err.startswith(("animsdl:", "usage:"))


def _tree(root: Path) -> None:
    (root / "lib").mkdir()
    (root / "shots").mkdir()
    (root / "lib" / "walk.sdl").write_text(
        "DEFINITION\nparameter_curve walk ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( pv(1, 0, TAN_FLAT, (1, 0), TAN_FLAT, (1, 0)) ) );\n"
    )
    scene = '#include "../lib/walk.sdl"\nDEFINITION\nHIERARCHY\n{ type "Dag Node" (); channel "X Translate" ( walk ); }\n'
    (root / "shots" / "a.sdl").write_text(scene)
    (root / "shots" / "B.SDL").write_text(scene.replace("walk.sdl", "missing.sdl"))
    (root / "notes.txt").write_text("not SDL")


def test_validate_takes_folders_and_resolves_includes_on_disk(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _tree(tmp_path)
    monkeypatch.chdir(tmp_path)
    status, out, _ = run(capsys, "validate", "--format", "json", ".")
    files = {f["path"]: [d["code"] for d in f["diagnostics"]] for f in json.loads(out)["files"]}
    assert list(files) == ["./lib/walk.sdl", "./shots/B.SDL", "./shots/a.sdl"]
    assert files["./shots/a.sdl"] == []
    assert files["./shots/B.SDL"] == ["SDL106", "SDL302"]
    assert status == 1


def test_validate_takes_glob_patterns(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _tree(tmp_path)
    monkeypatch.chdir(tmp_path)
    status, out, _ = run(capsys, "validate", "--format", "json", "shots/*.sdl")
    (file,) = json.loads(out)["files"]
    # The included file is read from disk without being reported itself.
    assert (file["path"], file["valid"], status) == ("shots/a.sdl", True, 0)
    with pytest.raises(SystemExit) as exit_info:
        main(["validate", "nothing/**/*.sdl"])
    assert exit_info.value.code == 2 and "no file matches" in capsys.readouterr().err


def test_eval_resolves_includes_beside_the_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    _tree(tmp_path)
    status, out, _ = run(capsys, "eval", str(tmp_path / "shots" / "a.sdl"), "--times", "1,5")
    assert status == 0 and json.loads(out)["channels"][0]["values"] == [0.0, 0.0]


def test_pre_commit_hook_definition_runs_the_command() -> None:
    import yaml  # type: ignore[import-untyped]

    hooks = yaml.safe_load((Path(__file__).resolve().parent.parent / ".pre-commit-hooks.yaml").read_text())
    (hook,) = [h for h in hooks if h["id"] == "animsdl"]
    assert hook["language"] == "python"
    assert hook["entry"].split()[:2] == ["animsdl", "validate"]
    command = Path(sys.executable).with_name("animsdl")
    completed = subprocess.run(
        [str(command), *hook["entry"].split()[1:], CYLINDER, IK_MANUAL],
        capture_output=True,
        text=True,
        check=False,
    )
    assert completed.returncode == 1 and f"{IK_MANUAL}:27:61" in completed.stdout


def test_eval_actions_of_a_library_samples_every_curve_over_their_vertices(
    capsys: pytest.CaptureFixture[str],
) -> None:
    library = str(FIXTURES / "valid" / "library-of-actions.sdl")
    status, out, _ = run(capsys, "eval", library, "--actions")
    samples = json.loads(out)
    assert status == 0 and samples["channels"] == []
    assert samples["times"] == [float(t) for t in range(0, 11)]
    assert [a["name"] for a in samples["actions"]] == ["a", "b"]
    assert samples["actions"][1]["values"][5:] == [2.0] * 6


# -- fmt ------------------------------------------------------------------------------------

_UNFORMATTED = 'DEFINITION\nscalar  a=1; // one\nHIERARCHY\n{type "Dag Node"(n);channel "X Translate"(a);}\n'
_FORMATTED = 'DEFINITION\nscalar a = 1; // one\nHIERARCHY\n{\n    type "Dag Node" (n);\n    channel "X Translate" (a);\n}\n'


def test_fmt_rewrites_files_in_place_and_then_has_nothing_to_do(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "a.sdl"
    path.write_text(_UNFORMATTED)
    status, out, err = run(capsys, "fmt", str(path))
    assert (status, out, path.read_text()) == (0, "", _FORMATTED)
    assert "reformatted" in err
    assert run(capsys, "fmt", "--check", str(path)) == (0, "", "")


def test_fmt_check_names_the_files_that_would_change_and_changes_nothing(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (tmp_path / "a.sdl").write_text(_UNFORMATTED)
    (tmp_path / "b.sdl").write_text(_FORMATTED)
    status, out, _ = run(capsys, "fmt", "--check", str(tmp_path))
    assert (status, out) == (1, f"{tmp_path / 'a.sdl'}\n")
    assert (tmp_path / "a.sdl").read_text() == _UNFORMATTED


def test_fmt_diff_prints_a_unified_diff(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "a.sdl"
    path.write_text(_UNFORMATTED)
    status, out, _ = run(capsys, "fmt", "--diff", str(path))
    assert status == 0 and path.read_text() == _UNFORMATTED
    assert out.startswith(f"--- {path}\n+++ {path}\n@@ ")
    assert "-scalar  a=1; // one\n+scalar a = 1; // one\n" in out


def test_fmt_leaves_a_file_with_errors_alone_and_prints_its_diagnostics(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "broken.sdl"
    path.write_bytes(Path(IK_MANUAL).read_bytes())
    status, out, err = run(capsys, "fmt", str(path))
    assert (status, out) == (1, "")
    assert f"{path}:27:61: error:" in err
    assert path.read_bytes() == Path(IK_MANUAL).read_bytes()


def test_fmt_reads_standard_input_and_writes_standard_output() -> None:
    completed = subprocess.run(
        [sys.executable, "-m", "animsdl", "fmt", "-"],
        input=_UNFORMATTED.encode(),
        capture_output=True,
        check=False,
    )
    assert (completed.returncode, completed.stdout.decode()) == (0, _FORMATTED)


def test_fmt_resolves_includes_beside_the_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    (tmp_path / "lib.sdl").write_text("DEFINITION\nscalar s = 1;\n")
    (tmp_path / "a.sdl").write_text('#include "lib.sdl"\nDEFINITION scalar  t = 2 * s;\n')
    assert run(capsys, "fmt", "--check", str(tmp_path / "a.sdl"))[0] == 1


def test_pre_commit_fmt_hook_checks_the_layout() -> None:
    import yaml

    hooks = yaml.safe_load((Path(__file__).resolve().parent.parent / ".pre-commit-hooks.yaml").read_text())
    (hook,) = [h for h in hooks if h["id"] == "animsdl-fmt"]
    assert hook["entry"] == "animsdl fmt --check" and hook["language"] == "python"


@pytest.mark.parametrize(
    ("threshold", "setting", "warmed"),
    [(1, "compiled", True), (10**9, "compiled", False), (1, "numpy", False)],
)
def test_the_command_line_warms_the_compiled_loops_up_only_for_large_inputs(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    threshold: int,
    setting: str,
    warmed: bool,
) -> None:
    """numba's start costs about 0.6 s: paid only when the inputs are large enough to repay it,
    and never with ``ANIMSDL_KERNELS=numpy``; the report is the same either way. ``validate``
    warms up only the loop reading uses (the curves' would cost 0.4 s more for nothing), ``eval``
    the curves' too."""
    from animsdl import cli, operations
    from animsdl.settings import get_settings

    calls: list[bool] = []

    def warm_up(*, evaluation: bool = True) -> bool:
        calls.append(evaluation)
        return True

    monkeypatch.setattr(cli, "_WARM_UP_BYTES", threshold)
    monkeypatch.setattr(operations, "warm_up", warm_up)
    monkeypatch.setenv("ANIMSDL_KERNELS", setting)
    get_settings.cache_clear()
    try:
        code, out, _ = run(capsys, "validate", "--jobs", "1", str(FIXTURES / "valid" / "cylinder.sdl"))
        evaluated = run(capsys, "eval", str(FIXTURES / "valid" / "cylinder.sdl"), "--count", "3")[0]
    finally:
        get_settings.cache_clear()
    assert code == 0 and evaluated == 0 and calls == ([False, True] if warmed else [])
    assert out == run(capsys, "validate", "--jobs", "1", str(FIXTURES / "valid" / "cylinder.sdl"))[1]
