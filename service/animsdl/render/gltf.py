"""glTF 2.0 files of an exported animation: JSON (``.gltf``, the buffer as a data URI) or the
binary container (``.glb``), standing alone or added to an existing model (``--onto``).

Standing alone, the file holds one node per scene node of the plan (named as in the SDL file,
``extras.sdl_node`` its node id, children in order), one scene of the top nodes, and one
animation with a sampler per node and property (``exporting.samplers``); a visibility sampler
targets ``/nodes/N/extensions/KHR_node_visibility/visible`` through ``KHR_animation_pointer``
(both listed in ``extensionsUsed``, not required: a viewer without them plays the rest). A
camera's node holds its perspective camera (``camera``), a light's node its
``KHR_lights_punctual`` light, and their animated properties are channels whose target is the
property's JSON pointer (``KHR_animation_pointer``). Onto a model, the
model is kept as it is (meshes, materials, its nodes and their order, its own animations, every
byte of its buffers) and only grows: new buffer views, accessors and one new animation whose
channels target the model's matched nodes. Its bytes go where the output format keeps bytes:
a GLB has one binary chunk, so the model's buffers are laid one after the other in it (a GLB
model's one buffer stays where it was) and the animation's after them, the model's buffer views
moved with their buffers; a ``.gltf`` keeps the model's buffers (a GLB model's binary buffer
becomes a data URI) and adds one data-URI buffer for the animation.

Every accessor has its own buffer view, 4-byte aligned; an input accessor has ``min`` and
``max`` (the format requires them). ``read_model`` reads a model and refuses what it cannot
keep whole (``ModelError``): an external buffer file (a request carries one file), a GLB whose
chunks do not add up.
"""

from __future__ import annotations

import base64
import json
import math
import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..sdl.exporting import LIGHTS, GltfAnimation, ModelTree, Rest, Sampler, SceneNode, SceneObject

__all__ = ["GLB_MAGIC", "Model", "ModelError", "gltf_bytes", "model_tree", "read_model", "rest_of"]

GLB_MAGIC = b"glTF"
_JSON_CHUNK = 0x4E4F534A
_BIN_CHUNK = 0x004E4942
_FLOAT = 5126
_BYTE = 5121
_POINTER = "KHR_animation_pointer"
_VISIBILITY = "KHR_node_visibility"
_DATA_URI = "data:application/octet-stream;base64,"
#: The model's arrays this export reads or adds to: each must be a list of objects.
_ARRAYS = ("nodes", "scenes", "buffers", "bufferViews", "accessors", "animations")
#: The one accessor type per column count.
_TYPES = {1: "SCALAR", 3: "VEC3", 4: "VEC4"}


class ModelError(ValueError):
    """The model is not a glTF file this export can add to (the message says why)."""


@dataclass(frozen=True, slots=True)
class Model:
    """A glTF model as read: its JSON and, for a GLB, its binary chunk."""

    gltf: dict[str, Any]
    binary: bytes | None

    @property
    def nodes(self) -> list[dict[str, Any]]:
        nodes = self.gltf.get("nodes", [])
        return nodes if isinstance(nodes, list) else []


