"""Evaluate: the samples of one file's channels, written as JSON or CSV in bounded chunks."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from ..documents import Summary, summary
from ..render.samples import samples_csv, samples_json
from ..sdl.batch import Source
from ..sdl.reading import Result
from ..sdl.sampling import SampleRequest, SampleRun, SamplingError, prepare
from .deadline import Deadline, until
from .reading import Reading, read_files

__all__ = ["Sampling", "TooManySamples", "evaluate"]


class TooManySamples(SamplingError):
    """More samples asked than the caller allows; ``limit`` is that allowance."""

    def __init__(self, run: SampleRun, limit: int) -> None:
        columns = len(run.channels) + len(run.actions)
        super().__init__(
            f"{len(run.times)} times x {columns} channels = {run.count} samples is over the limit of {limit}"
        )
        self.limit = limit


@dataclass(frozen=True, slots=True)
class Sampling:
    """A file read and its samples prepared; values are computed as the writers pull them."""

    result: Result
    run: SampleRun
    #: Checked before each piece the writers make: past it they raise ``DeadlineExceeded``.
    deadline: Deadline | None = None

    @property
    def valid(self) -> bool:
        return self.result.valid

    @property
    def summary(self) -> Summary:
        return summary(self.result.diagnostics)

    def json_chunks(self) -> Iterator[str]:
        """The samples document (service §1 Samples), in pieces."""
        return until(self.deadline, samples_json(self.run, self.result.source))

    def csv_chunks(self) -> Iterator[str]:
        """One row per time, one column per channel (and per action when asked), in pieces."""
        return until(self.deadline, samples_csv(self.run))


def evaluate(
    source: Source,
    reading: Reading,
    request: SampleRequest,
    *,
    max_samples: int | None = None,
    deadline: Deadline | None = None,
) -> Sampling:
    """Prepare the samples of one file (raises ``SamplingError`` for a request that cannot be met,
    ``TooManySamples`` past ``max_samples``); ``deadline`` also bounds the writing of the samples."""
    result = read_files([source], reading, deadline)[0]
    run = prepare(result, request) if max_samples is None else prepare(result, request, max_times=max_samples)
    if max_samples is not None and run.count > max_samples:
        raise TooManySamples(run, max_samples)
    return Sampling(result, run, deadline)
