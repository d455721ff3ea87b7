"""Did-you-mean hints for names, keywords, item types and channel names.

A few words (keywords, the channels of an item type) are compared in full. The names a file
declares may be a million, and a file may misspell a million of them: a ``Vocabulary`` indexes
them once by length and compares a word with at most ``MANY`` names of the nearest lengths, and
all its words together with at most ``budget`` names. Past the budget it suggests nothing, so
hints never make a file's check cost more than a bounded amount (the count is of comparisons, so
the same file always gets the same hints).
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterable

__all__ = ["MANY", "Vocabulary", "closest", "did_you_mean", "phrase"]

#: Beyond this many candidates only those of the nearest lengths are compared, to stay fast.
MANY = 2_000
#: Comparisons one vocabulary makes over all its queries (a few dozen ordinary misspellings).
BUDGET = 100_000


class Vocabulary:
    """Candidate words indexed once, for many queries against the same words."""

    __slots__ = ("_budget", "_by_length", "_key", "_keyed")

    def __init__(
        self,
        candidates: Iterable[str],
        *,
        key: Callable[[str], str] = str.lower,
        budget: int | None = BUDGET,
    ) -> None:
        self._key = key
        self._budget = budget
        self._keyed: dict[str, str] = {}
        for candidate in candidates:
            keyed = key(candidate)
            # The candidate itself when the key leaves it as it is: no copy of every name is kept.
            self._keyed.setdefault(candidate if keyed == candidate else keyed, candidate)
        self._by_length: dict[int, list[str]] | None = None

    def closest(self, word: str, *, cutoff: float = 0.6) -> str | None:
        """The candidate most similar to ``word`` (compared through the key), or None."""
        target = self._key(word)
        exact = self._keyed.get(target)
        if exact is not None:
            return exact if exact != word else None
        pool = self._pool(target)
        if self._budget is not None:
            if len(pool) > self._budget:
                return None
            self._budget -= len(pool)
        matches = difflib.get_close_matches(target, pool, n=1, cutoff=cutoff)
        if not matches or self._keyed[matches[0]] == word:
            return None
        return self._keyed[matches[0]]

    def did_you_mean(self, word: str) -> str | None:
        return phrase(self.closest(word))

    def _pool(self, target: str) -> list[str]:
        """Every key when there are few; else at most ``MANY`` of the lengths nearest the word's."""
        if len(self._keyed) <= MANY:
            return list(self._keyed)
        if self._by_length is None:
            self._by_length = {}
            for keyed in self._keyed:
                self._by_length.setdefault(len(keyed), []).append(keyed)
        length = len(target)
        pool: list[str] = []
        for near in _nearest(length, max(2, length // 3)):
            pool.extend(self._by_length.get(near, ())[: MANY - len(pool)])
            if len(pool) >= MANY:
                break
        return pool


def _nearest(length: int, spread: int) -> Iterable[int]:
    """``length``, then the lengths one longer and one shorter, and so on up to ``spread``."""
    yield length
    for distance in range(1, spread + 1):
        yield length - distance
        yield length + distance


def closest(
    word: str,
    candidates: Iterable[str],
    *,
    key: Callable[[str], str] = str.lower,
    cutoff: float = 0.6,
) -> str | None:
    """The candidate most similar to ``word`` (compared through ``key``), or None."""
    return Vocabulary(candidates, key=key, budget=None).closest(word, cutoff=cutoff)


def did_you_mean(
    word: str, candidates: Iterable[str], *, key: Callable[[str], str] = str.lower
) -> str | None:
    """``"did you mean 'X'?"`` for the closest candidate, or None when nothing is close."""
    return phrase(closest(word, candidates, key=key))


def phrase(found: str | None) -> str | None:
    return None if found is None else f"did you mean '{found}'?"
