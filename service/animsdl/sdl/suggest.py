"""Did-you-mean hints for names, keywords, item types and channel names."""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterable

__all__ = ["closest", "did_you_mean"]

#: Beyond this many candidates only those of a similar length are compared, to stay fast.
_MANY = 2_000


def closest(
    word: str,
    candidates: Iterable[str],
    *,
    key: Callable[[str], str] = str.lower,
    cutoff: float = 0.6,
) -> str | None:
    """The candidate most similar to ``word`` (compared through ``key``), or None."""
    target = key(word)
    pool = list(candidates)
    if len(pool) > _MANY:
        spread = max(2, len(target) // 3)
        pool = [c for c in pool if abs(len(c) - len(target)) <= spread]
    keyed: dict[str, str] = {}
    for candidate in pool:
        keyed.setdefault(key(candidate), candidate)
    if target in keyed and keyed[target] != word:
        return keyed[target]
    matches = difflib.get_close_matches(target, list(keyed), n=1, cutoff=cutoff)
    if not matches or keyed[matches[0]] == word:
        return None
    return keyed[matches[0]]


def did_you_mean(
    word: str, candidates: Iterable[str], *, key: Callable[[str], str] = str.lower
) -> str | None:
    """``"did you mean 'X'?"`` for the closest candidate, or None when nothing is close."""
    found = closest(word, candidates, key=key)
    return None if found is None else f"did you mean '{found}'?"
