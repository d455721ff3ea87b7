"""The fuzz harness (``tests/fuzzing.py``): a short round on every run, every kept input replayed.

``make fuzz`` runs a long round (``ANIMSDL_FUZZ_EXAMPLES``, 100,000 there) with
``ANIMSDL_FUZZ_KEEP=1``: the smallest input of each failure is then written to
``tests/fixtures/fuzz/`` so that, once fixed, it is replayed here for good.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from .fuzzing import FOUND, SEEDS, check, mutations

EXAMPLES = int(os.environ.get("ANIMSDL_FUZZ_EXAMPLES", "2000"))
KEEP = os.environ.get("ANIMSDL_FUZZ_KEEP") == "1"
#: The smallest failing input per kind of failure, written when the session ends.
_smallest: dict[str, bytes] = {}


def _kept(data: bytes | str) -> None:
    raw = data if isinstance(data, bytes) else data.encode("utf-8", "surrogatepass")
    try:
        check(data)
    except BaseException as error:
        if KEEP:
            kind = f"{type(error).__name__}:{error.__traceback__.tb_next.tb_lineno if error.__traceback__ and error.__traceback__.tb_next else 0}"
            if kind not in _smallest or len(raw) < len(_smallest[kind]):
                _smallest[kind] = raw
        raise


@pytest.fixture(scope="module", autouse=True)
def _write_what_was_found() -> object:
    yield
    for raw in _smallest.values():
        FOUND.mkdir(exist_ok=True)
        (FOUND / f"found-{hashlib.sha256(raw).hexdigest()[:12]}.sdl").write_bytes(raw)


@settings(max_examples=EXAMPLES)
@given(mutations())
def test_mutated_files_keep_the_contract(text: str) -> None:
    _kept(text)


@settings(max_examples=max(1, EXAMPLES // 4))
@given(st.binary(max_size=3000))
def test_random_bytes_keep_the_contract(data: bytes) -> None:
    _kept(data)


@settings(max_examples=max(1, EXAMPLES // 4))
@given(st.sampled_from(SEEDS), st.binary(min_size=1, max_size=12), st.data())
def test_valid_files_with_bytes_inserted_keep_the_contract(
    seed: str, junk: bytes, data: st.DataObject
) -> None:
    raw = seed.encode()
    at = data.draw(st.integers(0, len(raw)))
    _kept(raw[:at] + junk + raw[at:])


def test_every_input_found_before_keeps_the_contract() -> None:
    for path in sorted(FOUND.glob("*.sdl")):
        check(path.read_bytes(), path.name)


def test_every_seed_keeps_the_contract() -> None:
    for seed in SEEDS:
        check(seed)


#: The fuzz contract in a child whose compiled loops are warmed up and check their bounds: in
#: this process an index past an array is a silent write (the compiled reading loop once wrote
#: past its rows, and the suite aborted only later, in pydantic, on some runs).
_BOUNDED_ROUND = """
import sys
from hypothesis import HealthCheck, given, settings
from animsdl import operations
from tests.fuzzing import FOUND, SEEDS, check, mutations
assert operations.warm_up()
for path in sorted(FOUND.glob("*.sdl")):
    check(path.read_bytes(), path.name)
for seed in SEEDS:
    check(seed)
@settings(max_examples=int(sys.argv[1]), deadline=None, database=None, suppress_health_check=list(HealthCheck))
@given(mutations())
def round(text):
    check(text)
round()
"""


def test_the_compiled_loops_stay_in_bounds(tmp_path: Path) -> None:
    environment = {**os.environ, "NUMBA_BOUNDSCHECK": "1", "NUMBA_CACHE_DIR": str(tmp_path)}
    done = subprocess.run(
        [sys.executable, "-c", _BOUNDED_ROUND, str(max(1, EXAMPLES // 10))],
        cwd=Path(__file__).resolve().parent.parent,
        env=environment,
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert done.returncode == 0, done.stderr[-4000:]
