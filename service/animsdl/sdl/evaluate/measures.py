"""What a document reports about a file that the file does not say outright.

The document model carries each sound NURBS curve's arc length and the range that samples span
by default; both are evaluation, so they are measured here in the core and only copied into the
documents.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from ..model import Curve, Document
from .nurbs import Nurbs
from .paths import curve_lengths
from .ranges import default_range

__all__ = ["Measures", "measure"]


@dataclass(frozen=True, slots=True)
class Measures:
    #: Arc length over the domain of every sound NURBS curve declared in the file, by name.
    lengths: Mapping[str, float]
    #: ``(start, end)`` that samples span when no times are asked (service §1 Samples).
    default_range: tuple[float, float]


def measure(doc: Document) -> Measures:
    sound = [
        (name, Nurbs(d))
        for name, d in doc.declarations.items()
        if isinstance(d, Curve) and not d.errors and d.degree is not None
    ]
    lengths = curve_lengths([nurbs for _, nurbs in sound])
    return Measures(
        {name: length for (name, _), length in zip(sound, lengths, strict=True)}, default_range(doc)
    )
