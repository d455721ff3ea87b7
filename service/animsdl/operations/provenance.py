"""Which repository and revision the files come from, for SARIF's ``versionControlProvenance``.

Contract: ``local_render_context`` looks for the git work tree around a folder once per run, by
reading ``.git`` itself (never running git, never once per file): the ``.git`` folder, or the
``.git`` file of a linked work tree or submodule (``gitdir: …``, with ``commondir``); ``HEAD``
(a branch, or a detached commit), the branch's commit from its loose ref or ``packed-refs``, and
the ``origin`` URL from ``config``. ``%SRCROOT%`` is then the work tree's top, otherwise the
folder itself. Anything unreadable or unexpected there means no provenance, never an error.

A repository URL never carries credentials: user information (``https://token@host/…``) is
dropped, an scp-like ``git@host:owner/name`` becomes ``ssh://host/owner/name``, and a remote
that is a path becomes a ``file:`` URI. Without an ``origin`` the repository is the work tree
itself (its ``file:`` URI). The webhook's ``repository`` is taken when it is a URL of that kind;
a bare name (``studio/shots``) says no host, so it gives no provenance.
"""

from __future__ import annotations

import os
import re
from urllib.parse import quote, urlsplit, urlunsplit

from ..render import Provenance, RenderContext

__all__ = ["local_render_context", "repository_uri", "webhook_provenance"]

#: Folders climbed at most looking for ``.git`` (a deeper tree is read as no checkout).
_MAX_DEPTH = 256
#: Bytes read at most of ``HEAD``, a ``.git`` file, ``commondir`` or a loose ref.
_SMALL = 4096
#: Bytes read at most of ``config``.
_CONFIG = 1 << 20
_OBJECT_ID = re.compile(r"[0-9a-f]{40}([0-9a-f]{24})?")
_SCP = re.compile(r"(?:[^@/:]+@)?(?P<host>[^/:]+):(?P<path>[^/].*)")
_SCHEMES = ("http", "https", "ssh", "git", "git+ssh", "file")


def local_render_context(public_url: str | None, folder: str | None = None) -> RenderContext:
    """The render context of files read from disk relative to ``folder`` (the current directory):
    their root and provenance are the git work tree's around it, when there is one."""
    folder = os.path.abspath(folder or os.getcwd())
    found = _find_git(folder)
    if found is None:
        return RenderContext(public_url, source_root=folder)
    top, git_dir = found
    try:
        provenance = _read_provenance(top, git_dir)
    except (OSError, UnicodeDecodeError, ValueError):
        provenance = None
    return RenderContext(public_url, source_root=top, provenance=provenance)


def webhook_provenance(repository: str, commit: str) -> Provenance | None:
    """The webhook batch's repository (when it is a URL) and commit."""
    uri = repository_uri(repository.strip(), None)
    if uri is None:
        return None
    return Provenance(uri, revision_id=commit.strip() or None)


def repository_uri(url: str, top: str | None) -> str | None:
    """A remote as an absolute URI without credentials, or None when it is not one: a URL of a
    git scheme, an scp-like ``host:path``, or (with ``top``, the work tree a relative path is
    taken from) a path."""
    if not url or any(ord(char) < 0x20 for char in url):
        return None
    if "://" in url:
        parts = urlsplit(url)
        if parts.scheme.lower() not in _SCHEMES or (not parts.hostname and parts.scheme != "file"):
            return None
        host = parts.hostname or ""
        netloc = (f"[{host}]" if ":" in host else host) + (f":{parts.port}" if parts.port else "")
        return urlunsplit((parts.scheme.lower(), netloc, quote(parts.path, safe="/%:@~+"), "", ""))
    scp = _SCP.fullmatch(url)
    if scp and not os.path.isabs(url):
        return f"ssh://{scp['host']}/{quote(scp['path'], safe='/%:@~+')}"
    if top is None:
        return None
    return _file_uri(os.path.normpath(os.path.join(top, url)))


def _file_uri(path: str) -> str:
    posix = path.replace("\\", "/")
    return "file://" + quote(
        posix if posix.startswith("/") else "/" + posix, safe="/:", errors="surrogatepass"
    )


