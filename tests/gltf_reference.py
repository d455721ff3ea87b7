"""An independent reader and sampler of glTF 2.0 animations, written from the specification
(§3.11 Animations and Appendix C, "Interpolation"), not from animsdl's exporter.

* GLB: a 12-byte header (``glTF``, version 2, length), then chunks (length, type, data): JSON
  first, then an optional BIN chunk that is buffer 0.
* Accessors of float (5126) or unsigned byte (5121) components, as the exporter writes;
  ``byteStride`` unset means tightly packed.
* ``KHR_animation_pointer`` (a channel whose target path is ``pointer``): a ``bool`` property
  reads an unsigned byte, 0 false and anything else true, and is sampled with ``STEP``;
  ``KHR_node_visibility``'s ``visible`` (default true) is such a property.
* ``KHR_animation_pointer`` on other properties: the pointer is a JSON Pointer (RFC 6901:
  ``/``-separated reference tokens, ``~1`` for ``/`` and ``~0`` for ``~``) into the glTF JSON;
  the animated value of a ``float`` property (a camera's ``perspective/yfov``, ``znear``,
  ``zfar``; a ``KHR_lights_punctual`` light's ``intensity``, ``spot/innerConeAngle``,
  ``spot/outerConeAngle``) is a SCALAR float output sampled like any other, the property as
  written (or the schema's default) where no channel animates it.
* Interpolation, for a time ``t`` between keys ``t_k`` and ``t_{k+1}``, ``t_d = t_{k+1} - t_k``,
  ``s = (t - t_k) / t_d``:
  * STEP: ``v_k``;
  * LINEAR: ``(1 - s)·v_k + s·v_{k+1}``, for rotations ``slerp(v_k, v_{k+1}, s)``, taking the
    shorter path (the spec's reference slerp negates ``v_{k+1}`` when the dot product is
    negative);
  * CUBICSPLINE: the output holds ``(a_k, v_k, b_k)`` per key (in-tangent, value, out-tangent)
    and ``p(s) = (2s³ - 3s² + 1)·v_k + t_d·(s³ - 2s² + s)·b_k + (-2s³ + 3s²)·v_{k+1} +
    t_d·(s³ - s²)·a_{k+1}``; a rotation is normalised after.
  * Before the first key the first value holds, after the last the last.
"""

from __future__ import annotations

import base64
import json
import struct
from dataclasses import dataclass, field
from typing import Any

import numpy as np

_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


@dataclass
class Gltf:
    document: dict[str, Any]
    buffers: list[bytes]
    _read: dict[int, np.ndarray] = field(default_factory=dict)

    def accessor(self, index: int) -> np.ndarray:
        if index not in self._read:
            self._read[index] = self._accessor(index)
        return self._read[index]

    def _accessor(self, index: int) -> np.ndarray:
        accessor = self.document["accessors"][index]
        kind = {5126: "<f4", 5121: "u1"}[accessor["componentType"]]
        view = self.document["bufferViews"][accessor["bufferView"]]
        width = _COMPONENTS[accessor["type"]]
        data = self.buffers[view["buffer"]]
        start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
        assert "byteStride" not in view
        array = np.frombuffer(data, dtype=kind, count=accessor["count"] * width, offset=start)
        return array.reshape(accessor["count"], width).astype(np.float64)


def load(data: bytes) -> Gltf:
    """A ``.glb`` or ``.gltf`` (data URIs only) file."""
    if data[:4] == b"glTF":
        _, version, length = struct.unpack_from("<4sII", data)
        assert version == 2 and length == len(data)
        offset = 12
        document: dict[str, Any] | None = None
        binary = b""
        while offset < length:
            size, kind = struct.unpack_from("<II", data, offset)
            body = data[offset + 8 : offset + 8 + size]
            if kind == 0x4E4F534A:
                document = json.loads(body)
            elif kind == 0x004E4942:
                binary = body
            offset += 8 + size
        assert document is not None
    else:
        document = json.loads(data)
        binary = b""
    buffers = []
    for buffer in document.get("buffers", []):
        uri = buffer.get("uri")
        if uri is None:
            buffers.append(binary)
        else:
            assert uri.startswith("data:")
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
    return Gltf(document, buffers)


