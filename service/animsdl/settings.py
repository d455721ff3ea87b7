"""Configuration from ``ANIMSDL_*`` environment variables (service contract §3)."""

from __future__ import annotations

from functools import lru_cache
from typing import Literal

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from .operations import DEFAULT_LIMITS, Limits

__all__ = ["Settings", "get_settings"]

MIB = 1024 * 1024


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="ANIMSDL_", extra="ignore")

    max_body_bytes: int = Field(16 * MIB, ge=1, description="request body cap, checked while streaming")
    max_files: int = Field(500, ge=1, description="files per request or webhook batch")
    max_samples: int = Field(5_000_000, ge=1, description="times x channels per evaluation")
    max_depth: int = Field(1000, ge=1, le=100_000, description="brace and parenthesis nesting")
    max_diagnostics: int = Field(
        DEFAULT_LIMITS.max_diagnostics, ge=1, description="diagnostics listed per file"
    )
    max_report_diagnostics: int = Field(
        DEFAULT_LIMITS.max_report_diagnostics,
        ge=0,
        description="diagnostics listed per report, over all its files (the rest counted)",
    )
    webhook_secret: str | None = Field(None, description="shared secret of the CI webhook")
    cors_origins: str = Field("", description="comma-separated origins allowed by CORS")
    public_url: str | None = Field(
        None, description="where animsdl is served: base of the rule links in SARIF (none without it)"
    )
    cache_entries: int = Field(256, ge=0, description="files whose read results are kept (0: none)")
    cache_bytes: int = Field(
        256 * MIB, ge=0, description="bytes the kept results may hold, estimated (0: none kept)"
    )
    state_dir: str | None = Field(None, description="folder the workers share for webhook delivery ids")
    redis_url: str | None = Field(
        None, description="Redis that several hosts share for webhook delivery ids (over state_dir)"
    )
    redis_timeout: float = Field(
        2.0, gt=0, le=60, description="seconds to connect to Redis or wait for its answer"
    )
    kernels: Literal["compiled", "numpy"] = Field(
        "compiled",
        description="curve evaluation and bulk lists read by compiled loops warmed up at start (numba), or numpy alone",
    )
    cpu_threads: int = Field(2, ge=1, le=64, description="threads per worker for parsing and evaluation")
    inline_bytes: int = Field(
        8 * 1024,
        ge=0,
        le=64 * 1024,
        description="a validated body of at most this many bytes is read on the event loop, not in a CPU thread (0: never)",
    )
    max_request_seconds: float = Field(
        30.0, gt=0, description="longest a request may take, from its arrival to its answer's last byte"
    )
    body_timeout_seconds: float = Field(
        10.0, gt=0, description="longest wait for the next piece of a request body"
    )

    @property
    def limits(self) -> Limits:
        return Limits(
            max_depth=self.max_depth,
            max_diagnostics=self.max_diagnostics,
            max_report_diagnostics=self.max_report_diagnostics,
        )


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    return Settings()
