"""Shared test setup: fixture locations and the hypothesis profiles."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

FIXTURES = Path(__file__).parent / "fixtures"

settings.register_profile(
    "default", deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture
def fixture_bytes() -> FixtureReader:
    return FixtureReader()


class FixtureReader:
    def __call__(self, name: str) -> bytes:
        for folder in ("valid", "invalid"):
            path = FIXTURES / folder / name
            if path.exists():
                return path.read_bytes()
        raise FileNotFoundError(name)
