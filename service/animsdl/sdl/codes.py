"""The codes of the errors a declaration or channel carries (what makes it unusable), as sets
shared between them: a file has a handful of distinct sets however many declarations it has.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable

__all__ = ["NO_ERRORS", "with_errors"]

#: The errors of a sound declaration or channel: none (one shared empty set).
NO_ERRORS: frozenset[str] = frozenset()


@functools.lru_cache(maxsize=4096)
def _union(errors: frozenset[str], codes: frozenset[str]) -> frozenset[str]:
    return errors | codes


def with_errors(errors: frozenset[str], codes: Iterable[str]) -> frozenset[str]:
    """``errors`` with ``codes`` added, as a shared set: files with a million broken declarations
    have a handful of distinct sets of codes, and an empty set costs more than its declaration."""
    codes = frozenset(codes)
    return errors if codes <= errors else _union(errors, codes)
