"""Signed deliveries: the HMAC-SHA256 signature of a body, its timestamp window, and the memory
of delivery ids that makes a replay a 409.

The signature is compared in constant time before anything in the body is looked at. An
``X-Animsdl-Timestamp`` (Unix seconds) more than five minutes off is refused, and a delivery id
(``X-Animsdl-Delivery`` or ``X-GitHub-Delivery``) is accepted once within that window: several
workers share that memory through a folder (``ANIMSDL_STATE_DIR``; ``animsdl serve`` makes one),
each id an exclusively created file.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import threading
import time
from collections.abc import Callable
from pathlib import Path

from fastapi import Request

from .problems import ProblemError

__all__ = ["DELIVERY_HEADERS", "SIGNATURE_HEADERS", "WINDOW_SECONDS", "DeliveryLog", "authenticate", "sign"]

WINDOW_SECONDS = 300
SIGNATURE_HEADERS = ("x-animsdl-signature-256", "x-hub-signature-256")
DELIVERY_HEADERS = ("x-animsdl-delivery", "x-github-delivery")


def sign(secret: str, body: bytes) -> str:
    """The signature header's value for ``body``: ``sha256=<hex>``."""
    return "sha256=" + hmac.new(secret.encode(), body, hashlib.sha256).hexdigest()


class DeliveryLog:
    """Delivery ids seen within the window: in a folder shared by workers, or in memory."""

    def __init__(
        self, folder: str | None, window: float = WINDOW_SECONDS, clock: Callable[[], float] = time.time
    ) -> None:
        self.folder = Path(folder) if folder else None
        self.window = window
        self.clock = clock
        self._memory: dict[str, float] = {}
        self._lock = threading.Lock()
        if self.folder is not None:
            self.folder.mkdir(parents=True, exist_ok=True)

    def first_time(self, delivery: str) -> bool:
        """Record ``delivery``; False when it was already seen within the window."""
        now = self.clock()
        key = hashlib.sha256(delivery.encode()).hexdigest()
        if self.folder is None:
            with self._lock:
                self._memory = {k: t for k, t in self._memory.items() if now - t < self.window}
                if key in self._memory:
                    return False
                self._memory[key] = now
                return True
        self._prune(now)
        try:
            descriptor = os.open(self.folder / key, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return False
        os.close(descriptor)
        os.utime(self.folder / key, (now, now))  # the file's age is measured on the same clock
        return True

    def _prune(self, now: float) -> None:
        assert self.folder is not None
        for entry in self.folder.iterdir():
            try:
                if now - entry.stat().st_mtime >= self.window:
                    entry.unlink()
            except FileNotFoundError:
                pass


def authenticate(request: Request, body: bytes, secret: str, deliveries: DeliveryLog) -> None:
    given = next((request.headers[h] for h in SIGNATURE_HEADERS if h in request.headers), None)
    if given is None:
        raise ProblemError(
            "bad-signature", "the X-Animsdl-Signature-256 (or X-Hub-Signature-256) header is missing"
        )
    if not hmac.compare_digest(given.strip().lower().encode(), sign(secret, body).encode()):
        raise ProblemError("bad-signature", "the signature does not match the body")
    stamp = request.headers.get("x-animsdl-timestamp")
    if stamp is not None:
        try:
            age = deliveries.clock() - float(stamp)
        except ValueError as error:
            raise ProblemError("bad-signature", "X-Animsdl-Timestamp must be Unix seconds") from error
        if abs(age) > WINDOW_SECONDS:
            raise ProblemError(
                "bad-signature", f"the timestamp is {abs(age):.0f} s off; the window is {WINDOW_SECONDS} s"
            )
    delivery = next((request.headers[h] for h in DELIVERY_HEADERS if h in request.headers), None)
    if delivery is not None and not deliveries.first_time(delivery):
        raise ProblemError("replayed-delivery", f"delivery {delivery!r} was already received")
