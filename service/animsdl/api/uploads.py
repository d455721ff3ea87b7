"""Reading uploaded SDL: a raw body or multipart ``file`` parts, within the body limit.

The limit is enforced while the body streams in: a ``Content-Length`` over it is refused before
anything is read, and a body without one is refused as soon as the bytes read pass the limit,
so a 2 GB upload costs at most the limit. A gzip body (``Content-Encoding``) is decoded as it
arrives and the limit applies to the decoded bytes too (``encodings``). Multipart bodies are
parsed only once they are known to fit, with Starlette's parser. How long a body may take to
arrive is ``timeouts``' business.
"""

from __future__ import annotations

from collections.abc import AsyncGenerator
from dataclasses import dataclass

from fastapi import Request
from starlette.datastructures import UploadFile
from starlette.formparsers import MultiPartException, MultiPartParser

from ..operations import label_key
from .encodings import decoder_for, too_large
from .problems import ProblemError

__all__ = [
    "RAW_TYPES",
    "Upload",
    "files_only",
    "included",
    "media_type",
    "one",
    "read_body",
    "read_named_parts",
    "read_uploads",
]

RAW_TYPES = ("text/plain", "application/octet-stream")


@dataclass(frozen=True, slots=True)
class Upload:
    """One submitted file: its name is a label for reports, never a path on any file system.

    ``include`` marks an ``include`` part: a file sent only so that the ``#include`` lines of the
    file asked about resolve among the batch (``/v1/parse``, ``/v1/evaluate``), not reported on.
    """

    name: str
    data: bytes
    include: bool = False


async def read_body(request: Request, limit: int) -> bytes:
    """The body, decoded, within ``limit`` bytes both as sent and as decoded."""
    decoder = decoder_for(request.headers, limit)
    length = request.headers.get("content-length", "")
    if length.isdigit() and int(length) > limit:
        raise too_large(limit)
    chunks: list[bytes] = []
    size = 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise too_large(limit)
        chunks.extend(decoder.feed(chunk))
    decoder.finish()
    return b"".join(chunks)


def one(uploads: list[Upload], *, includes: bool = False) -> Upload:
    """The single file of an endpoint that takes one; ``include`` parts beside it only where the
    endpoint reads them (``includes``), else they are refused rather than ignored."""
    if not includes:
        files_only(uploads)
    files = [u for u in uploads if not u.include]
    if len(files) != 1:
        raise ProblemError("malformed-request", f"this endpoint takes one file; {len(files)} were sent")
    return files[0]


def included(uploads: list[Upload]) -> list[Upload]:
    """The ``include`` parts, in order."""
    return [u for u in uploads if u.include]


def files_only(uploads: list[Upload]) -> list[Upload]:
    """The uploads of an endpoint that reads no ``include`` part: one is a 400, never dropped."""
    if any(u.include for u in uploads):
        raise ProblemError(
            "malformed-request", "this endpoint takes no 'include' part: send every file as a 'file' part"
        )
    return uploads


def media_type(request: Request) -> str:
    return request.headers.get("content-type", "").split(";", 1)[0].strip().lower()


async def read_uploads(request: Request, limit: int, max_files: int, default_name: str) -> list[Upload]:
    """The files of a request, in order; ``default_name`` names a raw body without ``?filename``."""
    kind = media_type(request)
    if kind in RAW_TYPES or kind == "":
        body = await read_body(request, limit)
        return [Upload(request.query_params.get("filename") or default_name, body)]
    if kind != "multipart/form-data":
        raise ProblemError(
            "unsupported-media-type",
            f"'{kind}' is not accepted: send the SDL text as text/plain or application/octet-stream "
            "(name it with ?filename=), or as multipart/form-data 'file' parts",
        )
    body = await read_body(request, limit)

    async def replay() -> AsyncGenerator[bytes, None]:
        yield body

    try:
        # One file more than allowed is parsed, so that "too many" is told apart from "broken".
        form = await MultiPartParser(
            request.headers, replay(), max_files=max_files + 1, max_fields=1000
        ).parse()
    except MultiPartException as error:
        if error.message.startswith("Too many files"):
            raise _too_many(max_files) from error
        raise ProblemError(
            "malformed-request", f"the multipart body cannot be read: {error.message}"
        ) from error
    parts = [(field, include, part) for field, include in _FIELDS for part in form.getlist(field)]
    named = {
        label_key(part.filename) for _, _, part in parts if isinstance(part, UploadFile) and part.filename
    }
    uploads: list[Upload] = []
    for field, include, part in parts:
        if isinstance(part, UploadFile) and part.filename:
            uploads.append(Upload(part.filename, await part.read(), include))
            continue
        data = await part.read() if isinstance(part, UploadFile) else part.encode()
        uploads.append(Upload(_unnamed(field, len(uploads) + 1, named), data, include))
    await form.close()
    if not any(not u.include for u in uploads):
        raise ProblemError("malformed-request", "the multipart body has no 'file' part")
    if len(uploads) > max_files:
        raise _too_many(max_files)
    return uploads


#: The multipart fields of a batch: the files checked, and those only included.
_FIELDS = (("file", False), ("include", True))


def _unnamed(field: str, number: int, named: set[str]) -> str:
    """A name for a part sent without a filename: ``file3.sdl`` for the third part, or the next
    number free when a part of the request is really named that (a name is never taken from a
    file the user named, which would make a 400 for a path the user never gave twice)."""
    while (name := f"{field}{number}.sdl") in named:
        number += 1
    named.add(name)
    return name


async def read_named_parts(
    request: Request, limit: int, names: tuple[str, ...], optional: tuple[str, ...] = ()
) -> dict[str, Upload]:
    """Exactly one multipart part of each of ``names`` (``old`` and ``new`` for a diff) and at
    most one of each of ``optional``, within the body limit; a part missing or sent twice, or
    another body than a form, is refused."""
    kind = media_type(request)
    if kind != "multipart/form-data":
        raise ProblemError(
            "unsupported-media-type",
            f"'{kind}' is not accepted: send multipart/form-data with the parts "
            + " and ".join(f"'{n}'" for n in names),
        )
    body = await read_body(request, limit)

    async def replay() -> AsyncGenerator[bytes, None]:
        yield body

    try:
        form = await MultiPartParser(
            request.headers, replay(), max_files=len(names) + len(optional) + 1, max_fields=1000
        ).parse()
    except MultiPartException as error:
        raise ProblemError(
            "malformed-request", f"the multipart body cannot be read: {error.message}"
        ) from error
    parts: dict[str, Upload] = {}
    try:
        for name in names + optional:
            found = form.getlist(name)
            if name in optional and not found:
                continue
            if len(found) != 1:
                raise ProblemError(
                    "malformed-request", f"the form must have one '{name}' part; it has {len(found)}"
                )
            part = found[0]
            if isinstance(part, UploadFile):
                parts[name] = Upload(part.filename or f"{name}.sdl", await part.read())
            else:
                parts[name] = Upload(f"{name}.sdl", part.encode())
    finally:
        await form.close()
    return parts


def _too_many(limit: int) -> ProblemError:
    return ProblemError(
        "unprocessable",
        f"more files were sent than the limit of {limit} (ANIMSDL_MAX_FILES)",
        extensions={"max_files": limit},
    )
