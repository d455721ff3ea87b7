"""A document model stays in proportion to its file: node ids are dotted paths, so a tower of
empty blocks 900 deep (1,800 bytes) has 810,000 characters of ids, each written as a node's id,
its children's parent and in its parent's children. Such a model is refused with a problem
(``/v1/parse``) or a usage error (``animsdl parse``); files of ordinary depth are untouched."""

from __future__ import annotations

import random
from pathlib import Path

import httpx
import pytest

from animsdl import operations
from animsdl.cli import main
from animsdl.operations import ModelTooLarge, Reading, Source
from animsdl.sdl.reading import read
from bench.sdlgen import generate

from .conftest import FIXTURES

_TOWER = "{" * 900 + "}" * 900 + "\n"
#: Towers of empty blocks 900 deep, 100 KB: 50 million characters of ids.
_TOWERS = ("HIERARCHY\n" + _TOWER * 55).encode()


def _random_blocks(rng: random.Random) -> str:
    text, depth = [], 0
    for _ in range(rng.randrange(1, 400)):
        if depth and rng.random() < 0.45:
            text.append("}")
            depth -= 1
        else:
            text.append("{")
            depth += 1
    return "HIERARCHY\n" + "".join(text) + "}" * depth


def test_the_bound_of_the_id_characters_is_exact_for_one_digit_indices_and_never_above() -> None:
    rng = random.Random(7)
    for _ in range(200):
        hierarchy = read(_random_blocks(rng)).document.hierarchy
        ids = [hierarchy.node_id(row) for row in range(hierarchy.node_count)]
        exact = sum(map(len, ids))
        bound = hierarchy.id_characters_at_least()
        assert bound <= exact
        assert (bound == exact) == all(
            part.isdigit() and len(part) == 1 for i in ids for part in i.split(".")
        )


def test_a_model_out_of_proportion_to_its_file_is_refused() -> None:
    with pytest.raises(ModelTooLarge) as refused:
        operations.parse(Source("towers.sdl", _TOWERS), Reading())
    assert refused.value.characters == 55 * 900 * 900
    assert refused.value.limit == max(1 << 20, 64 * len(_TOWERS))
    assert "'towers.sdl'" in str(refused.value) and "validating the file reports it" in str(refused.value)
    # Validating it is what the refusal points to: it is a valid file.
    assert operations.validate([Source("towers.sdl", _TOWERS)], Reading()).valid


def test_files_of_ordinary_depth_have_their_model() -> None:
    """The cylinder, and a generated file with a 300-level chain (as the page's big file)."""
    cylinder = (FIXTURES / "valid" / "cylinder.sdl").read_bytes()
    assert operations.parse(Source("cylinder.sdl", cylinder), Reading()).valid
    chained = generate(1_000_000, depth=300).encode()
    hierarchy = read(chained).document.hierarchy
    assert hierarchy.id_characters_at_least() < len(chained)
    assert len(operations.parse(Source("chained.sdl", chained), Reading()).hierarchy) == hierarchy.node_count


def test_a_thousand_levels_one_block_each_have_their_model() -> None:
    """The deepest nesting the reader allows, one block a level: a million characters of ids
    for 2 KB, within the floor."""
    data = ("HIERARCHY\n" + "{" * 1000 + "}" * 1000 + "\n").encode()
    model = operations.parse(Source("deep.sdl", data), Reading())
    assert len(model.hierarchy) == 1000


@pytest.mark.anyio
async def test_the_api_answers_a_problem(api: httpx.AsyncClient) -> None:
    answer = await api.post(
        "/v1/parse?filename=towers.sdl", content=_TOWERS, headers={"content-type": "text/plain"}
    )
    assert answer.status_code == 422
    assert answer.headers["content-type"].startswith("application/problem+json")
    problem = answer.json()
    assert problem["max_id_characters"] == 64 * len(_TOWERS) and "node ids" in problem["detail"]


def test_the_command_line_says_why(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "towers.sdl"
    path.write_bytes(_TOWERS)
    assert main(["parse", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and "node ids" in err and err.startswith("animsdl: ")
    assert "Traceback" not in err and len(err.splitlines()) == 1
