"""The core: reading Animation SDL (``syntax``), checking it (``checks``) and evaluating it
(``evaluate``), with the model, the diagnostic catalogue and the reading entry points here.

numpy only: nothing in the core knows about HTTP, JSON or pydantic (``make lint`` checks it).
"""

from __future__ import annotations

from .batch import Source, read_batch
from .catalogue import RULES, Rule, Severity
from .diagnostics import Diagnostic
from .reading import DEFAULT_LIMITS, Limits, Result, read

__all__ = [
    "DEFAULT_LIMITS",
    "RULES",
    "Diagnostic",
    "Limits",
    "Result",
    "Rule",
    "Severity",
    "Source",
    "read",
    "read_batch",
]
