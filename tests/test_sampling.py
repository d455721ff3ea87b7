"""Samples: times, selection, chunks and their JSON/CSV documents (service contract §1)."""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from animsdl.render.samples import samples_csv, samples_json, samples_model
from animsdl.sdl.reading import read
from animsdl.sdl.sampling import SampleRequest, SamplingError, TooManySamples, prepare, sample_times

from .conftest import FIXTURES

CYLINDER = read((FIXTURES / "valid" / "cylinder.sdl").read_bytes(), "cylinder.sdl")


def times(**options: object) -> list[float]:
    return sample_times(SampleRequest(**options), (1.0, 30.0))[0].tolist()


def test_range_with_a_step_includes_an_end_on_the_grid() -> None:
    assert times(start=0, end=1, step=0.1) == pytest.approx([i / 10 for i in range(11)])
    assert len(times(start=0, end=1, step=0.1)) == 11
    assert times(start=0, end=1.05, step=0.5) == [0.0, 0.5, 1.0]
    assert times(start=0, end=1 - 1e-12, step=0.5) == [0.0, 0.5, 1.0]


def test_count_points_from_start_to_end() -> None:
    assert times(start=0, end=1, count=5) == [0, 0.25, 0.5, 0.75, 1]
    assert times(start=3, end=9, count=1) == [3.0]


def test_default_range_and_step() -> None:
    assert times() == [float(t) for t in range(1, 31)]
    assert times(start=25) == [25.0, 26.0, 27.0, 28.0, 29.0, 30.0]


def test_explicit_times_keep_their_order() -> None:
    found, ordered = sample_times(SampleRequest(times=(5, 1, 2.5)), (0, 1))
    assert found.tolist() == [5, 1, 2.5] and not ordered


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"step": 0}, "step must be positive"),
        ({"step": -1}, "step must be positive"),
        ({"start": 5, "end": 1}, "before start"),
        ({"start": float("nan")}, "finite"),
        ({"end": float("inf")}, "finite"),
        ({"count": 0}, "at least 1"),
        ({"step": 1, "count": 3}, "not both"),
        ({"times": (), "start": None}, "empty"),
        ({"times": (1.0,), "start": 0}, "not both"),
        ({"times": (1.0, float("nan"))}, "finite"),
        ({"start": 0, "end": 1e12, "step": 1e-6}, "more than"),
    ],
)
def test_absurd_requests_are_refused_with_a_reason(options: dict[str, object], message: str) -> None:
    with pytest.raises(SamplingError, match=message):
        sample_times(SampleRequest(**options), (1.0, 30.0))


def test_node_and_channel_filters() -> None:
    run = prepare(CYLINDER, SampleRequest(times=(1.0,), nodes=("0",), channels=("x_translate", "X Scale")))
    assert [(r.node, r.channel.name) for r in run.channels] == [("0", "X Translate"), ("0", "X Scale")]
    with pytest.raises(SamplingError, match=r"no animated node '0\.7'"):
        prepare(CYLINDER, SampleRequest(nodes=("0.7",)))
    with pytest.raises(SamplingError, match="no channel 'Twist'"):
        prepare(CYLINDER, SampleRequest(channels=("Twist",)))


def test_channel_order_is_the_document_order() -> None:
    run = prepare(CYLINDER, SampleRequest(times=(1.0,)))
    assert [r.node for r in run.channels] == ["0"] * 4 + ["0.0"] + ["0.2.0"] * 3


def test_streamed_json_is_the_samples_model() -> None:
    run = prepare(CYLINDER, SampleRequest(start=-5, end=45, step=0.5, actions=True), chunk=7)
    streamed = json.loads("".join(samples_json(run, CYLINDER.source)))
    assert streamed == json.loads(samples_model(run, CYLINDER.source).model_dump_json())
    assert streamed["actions"][0]["name"] == "param_curve.Timing"
    assert streamed["times"][0] == -5.0 and streamed["times"][-1] == 45.0


def test_chunk_size_changes_nothing() -> None:
    request = SampleRequest(start=0, end=40, count=1001)
    small = "".join(samples_json(prepare(CYLINDER, request, chunk=13), CYLINDER.source))
    large = "".join(samples_json(prepare(CYLINDER, request), CYLINDER.source))
    assert small == large


