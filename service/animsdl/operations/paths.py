"""The paths of the files of one request: distinct labels, or files on disk read once.

A batch is keyed by path (reports, ``#include`` targets), so two files of one request with the
same path would have the last silently replace the others and be reported once per copy: an
invalid file could pass ``fail_on=error``. Sent files (the API, the webhook) therefore must have
distinct paths after normalising (``./``, repeated ``/``, ``\\`` separators, ``a/../``), else
``DuplicatePath``, a 400 naming the path. On the command line a path names a file on disk, and
the same file named twice (``a.sdl ./a.sdl``, a symbolic or hard link) is one file, read once.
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
    """The sources with every file on disk kept once (by device and inode: a symbolic or hard
    link, ``./a.sdl`` beside ``a.sdl``), the first name standing.

    Two sources of one file and different bytes are not one file (standard input named with
    ``--stdin-name`` like a file on disk): ``DuplicatePath``, naming its real path.
    """
    seen: dict[object, Source] = {}
    for source in sources:
        first = seen.setdefault(_file_key(source.path), source)
        if first is not source and first.data != source.data:
            raise DuplicatePath(os.path.realpath(source.path), (first.path, source.path))
    return list(seen.values())


def _file_key(path: str) -> object:
    """The file a path names: its device and inode (one ``stat``, where the real path costs one
    per folder on the way: 10,000 files 0.18 -> 0.03 s), or the real path of a path that names
    none; standard input (``-``) as it is."""
    if path == "-":
        return path
    try:
        status = os.stat(path)
    except OSError:
        return os.path.realpath(path)
    return (status.st_dev, status.st_ino)