def read_model(data: bytes) -> Model:
    """A ``.glb`` or ``.gltf`` model (told apart by the GLB magic); ``ModelError`` otherwise."""
    if data[:4] == GLB_MAGIC:
        gltf, binary = _read_glb(data)
    else:
        try:
            gltf = json.loads(data.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as error:
            raise ModelError(f"the model is neither a GLB file nor glTF JSON ({error})") from None
        except RecursionError:
            raise ModelError("the model's JSON is nested too deeply") from None
        binary = None
    if not isinstance(gltf, dict) or not isinstance(gltf.get("asset"), dict):
        raise ModelError("the model's JSON has no glTF asset object")
    if str(gltf["asset"].get("version", "")).split(".")[0] != "2":
        raise ModelError("the model is not glTF 2.0")
    for key in _ARRAYS:
        value = gltf.get(key, [])
        if not isinstance(value, list) or not all(isinstance(item, dict) for item in value):
            raise ModelError(f"the model's {key} are not a list of objects")
    buffers = gltf.get("buffers", [])
    for i, buffer in enumerate(buffers):
        if not isinstance(buffer, dict):
            raise ModelError(f"buffer {i} of the model is not an object")
        uri = buffer.get("uri")
        if uri is not None and not (isinstance(uri, str) and uri.startswith("data:")):
            raise ModelError(
                f"buffer {i} of the model is an external file ({uri!r}): give a GLB or an embedded glTF"
            )
        if uri is None and (i != 0 or binary is None):
            raise ModelError(f"buffer {i} of the model has no data")
    for i, view in enumerate(gltf.get("bufferViews", [])):
        if not (isinstance(view.get("buffer"), int) and 0 <= view["buffer"] < len(buffers)):
            raise ModelError(f"buffer view {i} of the model names no buffer")
        offset = view.get("byteOffset", 0)
        if not (isinstance(offset, int) and not isinstance(offset, bool) and offset >= 0):
            raise ModelError(f"buffer view {i} of the model has a byteOffset that is not a count of bytes")
    if binary is not None and buffers and buffers[0].get("uri") is None:
        length = buffers[0].get("byteLength")
        if not (isinstance(length, int) and length <= len(binary)):
            raise ModelError("the GLB's binary chunk is shorter than its buffer")
        # What the chunk holds past the buffer is padding: the animation goes after the buffer.
        binary = binary[:length]
    else:
        # A binary chunk no buffer refers to holds nothing of the model.
        binary = None
    return Model(gltf, binary)


def model_tree(model: Model) -> ModelTree:
    """The model's node names and children, and the nodes of its scene (``scene``, else the
    first); ``ModelError`` for children that are not node indices or a node with two parents."""
    nodes = model.nodes
    names = [n.get("name") if isinstance(n.get("name"), str) else None for n in nodes]
    children: list[list[int]] = []
    seen: set[int] = set()
    for i, node in enumerate(nodes):
        kids = node.get("children", [])
        if not isinstance(kids, list) or not all(isinstance(k, int) and 0 <= k < len(nodes) for k in kids):
            raise ModelError(f"node {i} of the model has children that are not node indices")
        if seen & set(kids) or len(set(kids)) != len(kids) or i in kids:
            raise ModelError(f"node {i} of the model shares a child with another node: not a tree")
        seen.update(kids)
        children.append(list(kids))
    scenes = model.gltf.get("scenes", [])
    chosen = model.gltf.get("scene", 0)
    roots: list[int] = []
    if isinstance(scenes, list) and isinstance(chosen, int) and 0 <= chosen < len(scenes):
        scene = scenes[chosen]
        listed = scene.get("nodes", []) if isinstance(scene, dict) else []
        if isinstance(listed, list):
            roots = [r for r in listed if isinstance(r, int) and 0 <= r < len(nodes)]
    if not roots:
        roots = [i for i in range(len(nodes)) if i not in seen]
    return ModelTree(names, children, roots)


def rest_of(model: Model, index: int) -> Rest | None:
    """The node's own translation, rotation and scale, or None when its transform is a matrix
    (glTF lets no animation target such a node)."""
    node = model.nodes[index]
    if "matrix" in node:
        return None

    def floats(key: str, default: tuple[float, ...]) -> tuple[float, ...]:
        value = node.get(key)
        if (
            isinstance(value, list)
            and len(value) == len(default)
            and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value
            )
        ):
            return tuple(float(v) for v in value)
        return default

    t = floats("translation", (0.0, 0.0, 0.0))
    r = floats("rotation", (0.0, 0.0, 0.0, 1.0))
    s = floats("scale", (1.0, 1.0, 1.0))
    if not any(r):
        r = (0.0, 0.0, 0.0, 1.0)
    return Rest((t[0], t[1], t[2]), (r[0], r[1], r[2], r[3]), (s[0], s[1], s[2]))