def _find_git(folder: str) -> tuple[str, str] | None:
    """The work tree's top and its git folder, climbing from ``folder``."""
    here = folder
    for _ in range(_MAX_DEPTH):
        candidate = os.path.join(here, ".git")
        try:
            if os.path.isdir(candidate):
                git_dir: str | None = candidate
            elif os.path.isfile(candidate):
                git_dir = _linked_git_dir(here, _read(candidate, _SMALL))
            else:
                git_dir = None
        except (OSError, UnicodeDecodeError):
            return None
        if git_dir is not None and os.path.isfile(os.path.join(git_dir, "HEAD")):
            return here, git_dir
        parent = os.path.dirname(here)
        if parent == here:
            return None
        here = parent
    return None


def _linked_git_dir(top: str, text: str) -> str | None:
    """The folder a ``.git`` file names (``gitdir: <path>``, relative to the work tree)."""
    first = text.splitlines()[0] if text else ""
    if not first.startswith("gitdir:"):
        return None
    return os.path.normpath(os.path.join(top, first[len("gitdir:") :].strip()))


def _read_provenance(top: str, git_dir: str) -> Provenance:
    common = git_dir
    if os.path.isfile(os.path.join(git_dir, "commondir")):
        common = os.path.normpath(
            os.path.join(git_dir, _read(os.path.join(git_dir, "commondir"), _SMALL).strip())
        )
    head = _read(os.path.join(git_dir, "HEAD"), _SMALL).strip()
    branch: str | None = None
    revision: str | None = None
    if head.startswith("ref:"):
        ref = head[len("ref:") :].strip()
        branch = ref.removeprefix("refs/heads/")
        revision = _resolve(ref, git_dir, common)
    elif _OBJECT_ID.fullmatch(head):
        revision = head
    origin = (
        _origin_url(_read(os.path.join(common, "config"), _CONFIG)) if _exists(common, "config") else None
    )
    uri = repository_uri(origin, top) if origin else None
    return Provenance(uri or _file_uri(top.rstrip("/\\") + "/"), revision_id=revision, branch=branch)


def _resolve(ref: str, git_dir: str, common: str) -> str | None:
    """The commit of ``ref``: its loose file (in the work tree's git folder, then the common
    one), else its line in ``packed-refs``; None for a branch with no commit yet."""
    if not ref.startswith("refs/") or ".." in ref.split("/"):
        return None
    for folder in (git_dir, common):
        if _exists(folder, ref):
            value = _read(os.path.join(folder, ref), _SMALL).strip()
            return value if _OBJECT_ID.fullmatch(value) else None
    if not _exists(common, "packed-refs"):
        return None
    with open(os.path.join(common, "packed-refs"), encoding="utf-8") as packed:
        for line in packed:
            value, _, name = line.rstrip("\n").partition(" ")
            if name == ref and _OBJECT_ID.fullmatch(value):
                return value
    return None


_SECTION = re.compile(r'\s*\[\s*([A-Za-z0-9.-]+)(?:\s+"((?:[^"\\]|\\.)*)")?\s*\]\s*(.*)')
_URL = re.compile(r"\s*url\s*=\s*(.*?)\s*", re.IGNORECASE)


def _origin_url(config: str) -> str | None:
    """The ``url`` of ``[remote "origin"]`` in a git config (the last one given wins, as git's
    own reading of a single-valued key)."""
    found: str | None = None
    inside = False
    for line in config.splitlines():
        section = _SECTION.fullmatch(line)
        if section:
            inside = section[1].lower() == "remote" and section[2] == "origin"
            line = section[3]
        if not inside:
            continue
        value = _URL.fullmatch(line.split("#")[0].split(";")[0]) if line.strip() else None
        if value:
            found = value[1].strip('"')
    return found


def _exists(folder: str, name: str) -> bool:
    return os.path.isfile(os.path.join(folder, name))


def _read(path: str, limit: int) -> str:
    with open(path, encoding="utf-8") as file:
        return file.read(limit)
