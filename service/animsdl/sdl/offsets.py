"""Spans: where in the text a thing was read, as character offsets packed in one ``int``.

Every declaration, channel, node and diagnostic's subject carries spans; the parser makes dozens
a statement. A leaf of the core, so that every part can import it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NewType

import numpy as np
import numpy.typing as npt

__all__ = ["Span", "make_span", "make_spans", "span_bounds", "span_end", "span_start"]

#: Character offsets ``[start, end)`` in the document's text, packed in one plain ``int``: the
#: start in the high bits, the end in the low 32 (``make_span``, ``span_start``, ``span_end``).
#:
#: Every declaration, channel and node holds a few spans, and a file of one broken declaration a
#: line (a million of them in 16 MiB) is what the service's memory bound is measured on. A pair
#: of offsets in an object of its own costs over 100 bytes (three objects); an instance of an
#: ``int`` subclass, even with ``__slots__ = ()``, is tracked by the garbage collector: 64 bytes
#: where a plain int takes 32 (a span starting in the first 256 MiB has two 30-bit digits). So
#: a span is a plain int, a ``NewType`` for the type checker only: equal to a span of the same
#: offsets, immutable, hashable, and (beware) false for the span ``(0, 0)``: test an optional
#: span with ``is not None``, never by its truth.
Span = NewType("Span", int)

#: Bits of a span's end offset: files up to 4 GiB (the service takes 16 MiB).
_OFFSET_BITS = 32
_OFFSET_MASK = (1 << _OFFSET_BITS) - 1


def make_span(start: int, end: int) -> Span:
    """The span ``[start, end)``; offsets beyond 4 GiB raise ``ValueError``. (The packed int is
    returned as it is: calling ``Span`` on it is a Python call, a third of the cost, and the
    parser makes dozens of spans a statement.)"""
    if end >> _OFFSET_BITS:
        raise ValueError(f"offset {end} is beyond what a span holds (files up to 4 GiB)")
    return (start << _OFFSET_BITS) | end  # type: ignore[return-value]


def make_spans(starts: npt.NDArray[np.int64], ends: npt.NDArray[np.int64]) -> npt.NDArray[np.uint64]:
    """``make_span`` of many, packed as an array (``span_bounds`` unpacks them); offsets beyond
    4 GiB raise ``ValueError``."""
    if len(ends) and int(ends.max()) >> _OFFSET_BITS:
        raise ValueError(f"offset {int(ends.max())} is beyond what a span holds (files up to 4 GiB)")
    packed: npt.NDArray[np.uint64] = (starts.astype(np.uint64) << np.uint64(_OFFSET_BITS)) | ends.astype(
        np.uint64
    )
    return packed


def span_start(packed: Span) -> int:
    """The first offset of a span."""
    return packed >> _OFFSET_BITS


def span_end(packed: Span) -> int:
    """The offset just past a span."""
    return packed & _OFFSET_MASK


def span_bounds(spans: Sequence[Span]) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """The starts and the ends of many spans, as arrays."""
    packed = np.array(spans, dtype=np.uint64)
    return (packed >> np.uint64(_OFFSET_BITS)).astype(np.int64), (packed & np.uint64(_OFFSET_MASK)).astype(
        np.int64
    )
