"""Animatable item types, their type-statement arguments and their channels (reference §5, §6).

The Dag Node and CV/vertex lists are the whole set Alias animates (an unknown name is an error);
the others come from ``channel_names`` and are only as complete as the documentation found.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

from .channel_names import (
    CAMERA_ALIASES,
    CAMERA_CHANNELS,
    ENVIRONMENT_CHANNELS,
    LIGHT_ALIASES,
    LIGHT_CHANNELS,
    SHADER_CHANNELS,
    TEXTURE_CHANNELS,
)

__all__ = ["DAG_CHANNELS", "IK_SOLVERS", "ITEM_TYPES", "ItemType", "channel_key", "find_item_type"]

DAG_CHANNELS = (
    "X Translate",
    "Y Translate",
    "Z Translate",
    "X Rotate",
    "Y Rotate",
    "Z Rotate",
    "X Scale",
    "Y Scale",
    "Z Scale",
    "Visibility",
)
_CV_CHANNELS = ("X Position", "Y Position", "Z Position", "Weight")
_VERTEX_CHANNELS = ("X Position", "Y Position", "Z Position")


@dataclass(frozen=True, slots=True)
class ItemType:
    name: str
    channels: tuple[str, ...]
    #: True when ``channels`` is the whole set (an unknown channel is an error, else a warning).
    complete: bool
    #: Accepted argument counts, and whether they are indices (integers >= 0) or a name.
    counts: tuple[int, ...]
    indices: bool
    arguments: str
    #: Other documented spellings, each with the channel it names: ``("aov", "Angle of View")``.
    aliases: tuple[tuple[str, str], ...] = ()

    def check_arguments(self, arguments: Sequence[str | float]) -> bool:
        """Whether the arguments fit. An index whose value is unknown (NaN: an invalid number,
        already reported) is not judged again; an infinite one is not an integer."""
        if len(arguments) not in self.counts:
            return False
        for a in arguments:  # a loop, not ``all``: a type statement has at most two arguments
            if self.indices:
                if not isinstance(a, float) or not (math.isnan(a) or _is_index(a)):
                    return False
            elif not isinstance(a, str):
                return False
        return True

    def channel(self, written: str) -> str | None:
        """The canonical spelling of a channel name, or None when the type lacks it."""
        return _CANONICAL[self.name].get(channel_key(written))


def _is_index(value: float) -> bool:
    return math.isfinite(value) and value >= 0 and value == int(value)


@functools.lru_cache(maxsize=4096)
def channel_key(name: str) -> str:
    """Channel names match case-insensitively, with spaces or underscores: ``Z_Rotate``.

    Remembered: a file names a handful of channels and types thousands of times each, and each
    is matched twice (its type's channels, then duplicates)."""
    return " ".join(name.replace("_", " ").lower().split())


ITEM_TYPES: tuple[ItemType, ...] = (
    ItemType("Dag Node", DAG_CHANNELS, True, (0, 1), False, "an optional name"),
    ItemType("Surface CV", _CV_CHANNELS, True, (2,), True, "two indices u, v (integers >= 0)"),
    ItemType(
        "Curve CV",
        _CV_CHANNELS,
        True,
        (1, 2),
        True,
        "a CV index, or a curve and a CV index (integers >= 0)",
    ),
    ItemType("Polyset Vertex", _VERTEX_CHANNELS, True, (1,), True, "a vertex index (integer >= 0)"),
    ItemType("Camera", CAMERA_CHANNELS, False, (0,), False, "no arguments", CAMERA_ALIASES),
    ItemType("Light", LIGHT_CHANNELS, False, (0,), False, "no arguments", LIGHT_ALIASES),
    ItemType("Shader", SHADER_CHANNELS, False, (0,), False, "no arguments"),
    ItemType("Texture", TEXTURE_CHANNELS, False, (0,), False, "no arguments"),
    ItemType("Environment", ENVIRONMENT_CHANNELS, False, (0,), False, "no arguments"),
)

_BY_KEY = {channel_key(t.name): t for t in ITEM_TYPES}
#: Per item type, every accepted spelling's key to its canonical name; aliases never shadow a
#: channel's own name.
_CANONICAL = {
    t.name: {channel_key(a): c for a, c in t.aliases} | {channel_key(c): c for c in t.channels}
    for t in ITEM_TYPES
}

#: IK solver names, matched like item types.
IK_SOLVERS = ("single chain", "multi chain", "spline")


def find_item_type(written: str) -> ItemType | None:
    """Item types are matched case-insensitively (and with any spacing)."""
    return _BY_KEY.get(channel_key(written))
