"""The operations' deadline: work stops between files and between sample chunks once it passes.

The clock is a counter the test advances, so nothing here depends on how fast the machine is.
"""

from __future__ import annotations

import pytest

from animsdl import operations
from animsdl.operations import Deadline, DeadlineExceeded, Reading, SampleRequest, Source
from animsdl.sdl.reading import read as real_read

from .conftest import FIXTURES

CYLINDER = (FIXTURES / "valid" / "cylinder.sdl").read_bytes()


class Clock:
    """A clock that moves only when told to, or by ``step`` at every reading."""

    def __init__(self, step: float = 0.0) -> None:
        self.now = 0.0
        self.step = step
        self.readings = 0

    def __call__(self) -> float:
        self.readings += 1
        self.now += self.step
        return self.now


def test_a_deadline_that_has_passed_raises_and_one_that_has_not_does_not() -> None:
    clock = Clock()
    deadline = Deadline.after(10, clock)
    deadline.check()
    assert deadline.remaining() == 10
    clock.now = 10
    with pytest.raises(DeadlineExceeded, match="limit of 10 s"):
        deadline.check()


def test_a_batch_stops_before_the_next_file_once_the_deadline_passes(monkeypatch: pytest.MonkeyPatch) -> None:
    read: list[str] = []

    def counting(data: bytes, path: str, *args: object, **options: object) -> object:
        read.append(path)
        clock.now = 100  # the first file took all the time there was
        return real_read(data, path, *args, **options)

    monkeypatch.setattr("animsdl.sdl.batch.read", counting)
    clock = Clock()
    sources = [Source(f"f{i}.sdl", CYLINDER) for i in range(5)]
    with pytest.raises(DeadlineExceeded):
        operations.validate(sources, Reading(), deadline=Deadline.after(30, clock))
    assert read == ["f0.sdl"]


def test_a_batch_within_its_deadline_is_read_whole() -> None:
    sources = [Source(f"f{i}.sdl", CYLINDER) for i in range(3)]
    report = operations.validate(sources, Reading(), deadline=Deadline.after(3600))
    assert [f.path for f in report.files] == ["f0.sdl", "f1.sdl", "f2.sdl"] and report.valid


def test_a_single_file_past_its_deadline_is_not_read() -> None:
    clock = Clock()
    deadline = Deadline.after(1, clock)
    clock.now = 5
    with pytest.raises(DeadlineExceeded):
        operations.parse(Source("a.sdl", CYLINDER), Reading(), deadline=deadline)


@pytest.mark.parametrize("format", ["json", "csv"])
def test_samples_stop_between_chunks_once_the_deadline_passes(format: str) -> None:
    clock = Clock()
    request = SampleRequest(start=0, end=600_000, step=1)
    sampling = operations.evaluate(
        Source("cylinder.sdl", CYLINDER), Reading(), request, deadline=Deadline.after(30, clock)
    )
    chunks = sampling.csv_chunks() if format == "csv" else sampling.json_chunks()
    written = [next(chunks), next(chunks)]
    clock.now = 30
    with pytest.raises(DeadlineExceeded):
        written.extend(chunks)
    assert len(written) == 2


def test_samples_without_a_deadline_are_written_whole() -> None:
    sampling = operations.evaluate(
        Source("cylinder.sdl", CYLINDER), Reading(), SampleRequest(times=(1.0, 2.0)), deadline=None
    )
    assert '"times":[1.0,2.0]' in "".join(sampling.json_chunks())
