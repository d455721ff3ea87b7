"""Evaluate: the samples of one file's channels, written as JSON or CSV in bounded chunks."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from ..documents import Summary, summary
from ..render.samples import samples_csv, samples_json
from ..sdl.batch import Source
from ..sdl.reading import Result
from ..sdl.sampling import SampleRequest, SampleRun, TooManySamples, prepare
from .deadline import Deadline, until
from .reading import Reading, read_files

__all__ = ["Sampling", "TooManySamples", "evaluate"]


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
        return summary(self.result.diagnostics, self.result.unlisted)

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
    includes: Sequence[Source] = (),
    max_samples: int | None = None,
    deadline: Deadline | None = None,
) -> Sampling:
    """Prepare the samples of one file (raises ``SamplingError`` for a request that cannot be met,
    ``TooManySamples`` past ``max_samples``); ``deadline`` also bounds the writing of the samples.
    Its ``#include`` lines resolve among ``includes``, the other files of its batch."""
    result = read_files([source, *includes], reading, deadline)[0]
    return Sampling(result, prepare(result, request, max_samples=max_samples), deadline)
