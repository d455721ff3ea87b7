"""Exporting the animation to another tool's format (service §2 ``export``): the plan of which
node gets which channel and how each goes out (``plan``), the tracks that carry a channel
exactly (``tracks``), rotations as quaternions (``rotation``), the camera and light properties
glTF has (``properties``) and glTF's samplers (``samplers``). The writers of the files
themselves are in ``animsdl.render``."""

from .onto import MATCH_MODES, Matching, ModelTree, NoRoot, match
from .plan import (
    CV_TYPES,
    TRANSFORM_CHANNELS,
    VISIBILITY,
    ChannelExport,
    ChannelTrack,
    ExportError,
    LeftOut,
    Plan,
    SceneNode,
    measure,
    plan,
    spline_report,
    visibility_keys,
)
from .properties import PROPERTIES
from .samplers import (
    DEFAULT_FPS,
    DEFAULT_ROTATION_TOLERANCE,
    LIGHTS,
    GltfAnimation,
    Rest,
    Sampler,
    SceneObject,
    gltf_animation,
)
from .tracks import Track

__all__ = [
    "CV_TYPES",
    "DEFAULT_FPS",
    "DEFAULT_ROTATION_TOLERANCE",
    "LIGHTS",
    "MATCH_MODES",
    "PROPERTIES",
    "TRANSFORM_CHANNELS",
    "VISIBILITY",
    "ChannelExport",
    "ChannelTrack",
    "ExportError",
    "GltfAnimation",
    "LeftOut",
    "Matching",
    "ModelTree",
    "NoRoot",
    "Plan",
    "Rest",
    "Sampler",
    "SceneNode",
    "SceneObject",
    "Track",
    "gltf_animation",
    "match",
    "measure",
    "plan",
    "spline_report",
    "visibility_keys",
]
