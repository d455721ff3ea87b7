"""Signed deliveries: the HMAC-SHA256 signature of a body and its timestamp window.

The signature is compared in constant time before anything in the body is looked at. An
``X-Animsdl-Timestamp`` must be whole Unix seconds in ASCII digits: Python's ``float`` would take
``nan`` (which compares false with everything, so it passed any window), ``inf``, ``1_797…`` or
``1.5``, none of which a sender means. More than five minutes off is refused. The delivery id is
only read here; whether it was already spent is ``deliveries``' business.
"""

from __future__ import annotations

import hashlib
import hmac
import re

from fastapi import Request

from .problems import ProblemError

__all__ = [
    "DELIVERY_HEADERS",
    "MAX_TIMESTAMP_DIGITS",
    "SIGNATURE_HEADERS",
    "WINDOW_SECONDS",
    "authenticate",
    "parse_timestamp",
    "sign",
]

WINDOW_SECONDS = 300
SIGNATURE_HEADERS = ("x-animsdl-signature-256", "x-hub-signature-256")
DELIVERY_HEADERS = ("x-animsdl-delivery", "x-github-delivery")
#: Twelve digits reach the year 33658; anything longer is not a clock's reading.
MAX_TIMESTAMP_DIGITS = 12

_DIGITS = re.compile(r"[0-9]+")
#: How much of a refused value a message quotes back.
_QUOTED = 40


def sign(secret: str, body: bytes) -> str:
    """The signature header's value for ``body``: ``sha256=<hex>``."""
    return "sha256=" + hmac.new(secret.encode(), body, hashlib.sha256).hexdigest()


def parse_timestamp(value: str) -> int:
    """Whole Unix seconds from the header's value, or a 401 ``bad-signature`` saying why not.

    Only the optional white space HTTP allows around a field value is ignored; ``[0-9]`` is
    matched rather than ``str.isdigit``, which also takes ``²`` and Arabic-Indic digits.
    """
    text = value.strip(" \t")
    if not _DIGITS.fullmatch(text):
        quoted = text if len(text) <= _QUOTED else text[:_QUOTED] + "…"
        raise ProblemError(
            "bad-signature",
            f"X-Animsdl-Timestamp must be whole Unix seconds in ASCII digits (like 1797000000); "
            f"{quoted!r} is not",
        )
    if len(text) > MAX_TIMESTAMP_DIGITS:
        raise ProblemError(
            "bad-signature",
            f"X-Animsdl-Timestamp has {len(text)} digits; whole Unix seconds have at most "
            f"{MAX_TIMESTAMP_DIGITS}",
        )
    return int(text)


def authenticate(request: Request, body: bytes, secret: str, now: float) -> str | None:
    """Check the signature and the timestamp; the delivery id, if the request names one."""
    given = next((request.headers[h] for h in SIGNATURE_HEADERS if h in request.headers), None)
    if given is None:
        raise ProblemError(
            "bad-signature", "the X-Animsdl-Signature-256 (or X-Hub-Signature-256) header is missing"
        )
    if not hmac.compare_digest(given.strip().lower().encode(), sign(secret, body).encode()):
        raise ProblemError("bad-signature", "the signature does not match the body")
    stamp = request.headers.get("x-animsdl-timestamp")
    if stamp is not None:
        off = abs(now - parse_timestamp(stamp))
        if off > WINDOW_SECONDS:
            raise ProblemError(
                "bad-signature", f"the timestamp is {off:.0f} s off; the window is {WINDOW_SECONDS} s"
            )
    return next((request.headers[h] for h in DELIVERY_HEADERS if h in request.headers), None)