def _read_glb(data: bytes) -> tuple[Any, bytes | None]:
    if len(data) < 20:
        raise ModelError("the GLB file is shorter than its header")
    _, version, length = struct.unpack_from("<4sII", data, 0)
    if version != 2:
        raise ModelError(f"GLB version {version}: only version 2 is glTF 2.0")
    if length != len(data):
        raise ModelError(f"the GLB header says {length} bytes, the file has {len(data)}")
    offset = 12
    gltf: Any = None
    binary: bytes | None = None
    while offset < len(data):
        if offset + 8 > len(data):
            raise ModelError("a GLB chunk header runs past the end of the file")
        size, kind = struct.unpack_from("<II", data, offset)
        body = data[offset + 8 : offset + 8 + size]
        if len(body) != size:
            raise ModelError("a GLB chunk runs past the end of the file")
        if kind == _JSON_CHUNK and gltf is None:
            try:
                gltf = json.loads(body.decode("utf-8"))
            except (UnicodeDecodeError, json.JSONDecodeError) as error:
                raise ModelError(f"the GLB's JSON chunk is not JSON ({error})") from None
            except RecursionError:
                raise ModelError("the GLB's JSON is nested too deeply") from None
        elif kind == _BIN_CHUNK and binary is None:
            binary = bytes(body)
        offset += 8 + size + (-size % 4 if offset + 8 + size < len(data) else 0)
    if gltf is None:
        raise ModelError("the GLB file has no JSON chunk")
    return gltf, binary


class _Buffer:
    """Bytes of the animation, accessor by accessor, each 4-byte aligned."""

    def __init__(self, start: int) -> None:
        self.start = start
        self.data = bytearray()

    def add(self, array: np.ndarray) -> tuple[int, int]:
        """Little-endian 32-bit floats, or bytes for an array of bytes."""
        self.data.extend(b"\0" * (-(self.start + len(self.data)) % 4))
        offset = self.start + len(self.data)
        raw = np.ascontiguousarray(array, dtype="u1" if array.dtype == np.uint8 else "<f4").tobytes()
        self.data.extend(raw)
        return offset, len(raw)


def _finite(value: float) -> float:
    if not math.isfinite(value):
        raise ValueError(f"a value to write is not finite: {value}")
    return value


def _accessors(gltf: dict[str, Any], buffer: _Buffer, buffer_index: int, sampler: Sampler) -> tuple[int, int]:
    """The input and output accessors of one sampler (added to ``gltf``), by index."""
    views = gltf.setdefault("bufferViews", [])
    accessors = gltf.setdefault("accessors", [])

    def accessor(array: np.ndarray, columns: int, bounds: bool) -> int:
        offset, length = buffer.add(array)
        views.append({"buffer": buffer_index, "byteOffset": offset, "byteLength": length})
        entry: dict[str, Any] = {
            "bufferView": len(views) - 1,
            "componentType": _BYTE if array.dtype == np.uint8 else _FLOAT,
            "count": len(array),
            "type": _TYPES[columns],
        }
        if bounds:
            entry["min"] = [_finite(float(array.min()))]
            entry["max"] = [_finite(float(array.max()))]
        accessors.append(entry)
        return len(accessors) - 1

    values: np.ndarray = sampler.values
    if sampler.interpolation == "CUBICSPLINE":
        assert sampler.in_tangents is not None and sampler.out_tangents is not None
        values = np.stack((sampler.in_tangents, sampler.values, sampler.out_tangents), axis=1).reshape(
            -1, values.shape[1]
        )
    if not np.all(np.isfinite(values)):
        raise ValueError("a value to write is not finite")
    return accessor(sampler.seconds, 1, True), accessor(values, values.shape[1], False)


