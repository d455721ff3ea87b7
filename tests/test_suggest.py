"""Did-you-mean hints (``sdl.suggest``): close names found, and a bounded cost however many."""

from __future__ import annotations

import difflib
from collections.abc import Iterator, Sequence

import pytest

from animsdl.sdl.reading import Limits, read
from animsdl.sdl.suggest import Vocabulary, closest, did_you_mean


def test_close_words_are_suggested_and_the_word_itself_is_not() -> None:
    assert did_you_mean("TAN_SMOTH", ["TAN_SMOOTH", "TAN_LINEAR"]) == "did you mean 'TAN_SMOOTH'?"
    assert closest("tan_smooth", ["TAN_SMOOTH"]) == "TAN_SMOOTH"
    assert closest("TAN_SMOOTH", ["TAN_SMOOTH"]) is None
    assert closest("zzz", ["TAN_SMOOTH"]) is None


def test_a_large_vocabulary_compares_the_nearest_lengths() -> None:
    names = [f"n{i:05d}" for i in range(5000)] + ["speed_of_the_wheel"]
    assert Vocabulary(names).closest("speed_of_the_wheal") == "speed_of_the_wheel"
    assert Vocabulary(names).closest("N00042") == "n00042"


@pytest.fixture
def compared(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[int]]:
    """How many candidates difflib is given, summed over every did-you-mean made."""
    counts: list[int] = []
    original = difflib.get_close_matches

    def counting(word: str, possibilities: Sequence[str], n: int = 3, cutoff: float = 0.6) -> list[str]:
        counts.append(len(possibilities))
        return original(word, possibilities, n=n, cutoff=cutoff)

    monkeypatch.setattr(difflib, "get_close_matches", counting)
    yield counts


def test_a_million_misspellings_cost_a_bounded_number_of_comparisons(compared: list[int]) -> None:
    """Each of 3,000 undefined names once compared itself with every scalar: 9 million
    comparisons for 100 KB (16 minutes for 2 MB). The hints are now bounded per file."""
    text = "DEFINITION\n" + "".join(f"scalar a{i} = b{i};\n" for i in range(3000))
    result = read(text, limits=Limits(max_diagnostics=3000))
    assert sum(d.code == "SDL302" for d in result.diagnostics) == 3000
    assert sum(compared) <= 100_000
    assert any(d.hint for d in result.diagnostics if d.code == "SDL302")


def test_an_undefined_action_in_every_channel_costs_a_bounded_number_of_comparisons(
    compared: list[int],
) -> None:
    blocks = "".join(f'{{ type "Dag Node" (); channel "X Translate" ( b{i} ); }}\n' for i in range(3000))
    actions = "".join(f"scalar a{i} = {i};\n" for i in range(3000))
    result = read(f"DEFINITION\n{actions}HIERARCHY\n{blocks}", limits=Limits(max_diagnostics=6000))
    assert sum(d.code == "SDL302" for d in result.diagnostics) == 3000
    assert sum(compared) <= 100_000
