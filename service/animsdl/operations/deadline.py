"""A point in time after which an operation stops at its next safe place.

Threads cannot be stopped from outside, so long work stops itself: the operations check a
``Deadline`` between the files of a batch and between the chunks of samples they write, and
raise ``DeadlineExceeded`` there. The caller makes the deadline and passes it explicitly; the core
only ever sees a plain callback (``check``), never a clock or a global.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import TypeVar

__all__ = ["Deadline", "DeadlineExceeded", "until"]

T = TypeVar("T")


class DeadlineExceeded(Exception):
    """The work was stopped because its deadline passed; ``seconds`` is the time it was given."""

    def __init__(self, seconds: float) -> None:
        super().__init__(f"the work was stopped after its limit of {seconds:g} s")
        self.seconds = seconds


@dataclass(frozen=True, slots=True)
class Deadline:
    #: The ``clock()`` reading at which the work must stop.
    at: float
    #: The time the work was given, for messages.
    seconds: float
    clock: Callable[[], float] = field(default=time.monotonic, compare=False)

    @classmethod
    def after(cls, seconds: float, clock: Callable[[], float] = time.monotonic) -> Deadline:
        return cls(clock() + seconds, seconds, clock)

    def remaining(self) -> float:
        return self.at - self.clock()

    def check(self) -> None:
        """Raise ``DeadlineExceeded`` once the deadline has passed (cheap: one clock read)."""
        if self.clock() >= self.at:
            raise DeadlineExceeded(self.seconds)


def until(deadline: Deadline | None, items: Iterable[T]) -> Iterator[T]:
    """``items``, checking ``deadline`` before each one is made."""
    if deadline is None:
        yield from items
        return
    iterator = iter(items)
    while True:
        deadline.check()
        try:
            item = next(iterator)
        except StopIteration:
            return
        yield item
