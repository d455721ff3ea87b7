"""Structured logs: one JSON object per line, with the request id where there is one."""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any

__all__ = ["LOG_CONFIG", "JsonFormatter", "uvicorn_log_config"]

#: Attributes every LogRecord has; anything else given with ``extra=`` is written as a field.
_STANDARD = set(vars(logging.LogRecord("", 0, "", 0, "", None, None))) | {
    "message",
    "asctime",
    "taskName",
    "color_message",
}


class JsonFormatter(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        entry: dict[str, Any] = {
            "time": time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(record.created))
            + f".{int(record.msecs):03d}Z",
            "level": record.levelname.lower(),
            "logger": record.name,
            "message": record.getMessage(),
        }
        entry.update({k: v for k, v in vars(record).items() if k not in _STANDARD})
        if record.exc_info:
            entry["exception"] = self.formatException(record.exc_info)
        return json.dumps(entry, default=str)


#: uvicorn's logging config (also given to uvicorn's ``--log-config`` by the Dockerfile).
LOG_CONFIG = Path(__file__).with_name("logging.json")


def uvicorn_log_config() -> dict[str, Any]:
    """JSON lines for uvicorn's logs too; its access log is off (the app logs each request)."""
    config: dict[str, Any] = json.loads(LOG_CONFIG.read_text())
    return config
