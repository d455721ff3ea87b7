"""Which camera and light channels glTF has a property for, and in which units.

A ``Camera`` block becomes a glTF perspective camera on its node, a ``Light`` block a
``KHR_lights_punctual`` light on its node; their animated channels go out through
``KHR_animation_pointer`` where glTF has the same quantity (``docs/semantics.md`` "Export"):

* Camera ``Angle of View`` (degrees) is ``perspective/yfov`` (radians). Alias's pages at hand do
  not say which angle it measures and SDL carries no aspect ratio, so it is taken as the
  vertical angle, unconverted but for the unit **[choice]**.
* Camera ``Near Clipping Plane`` and ``Far Clipping Plane`` are ``znear`` and ``zfar`` (scene
  units, as they are).
* Light ``Intensity`` is ``intensity`` as it is (Alias's is a plain multiplier, glTF's is in
  candela for a point or spot light: the number is carried, no photometric unit is invented).
* Light ``Spread`` (the spot light's cone, the whole angle in degrees) is
  ``spot/outerConeAngle`` (the angle from the axis to the cone's edge, radians): half of it.

glTF bounds each of them (an angle of view in ``(0, 180)`` degrees, a near plane above 0, a far
plane beyond the near one, an intensity of at least 0, a cone of ``(0, 180]`` degrees): a channel
that leaves its bound anywhere on the check grid is left out with the reason (``out_of_bounds``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import FloatArray

__all__ = [
    "CAMERA_DEFAULTS",
    "PROPERTIES",
    "Property",
    "out_of_bounds",
]


@dataclass(frozen=True, slots=True)
class Property:
    """A glTF property that holds an item's channel: glTF value = channel value · ``factor``."""

    #: The property's path under its camera or light (``perspective/yfov``, ``spot/outerConeAngle``).
    path: str
    factor: float
    #: The channel's own bounds (None: unbounded on that side), and whether each side is open.
    low: float | None
    high: float | None
    low_open: bool
    high_open: bool
    #: How the bound reads in a reason.
    bound: str


#: By item type and canonical channel name.
PROPERTIES: dict[str, dict[str, Property]] = {
    "Camera": {
        "Angle of View": Property(
            "perspective/yfov", math.pi / 180, 0.0, 180.0, True, True, "between 0 and 180 degrees"
        ),
        "Near Clipping Plane": Property("perspective/znear", 1.0, 0.0, None, True, False, "above 0"),
        "Far Clipping Plane": Property(
            "perspective/zfar", 1.0, 0.0, None, True, False, "beyond the near clipping plane"
        ),
    },
    "Light": {
        "Intensity": Property("intensity", 1.0, 0.0, None, False, False, "at least 0"),
        "Spread": Property(
            "spot/outerConeAngle", math.pi / 360, 0.0, 180.0, True, False, "above 0 and at most 180 degrees"
        ),
    },
}
#: A camera's properties in glTF units where no channel gives them (glTF requires ``yfov`` and
#: ``znear``; ``zfar`` absent is an infinite projection) **[choice]**: 45 degrees, 0.1 units.
CAMERA_DEFAULTS = {"perspective/yfov": math.pi / 4, "perspective/znear": 0.1}


def out_of_bounds(
    prop: Property, times: FloatArray, values: FloatArray, near: FloatArray | None = None
) -> str | None:
    """Why the channel's values at ``times`` (the check grid) cannot go out (glTF's bound), or
    None. ``near`` is the near plane at the same times, for a far plane."""
    wrong = ~np.isfinite(values)
    if prop.low is not None:
        wrong |= values <= prop.low if prop.low_open else values < prop.low
    if prop.high is not None:
        wrong |= values >= prop.high if prop.high_open else values > prop.high
    if near is not None:
        wrong |= values <= near
    if not wrong.any():
        return None
    first = int(np.argmax(wrong))
    return f"glTF's {prop.path} must be {prop.bound}: it is {values[first]:g} at frame {times[first]:g}"
