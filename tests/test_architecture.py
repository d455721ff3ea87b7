"""The architecture is enforced, not only written: the layer contracts catch what they promise to,
nothing imports in a cycle, and the package installs under its own name only."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from collections.abc import Iterator
from pathlib import Path

import grimp
import pytest

import animsdl

ROOT = Path(__file__).resolve().parent.parent
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")
CONTRACTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]


def _lint_imports_with(tmp_path: Path, module: str, line: str) -> subprocess.CompletedProcess[str]:
    """Run the project's import contracts on a copy of the package with ``line`` added to ``module``."""
    source = tmp_path / "src"
    shutil.copytree(
        ROOT / "service" / "animsdl",
        source / "animsdl",
        ignore=shutil.ignore_patterns("static", "__pycache__"),
    )
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    target = source / "animsdl" / Path(*module.split(".")[1:]).with_suffix(".py")
    target.write_text(target.read_text() + f"\n{line}  # noqa\n")
    environment = {**os.environ, "PYTHONPATH": str(source)}
    return subprocess.run(
        [str(LINT_IMPORTS), "--no-cache"],
        cwd=tmp_path,
        env=environment,
        capture_output=True,
        text=True,
        check=False,
    )


@pytest.mark.parametrize(
    ("module", "line", "broken"),
    [
        ("animsdl.sdl.model", "import fastapi", "The core imports no web or serialisation library"),
        ("animsdl.sdl.evaluate.paths", "import json", "The core imports no web or serialisation library"),
        (
            "animsdl.sdl.checks.scene",
            "from pydantic import BaseModel",
            "The core imports no web or serialisation library",
        ),
        (
            "animsdl.api.routes.check",
            "from ...sdl.reading import read",
            "Front doors reach the core only through the operations layer",
        ),
        (
            "animsdl.cli",
            "from .sdl.batch import read_batch",
            "Front doors reach the core only through the operations layer",
        ),
        (
            "animsdl.web.pages",
            "from ..sdl.catalogue import RULES",
            "Front doors reach the core only through the operations layer",
        ),
        (
            "animsdl.documents.build",
            "from ..operations import validate",
            "Front doors -> operations -> renderers -> documents -> core",
        ),
        ("animsdl.sdl.model", "from .reading import read", "The core: exporting over baking and comparing"),
        ("animsdl.sdl.syntax.lexer", "from .parser import parse", "Syntax: the parser over declarations"),
        (
            "animsdl.sdl.evaluate.nurbs",
            "from ..checks.actions import check_actions",
            "The core: exporting over baking and comparing",
        ),
        ("animsdl.sdl.reading", "from .baking import bake", "The core: exporting over baking and comparing"),
        ("animsdl.sdl.baking.fit", "from .bake import bake", "Baking: the document over the curve fitting"),
    ],
)
def test_make_lint_fails_on_an_import_across_the_layers(
    tmp_path: Path, module: str, line: str, broken: str
) -> None:
    (name,) = [c["name"] for c in CONTRACTS if c["name"].startswith(broken)]
    outcome = _lint_imports_with(tmp_path, module, line)
    report = " ".join(outcome.stdout.split())  # contract names wrap at the terminal's width
    assert outcome.returncode != 0, outcome.stdout
    assert f"{name} BROKEN" in report, outcome.stdout
    assert module in report


def test_the_contracts_hold_on_the_tree_as_it_is(tmp_path: Path) -> None:
    outcome = subprocess.run(
        [str(LINT_IMPORTS), "--no-cache"], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert outcome.returncode == 0, outcome.stdout


def _cycles(graph: grimp.ImportGraph) -> Iterator[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    for root in sorted(graph.modules):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.find_modules_directly_imported_by(root))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            module, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.find_modules_directly_imported_by(child)))))
                elif child in on_stack:
                    low[module] = min(low[module], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[module])
            if low[module] == index[module]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == module:
                        break
                if len(component) > 1:
                    yield sorted(component)


def test_no_module_imports_in_a_cycle() -> None:
    graph = grimp.build_graph("animsdl", exclude_type_checking_imports=True, cache_dir=None)
    assert list(_cycles(graph)) == []


def test_the_package_facade_names_what_it_exports() -> None:
    assert set(animsdl.__all__) <= set(dir(animsdl))
    assert animsdl.__version__ != "0+unknown"
    result = animsdl.read(b"DEFINITION\nscalar s = 1;\n", "s.sdl")
    assert result.valid and isinstance(animsdl.RULES["SDL201"], animsdl.Rule)


def test_python_dash_m_runs_the_command() -> None:
    outcome = subprocess.run(
        [sys.executable, "-m", "animsdl", "rules"], capture_output=True, text=True, check=False
    )
    assert outcome.returncode == 0 and outcome.stdout.startswith("SDL001")


@pytest.mark.slow
def test_the_wheel_holds_animsdl_and_nothing_named_service(tmp_path: Path) -> None:
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--quiet",
            "--no-deps",
            "--no-build-isolation",
            "--wheel-dir",
            str(tmp_path),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    (wheel,) = tmp_path.glob("animsdl-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    tops = {name.split("/", 1)[0] for name in names}
    assert tops == {"animsdl", f"animsdl-{animsdl.__version__}.dist-info"}, tops
    for packaged in (
        "animsdl/py.typed",
        "animsdl/api/logging.json",
        "animsdl/web/static/index.html",
        "animsdl/web/static/js/api.js",
    ):
        assert packaged in names
