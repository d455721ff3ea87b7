"""The paths of the files of one request: distinct labels, or files on disk read once.

A batch is keyed by path (reports, ``#include`` targets), so two files of one request with the
same path would have the last silently replace the others and be reported once per copy: an
invalid file could pass ``fail_on=error``. Sent files (the API, the webhook) therefore must have
distinct paths after normalising (``./``, repeated ``/``, ``\\`` separators, ``a/../``), else
``DuplicatePath``, a 400 naming the path. On the command line a path names a file on disk, and
the same file named twice (``a.sdl ./a.sdl``, a symbolic link) is one file, read once.
"""

from __future__ import annotations

import os
import posixpath
import re
from collections.abc import Sequence

from ..sdl.batch import Source

__all__ = ["DuplicatePath", "distinct_labels", "label_key", "once_on_disk"]

_SLASHES = re.compile(r"/{2,}")


class DuplicatePath(ValueError):
    """Two files of one request have the same path; ``path`` is it, normalised."""

    def __init__(self, path: str, given: tuple[str, str]) -> None:
        first, second = given
        given_as = f"{first!r} twice" if first == second else f"{first!r} and {second!r}"
        super().__init__(
            f"two files of the request have the path {path!r} (given as {given_as}); a path may be "
            "given once, or one file would silently replace the other"
        )
        self.path = path
        self.given = given


def label_key(path: str) -> str:
    """The path a label stands for: ``\\`` as ``/``, no repeated ``/``, no ``.`` or ``x/..``.

    This is at least as coarse as the batch's own matching of ``#include`` targets (which uses
    ``posixpath.normpath`` after the same separator change), so any two files the batch would
    take for one are caught here first; ``normpath`` alone keeps a leading ``//``.
    """
    return posixpath.normpath(_SLASHES.sub("/", path.replace("\\", "/")))


def distinct_labels(sources: Sequence[Source]) -> None:
    """Raise ``DuplicatePath`` for the first path given twice (after normalising)."""
    seen: dict[str, str] = {}
    for source in sources:
        key = label_key(source.path)
        if key in seen:
            raise DuplicatePath(key, (seen[key], source.path))
        seen[key] = source.path


def once_on_disk(sources: Sequence[Source]) -> list[Source]:
    """The sources with every file on disk kept once (by real path), the first name standing.

    Two sources with one real path and different bytes are not one file (standard input named
    with ``--stdin-name`` like a file on disk): ``DuplicatePath``.
    """
    seen: dict[str, Source] = {}
    for source in sources:
        key = source.path if source.path == "-" else os.path.realpath(source.path)
        first = seen.setdefault(key, source)
        if first is not source and first.data != source.data:
            raise DuplicatePath(key, (first.path, source.path))
    return list(seen.values())