def _slerp(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
    dot = float(np.dot(a, b))
    if dot < 0:
        b, dot = -b, -dot
    if dot > 1 - 1e-12:
        result = (1 - s) * a + s * b
    else:
        theta = np.arccos(min(dot, 1.0))
        result = (np.sin((1 - s) * theta) * a + np.sin(s * theta) * b) / np.sin(theta)
    return result / np.linalg.norm(result)


def sample(gltf: Gltf, sampler: dict[str, Any], path: str, t: float) -> np.ndarray:
    """The sampler's value at time ``t`` (seconds)."""
    times = gltf.accessor(sampler["input"])[:, 0]
    output = gltf.accessor(sampler["output"])
    kind = sampler.get("interpolation", "LINEAR")
    cubic = kind == "CUBICSPLINE"
    values = output[1::3] if cubic else output
    if t <= times[0]:
        return values[0].copy()
    if t >= times[-1]:
        return values[-1].copy()
    k = int(np.searchsorted(times, t, side="right") - 1)
    t_d = times[k + 1] - times[k]
    s = (t - times[k]) / t_d
    if kind == "STEP":
        return values[k].copy()
    if kind == "LINEAR":
        if path == "rotation":
            return _slerp(values[k], values[k + 1], s)
        return (1 - s) * values[k] + s * values[k + 1]
    a_next = output[3 * (k + 1)]
    b_k = output[3 * k + 2]
    p = (
        (2 * s**3 - 3 * s**2 + 1) * values[k]
        + t_d * (s**3 - 2 * s**2 + s) * b_k
        + (-2 * s**3 + 3 * s**2) * values[k + 1]
        + t_d * (s**3 - s**2) * a_next
    )
    if path == "rotation":
        p = p / np.linalg.norm(p)
    return p


def node_trs(gltf: Gltf, animation: int, node: int, t: float) -> dict[str, np.ndarray]:
    """The node's translation, rotation (x, y, z, w) and scale at time ``t`` (seconds): the
    animated ones from the animation, the others the node's own."""
    own = gltf.document["nodes"][node]
    trs = {
        "translation": np.array(own.get("translation", [0.0, 0.0, 0.0]), dtype=np.float64),
        "rotation": np.array(own.get("rotation", [0.0, 0.0, 0.0, 1.0]), dtype=np.float64),
        "scale": np.array(own.get("scale", [1.0, 1.0, 1.0]), dtype=np.float64),
    }
    anim = gltf.document["animations"][animation]
    for channel in anim["channels"]:
        target = channel["target"]
        if target.get("node") == node and target["path"] in trs:
            trs[target["path"]] = sample(gltf, anim["samplers"][channel["sampler"]], target["path"], t)
    return trs


def node_visible(gltf: Gltf, animation: int, node: int, t: float) -> bool:
    """Whether the node is visible at time ``t`` (seconds): its ``KHR_node_visibility`` as
    animated through ``KHR_animation_pointer``, else as it is."""
    own = gltf.document["nodes"][node].get("extensions", {}).get("KHR_node_visibility", {})
    visible = bool(own.get("visible", True))
    anim = gltf.document["animations"][animation]
    wanted = f"/nodes/{node}/extensions/KHR_node_visibility/visible"
    for channel in anim["channels"]:
        target = channel["target"]
        if target["path"] == "pointer" and target["extensions"]["KHR_animation_pointer"]["pointer"] == wanted:
            sampler = anim["samplers"][channel["sampler"]]
            assert sampler["interpolation"] == "STEP"
            visible = bool(sample(gltf, sampler, "pointer", t)[0] != 0)
    return visible


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """The 3x3 rotation matrix of a unit quaternion (x, y, z, w) (glTF §3.5.3)."""
    x, y, z, w = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


#: Schema defaults of the float properties this reader follows, by the pointer's last tokens.
_DEFAULTS = {
    ("lights", "intensity"): 1.0,
    ("spot", "innerConeAngle"): 0.0,
    ("spot", "outerConeAngle"): np.pi / 4,
}


def _tokens(pointer: str) -> list[str]:
    assert pointer.startswith("/")
    return [t.replace("~1", "/").replace("~0", "~") for t in pointer[1:].split("/")]


def resolve(gltf: Gltf, pointer: str) -> float | None:
    """The value the JSON Pointer names in the document (None where it names nothing)."""
    here: Any = gltf.document
    tokens = _tokens(pointer)
    for token in tokens:
        if isinstance(here, list):
            if not (token.isdigit() and int(token) < len(here)):
                return None
            here = here[int(token)]
        elif isinstance(here, dict) and token in here:
            here = here[token]
        else:
            key = (tokens[-3], tokens[-1]) if tokens[-2].isdigit() else (tokens[-2], tokens[-1])
            return _DEFAULTS.get(key)
    return float(here)


def pointer_value(gltf: Gltf, animation: int, pointer: str, t: float) -> float | None:
    """The float property at ``pointer`` at time ``t`` (seconds): as animated through
    ``KHR_animation_pointer`` (the last channel that targets it), else as the document has it."""
    value = resolve(gltf, pointer)
    anim = gltf.document["animations"][animation]
    for channel in anim["channels"]:
        target = channel["target"]
        if target["path"] != "pointer":
            continue
        if target["extensions"]["KHR_animation_pointer"]["pointer"] == pointer:
            value = float(sample(gltf, anim["samplers"][channel["sampler"]], "pointer", t)[0])
    return value