def _animation(
    gltf: dict[str, Any],
    buffer: _Buffer,
    buffer_index: int,
    animation: GltfAnimation,
    node_of: Mapping[int, int],
    name: str,
) -> None:
    samplers: list[dict[str, Any]] = []
    channels: list[dict[str, Any]] = []
    for sampler in animation.samplers:
        target = node_of.get(sampler.node)
        if target is None:
            continue
        source, output = _accessors(gltf, buffer, buffer_index, sampler)
        samplers.append({"input": source, "output": output, "interpolation": sampler.interpolation})
        if sampler.path == "visibility":
            _shown(gltf, target, bool(sampler.values[0, 0]))
            pointer = f"/nodes/{target}/extensions/{_VISIBILITY}/visible"
            goal: dict[str, Any] = {"path": "pointer", "extensions": {_POINTER: {"pointer": pointer}}}
        elif sampler.pointer is not None:
            _used(gltf, _POINTER)
            goal = {"path": "pointer", "extensions": {_POINTER: {"pointer": sampler.pointer}}}
        else:
            goal = {"node": target, "path": sampler.path}
        channels.append({"sampler": len(samplers) - 1, "target": goal})
    if channels:
        gltf.setdefault("animations", []).append({"name": name, "channels": channels, "samplers": samplers})


def _shown(gltf: dict[str, Any], node: int, visible: bool) -> None:
    """The node's ``KHR_node_visibility`` as at the start, and both extensions declared used."""
    extensions = gltf["nodes"][node].setdefault("extensions", {})
    if isinstance(extensions, dict):
        extensions.setdefault(_VISIBILITY, {"visible": visible})
    _used(gltf, _POINTER, _VISIBILITY)


def _used(gltf: dict[str, Any], *names: str) -> None:
    used = gltf.setdefault("extensionsUsed", [])
    if isinstance(used, list):
        used.extend(name for name in names if name not in used)


def _objects(gltf: dict[str, Any], objects: Sequence[SceneObject]) -> None:
    """The cameras and lights on their nodes, with their values at the range's start."""
    cameras: list[dict[str, Any]] = []
    lights: list[dict[str, Any]] = []
    for item in objects:
        node = gltf["nodes"][item.node]
        if item.kind == "camera":
            perspective = {key.split("/")[1]: _finite(v) for key, v in sorted(item.values.items())}
            cameras.append({"type": "perspective", "perspective": perspective})
            node["camera"] = item.index
            continue
        light: dict[str, Any] = {"type": item.type}
        for key, value in sorted(item.values.items()):
            if key.startswith("spot/"):
                light.setdefault("spot", {})[key.split("/")[1]] = _finite(value)
            else:
                light[key] = _finite(value)
        if item.type == "spot":
            light.setdefault("spot", {})
        lights.append(light)
        node.setdefault("extensions", {})[LIGHTS] = {"light": item.index}
    if cameras:
        gltf["cameras"] = cameras
    if lights:
        gltf.setdefault("extensions", {})[LIGHTS] = {"lights": lights}
        _used(gltf, LIGHTS)


def _nodes(nodes: Sequence[SceneNode]) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    for node in nodes:
        entry: dict[str, Any] = {}
        if node.name is not None:
            entry["name"] = node.name
        if node.children:
            entry["children"] = list(node.children)
        entry["extras"] = {"sdl_node": node.id, "sdl_item_type": node.item_type}
        out.append(entry)
    return out


