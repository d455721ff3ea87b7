"""Content codings of request bodies: ``identity`` and ``gzip``, decoded within the body limit.

A gzip body is decoded as it streams in, in pieces of at most ``PIECE`` bytes, and the body limit
applies to what it decodes to: a small body that inflates past the limit (a "zip bomb") is a 413
once the decoded bytes pass it, after reading only the few compressed bytes that made them, and
never holds more than about the limit in memory. Several gzip members one after another are one
body (RFC 1952); bytes after the last member that are not another member, or a body that ends
inside a member, are a 400. Any other coding is a 415 naming the accepted ones (RFC 9110
§15.5.16: ``Accept-Encoding`` on the answer). An empty body is the empty file, whatever coding
it claims: there is nothing to decode.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping

from .problems import ProblemError

__all__ = ["ACCEPTED", "PIECE", "BodyDecoder", "decoder_for", "too_large"]

#: The codings accepted, as ``Accept-Encoding`` lists them on a 415.
ACCEPTED = "gzip, identity"
#: The most a gzip body is inflated by in one step.
PIECE = 1 << 20
_GZIP = 16 + zlib.MAX_WBITS


def too_large(limit: int, *, decoded: bool = False) -> ProblemError:
    what = "the body decodes to more than" if decoded else "the body is over"
    return ProblemError(
        "body-too-large",
        f"{what} the limit of {limit} bytes ({limit / 1048576:g} MiB)",
        extensions={"max_bytes": limit},
    )


class BodyDecoder:
    """Passes an identity body through; inflates a gzip one piece by piece within ``limit``."""

    __slots__ = ("_inflate", "_inflater", "_size", "_started", "limit")

    def __init__(self, limit: int, *, gzip: bool) -> None:
        self.limit = limit
        self._inflate = gzip
        self._inflater = zlib.decompressobj(_GZIP)
        self._size = 0
        self._started = False

    def feed(self, data: bytes) -> list[bytes]:
        """The decoded bytes of ``data`` (the next piece of the body)."""
        if not self._inflate:
            return [data] if data else []
        pieces: list[bytes] = []
        # A piece that fills its room may leave more output inside the inflater, even once every
        # input byte is taken: ask again until it gives less.
        full = False
        while data or full:
            self._started = True
            room = min(PIECE, self.limit - self._size + 1)
            try:
                piece = self._inflater.decompress(data, room)
            except zlib.error as error:
                raise ProblemError(
                    "malformed-request", f"the gzip body cannot be decoded: {error}"
                ) from error
            self._size += len(piece)
            if self._size > self.limit:
                raise too_large(self.limit, decoded=True)
            if piece:
                pieces.append(piece)
            full = len(piece) == room
            if self._inflater.eof:
                # Another member may follow; anything else fails on its header.
                data = self._inflater.unused_data
                self._inflater = zlib.decompressobj(_GZIP)
                self._started = bool(data)
                full = False
            else:
                data = self._inflater.unconsumed_tail
        return pieces

    def finish(self) -> None:
        """Raise unless the body ended at the end of a gzip member (or was empty)."""
        if self._inflate and self._started:
            raise ProblemError("malformed-request", "the gzip body ends inside a member: it is truncated")


def decoder_for(headers: Mapping[str, str], limit: int) -> BodyDecoder:
    """The decoder of a body with these headers; a 415 for a coding other than gzip or identity."""
    codings = [c.strip().lower() for c in headers.get("content-encoding", "").split(",")]
    codings = [c for c in codings if c not in ("", "identity")]
    gzip = [c for c in codings if c in ("gzip", "x-gzip")]
    if len(codings) > len(gzip) or len(gzip) > 1:
        named = ", ".join(codings)
        raise ProblemError(
            "unsupported-media-type",
            f"Content-Encoding '{named}' is not accepted: send the body as it is (identity) or "
            "gzip-compressed once",
            headers={"Accept-Encoding": ACCEPTED},
        )
    return BodyDecoder(limit, gzip=bool(gzip))