def test_csv_has_a_header_and_a_row_per_time() -> None:
    run = prepare(CYLINDER, SampleRequest(times=(1.0, 15.5), nodes=("0.0",)))
    assert "".join(samples_csv(run)) == "time,0.0/Z Rotate\n1.0,0.0\n15.5,180.0\n"


def test_broken_channels_are_null_in_json_and_empty_in_csv() -> None:
    broken = read((FIXTURES / "invalid" / "sdl323-zero-tangent.sdl").read_bytes(), "broken.sdl")
    run = prepare(broken, SampleRequest(times=(1.0, 2.0)))
    (channel,) = json.loads("".join(samples_json(run, broken.source)))["channels"]
    assert channel["values"] is None and channel["errors"] == ["SDL323"]
    assert "".join(samples_csv(run)).splitlines() == ["time,0/X Translate", "1.0,", "2.0,"]


def test_values_are_full_precision() -> None:
    run = prepare(CYLINDER, SampleRequest(times=(7.3,), channels=("X Translate",)))
    written = json.loads("".join(samples_json(run, CYLINDER.source)))["channels"][0]["values"][0]
    assert run.evaluator is not None
    exact = run.evaluator.channel(run.channels[0].channel, np.array([7.3]))
    assert exact is not None and written == float(exact[0])


def test_time_warp_direction_is_judged_on_the_sampled_range() -> None:
    text = (
        (FIXTURES / "valid" / "minimal.sdl")
        .read_text()
        .replace(
            "parameter_curve a ( in = PRE_CONSTANT, out = POST_CONSTANT",
            "parameter_curve a ( in = PRE_CONSTANT, out = POST_OSCILLATE",
        )
        .replace('channel "X Translate" ( a );', 'channel "X Translate" ( a ( a ) );')
    )
    result = read(text)
    assert "SDL413" not in [d.code for d in result.diagnostics]
    inside = prepare(result, SampleRequest(start=1, end=10))
    beyond = prepare(result, SampleRequest(start=1, end=15))
    assert "SDL413" not in [d.code for d in inside.diagnostics]
    assert "SDL413" in [d.code for d in beyond.diagnostics]


def test_times_count_as_samples_when_no_channel_is_selected() -> None:
    """A file with no channel still writes every time: times x max(1, columns) samples."""
    library = read((FIXTURES / "valid" / "library-of-actions.sdl").read_bytes(), "library.sdl")
    assert prepare(library, SampleRequest(count=5_000)).count == 5_000
    assert prepare(CYLINDER, SampleRequest(count=5_000, actions=True)).count == 5_000 * (8 + 7)
    assert prepare(library, SampleRequest(times=(1.0, 2.0)), max_samples=2).count == 2
    with pytest.raises(SamplingError, match="3 times is more than 2"):
        prepare(library, SampleRequest(times=(1.0, 2.0, 3.0)), max_samples=2)


def test_too_many_samples_are_refused_before_any_time_is_made() -> None:
    """8 channels x 2 million times is over 10 million: refused without making the 16 MB of times."""
    tracemalloc.start()
    try:
        with pytest.raises(TooManySamples) as refused:
            prepare(CYLINDER, SampleRequest(count=2_000_000), max_samples=10_000_000)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert str(refused.value) == "2000000 times x 8 channels = 16000000 samples is over the limit of 10000000"
    assert peak < 1_000_000


def test_an_unreadable_document_has_no_channels() -> None:
    result = read(b"\x00\x01", "binary.sdl")
    run = prepare(result, SampleRequest(times=(1.0,)))
    document = json.loads("".join(samples_json(run, result.source)))
    assert document["channels"] == [] and document["diagnostics"][0]["code"] == "SDL001"


@pytest.mark.slow
@pytest.mark.parametrize("output", ["json", "csv"])
def test_ten_million_samples_stay_within_a_gigabyte(output: str) -> None:
    """1,250,000 frames of the cylinder's 8 channels, written by the real command."""
    command = Path(sys.executable).with_name("animsdl")
    with open(os.devnull, "w") as sink:
        completed = subprocess.run(
            [
                str(command),
                "eval",
                str(FIXTURES / "valid" / "cylinder.sdl"),
                "--start",
                "0",
                "--end",
                "1249999",
                "--format",
                output,
            ],
            stdout=sink,
            check=False,
        )
    peak_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    assert completed.returncode == 0
    # The largest child so far: an upper bound on this one's peak resident memory.
    assert peak_kib * 1024 < 1 << 30