def gltf_bytes(
    nodes: Sequence[SceneNode],
    animation: GltfAnimation,
    *,
    binary: bool,
    name: str,
    generator: str,
    model: Model | None = None,
    node_of: Mapping[int, int] | None = None,
) -> bytes:
    """The file (see the module): ``binary`` for a GLB. Onto ``model`` (whose JSON this changes:
    a model is read for one export), ``node_of`` maps a plan node to the model node its
    animation goes to (unmapped nodes' samplers are not written)."""
    if model is None:
        gltf: dict[str, Any] = {"asset": {"version": "2.0", "generator": generator}}
        if nodes:
            gltf["nodes"] = _nodes(nodes)
            gltf["scenes"] = [{"nodes": [i for i, n in enumerate(nodes) if n.parent is None]}]
            gltf["scene"] = 0
        _objects(gltf, animation.objects)
        node_of = {i: i for i in range(len(nodes))}
        buffers: list[dict[str, Any]] = []
        blobs: list[bytes] = []
    else:
        assert node_of is not None
        gltf = model.gltf
        buffers = gltf.get("buffers", [])
        blobs = _resolved(model)
    if binary:
        # One binary chunk: the model's buffers one after the other (a GLB holds no data URI
        # without a warning), its buffer views moved with them, then the animation.
        chunk, starts = _packed(blobs)
        for view in gltf.get("bufferViews", []):
            view["byteOffset"] = view.get("byteOffset", 0) + starts[view["buffer"]]
            view["buffer"] = 0
        buffer = _Buffer(len(chunk))
        _animation(gltf, buffer, 0, animation, node_of, name)
        chunk += bytes(buffer.data)
        first = {k: v for k, v in buffers[0].items() if k != "uri"} if len(buffers) == 1 else {}
        gltf["buffers"] = [{**first, "byteLength": len(chunk)}] if chunk else []
    else:
        buffer = _Buffer(0)
        _animation(gltf, buffer, len(blobs), animation, node_of, name)
        added = bytes(buffer.data)
        # A GLB model's binary buffer becomes a data URI; the others stay as they were.
        kept = [
            b if "uri" in b else {**b, "uri": _data_uri(blob)} for b, blob in zip(buffers, blobs, strict=True)
        ]
        gltf["buffers"] = kept + ([{"byteLength": len(added), "uri": _data_uri(added)}] if added else [])
        chunk = b""
    if not gltf["buffers"]:
        del gltf["buffers"]
    try:
        text = json.dumps(gltf, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode("utf-8")
    except (RecursionError, ValueError) as error:
        raise ModelError(f"the model's JSON cannot be written back ({error})") from None
    return _glb(text, chunk) if binary else text


def _data_uri(data: bytes) -> str:
    return _DATA_URI + base64.b64encode(data).decode("ascii")


def _resolved(model: Model) -> list[bytes]:
    """The bytes of every buffer of the model (``read_model`` checked where each is)."""
    blobs = []
    for i, buffer in enumerate(model.gltf.get("buffers", [])):
        uri = buffer.get("uri")
        if uri is None:
            assert model.binary is not None
            blobs.append(model.binary)
            continue
        head, _, payload = uri.partition(",")
        if not head.endswith(";base64"):
            raise ModelError(f"buffer {i} of the model is a data URI that is not base64")
        try:
            data = base64.b64decode(payload, validate=True)
        except ValueError:
            raise ModelError(f"buffer {i} of the model is a data URI that is not base64") from None
        length = buffer.get("byteLength")
        if not (isinstance(length, int) and 0 <= length <= len(data)):
            raise ModelError(f"buffer {i} of the model holds fewer bytes than its byteLength")
        blobs.append(data[:length])
    return blobs


def _packed(blobs: Sequence[bytes]) -> tuple[bytes, list[int]]:
    """The buffers one after the other, each starting on a multiple of 4 bytes (so every
    accessor stays aligned), and where each starts."""
    chunk = bytearray()
    starts = []
    for blob in blobs:
        chunk.extend(b"\0" * (-len(chunk) % 4))
        starts.append(len(chunk))
        chunk.extend(blob)
    return bytes(chunk), starts


def _glb(text: bytes, chunk: bytes) -> bytes:
    text += b" " * (-len(text) % 4)
    parts = [struct.pack("<II", len(text), _JSON_CHUNK), text]
    if chunk:
        chunk += b"\0" * (-len(chunk) % 4)
        parts += [struct.pack("<II", len(chunk), _BIN_CHUNK), chunk]
    body = b"".join(parts)
    return struct.pack("<4sII", GLB_MAGIC, 2, 12 + len(body)) + body
