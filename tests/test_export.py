"""``animsdl export`` and ``POST /v1/export``, checked by others' code: every glTF file by the
Khronos glTF-Validator (0 errors, 0 warnings), its animation sampled by an independent sampler
written from the glTF specification (``gltf_reference``), every USD file read back by usd-core
(validators, ``ComputeLocalToWorldTransform``), and the values compared with ``animsdl eval``'s
samples, on the corpus, the fixtures and random files."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest
from hypothesis import example, given, note, settings
from hypothesis import strategies as st
from pxr import Sdf, Usd, UsdGeom, UsdValidation

from animsdl import operations
from animsdl.cli import main
from animsdl.documents.export import ExportDocument
from animsdl.operations import ExportOptions, Reading, SampleRequest, Source
from animsdl.sdl.baking import check_times

from .conftest import FIXTURES
from .gltf_reference import Gltf, load, node_trs, node_visible, pointer_value, quaternion_matrix
from .node_tools import GltfValidator

CORPUS = Path("/work/shared/corpus")
CYLINDER = FIXTURES / "valid" / "cylinder.sdl"
CAMERA_LIGHT = FIXTURES / "valid" / "camera-light-export.sdl"
MODELS = FIXTURES / "export"
#: Slack for values read back from 32-bit floats (relative to the value, at least 1).
_FLOAT32 = 2e-6
_AXES = {"X": 0, "Y": 1, "Z": 2}
#: A camera's or a light's channel: its glTF property and the factor to glTF's unit (radians;
#: a spot light's Spread is its whole cone, glTF's outerConeAngle the half angle).
_PROPERTIES = {
    "Angle of View": ("perspective/yfov", np.pi / 180),
    "Near Clipping Plane": ("perspective/znear", 1.0),
    "Far Clipping Plane": ("perspective/zfar", 1.0),
    "Intensity": ("intensity", 1.0),
    "Spread": ("spot/outerConeAngle", np.pi / 360),
}


def _corpus() -> Iterator[Path]:
    """Every valid fixture and corpus file whose range fits glTF (frames from 0 on)."""
    files = sorted((FIXTURES / "valid").glob("*.sdl"))
    files += [p for p in sorted(CORPUS.glob("*.sdl")) if p.name != "ik-manual.sdl"] if CORPUS.exists() else []
    yield from files


def _export(text: str, name: str, options: ExportOptions, model: bytes | None = None) -> operations.Exporting:
    exporting = operations.export_source(Source(name, text.encode()), Reading(), options, model=model)
    assert exporting.content is not None and exporting.document is not None
    return exporting


def _samples(text: str, times: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
    """``animsdl eval``'s values at ``times``, by node id and channel."""
    sampling = operations.evaluate(
        Source("f.sdl", text.encode()), Reading(), SampleRequest(times=tuple(times))
    )
    document = json.loads("".join(sampling.json_chunks()))
    return {
        (c["node"], c["channel"]): np.array(c["values"], dtype=np.float64)
        for c in document["channels"]
        if c["values"] is not None
    }


def _rotation(degrees: np.ndarray) -> np.ndarray:
    """Alias's rotation, X first then Y then Z, from the elementary matrices."""
    x, y, z = np.radians(degrees)
    rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
    ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
    rz = np.array([[np.cos(z), -np.sin(z), 0], [np.sin(z), np.cos(z), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """Degrees of the rotation between two rotation matrices."""
    cosine = (np.trace(a.T @ b) - 1) / 2
    return float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))


def _rounding(times: np.ndarray, values: np.ndarray) -> float:
    """What 32-bit floats may move a value by: its own rounding, and the rounding of the times
    (a few 2^-24 of the time) at the channel's steepest slope on the grid."""
    steepest = float(np.max(np.abs(np.gradient(values, times)))) if len(times) > 1 else 0.0
    largest = max(1.0, float(np.max(np.abs(values))))
    return _FLOAT32 * largest + 4 * 2.0**-24 * max(1.0, float(np.max(np.abs(times)))) * steepest


def _grid(report: ExportDocument) -> np.ndarray:
    return check_times(report.start, report.end, report.step)


def _gltf_node(gltf: Gltf, report: ExportDocument, node: str) -> int:
    if report.onto is not None:
        return next(m.model_node for m in report.onto.matched if m.node == node)
    return next(i for i, n in enumerate(gltf.document["nodes"]) if n["extras"]["sdl_node"] == node)


def _check_gltf(text: str, data: bytes, report: ExportDocument, validator: GltfValidator) -> None:
    """Valid for the Khronos validator, and every exported channel, sampled by the reference
    sampler, within its reported error of ``animsdl eval``; the reported error within the
    tolerance (32-bit rounding where exact)."""
    issues = validator.validate(data, f"{report.path}.{report.to}")
    assert (issues["numErrors"], issues["numWarnings"]) == (0, 0), issues["messages"]
    if not report.channels:
        return
    gltf = load(data)
    times = _grid(report)
    expected = _samples(text, times)
    by_node: dict[str, list[Any]] = {}
    for channel in report.channels:
        by_node.setdefault(channel.node, []).append(channel)
    for node, channels in by_node.items():
        index = _gltf_node(gltf, report, node)
        own = gltf.document["nodes"][index]
        rest_rotation = quaternion_matrix(np.array(own.get("rotation", [0.0, 0.0, 0.0, 1.0])))
        played = [node_trs(gltf, len(gltf.document["animations"]) - 1, index, t / report.fps) for t in times]
        for channel in channels:
            values = expected[(node, channel.channel)]
            if channel.channel in _PROPERTIES:
                _check_property(gltf, own, channel, times, report.fps, values)
                continue
            if channel.channel == "Visibility":
                last = len(gltf.document["animations"]) - 1
                shown = np.array([node_visible(gltf, last, index, t / report.fps) for t in times])
                wrong = shown != (values != 0)
                assert channel.max_error == float(wrong.any()), channel
                assert channel.method == "sampled" or not wrong.any(), channel
                continue
            kind = channel.channel.split()[1]
            rounding = _rounding(times, values)
            if channel.method == "exact":
                assert channel.max_error <= rounding, channel
            elif channel.jumps == 0:
                # Within the tolerance, unless the sampling spent its budget of keys (ten per
                # check time, ten check times a frame: work in proportion to the range), past
                # which the report gives the error as it is (docs/semantics.md, "Export").
                budget = 10 * (10 * (report.end - report.start) + 1)
                assert channel.tolerance is not None, channel
                assert channel.max_error <= channel.tolerance + rounding or channel.keys >= budget, channel
            if kind == "Rotate":
                continue
            axis = _AXES[channel.channel[0]]
            path = "translation" if kind == "Translate" else "scale"
            got = np.array([trs[path][axis] for trs in played])
            slack = _rounding(times, values)
            assert np.all(np.abs(got - values) <= channel.max_error + slack), channel
        rotations = [c for c in channels if c.channel.endswith("Rotate")]
        if rotations:
            degrees = np.zeros((len(times), 3))
            animated = {c.channel[0] for c in rotations}
            if animated != {"X", "Y", "Z"}:
                # The node's own rotation keeps the unanimated components (onto a model).
                assert report.onto is not None or np.allclose(rest_rotation, np.eye(3))
            for c in rotations:
                degrees[:, _AXES[c.channel[0]]] = expected[(node, c.channel)]
            bound = rotations[0].max_error + 1e-4
            for k, trs in enumerate(played):
                want = _rotation(degrees[k])
                if report.onto is not None and animated != {"X", "Y", "Z"}:
                    continue  # the rest's Euler split is the exporter's; checked by the core tests
                assert _angle(quaternion_matrix(trs["rotation"]), want) <= bound, (node, times[k])


def _check_property(
    gltf: Gltf, node: dict[str, Any], channel: Any, times: np.ndarray, fps: float, values: np.ndarray
) -> None:
    """A camera's or a light's channel, read back through its ``KHR_animation_pointer``
    property on the node's camera or light, within its reported error of ``animsdl eval``."""
    prop, factor = _PROPERTIES[channel.channel]
    if "camera" in node:
        pointer = f"/cameras/{node['camera']}/{prop}"
    else:
        light = node["extensions"]["KHR_lights_punctual"]["light"]
        pointer = f"/extensions/KHR_lights_punctual/lights/{light}/{prop}"
    assert channel.target == pointer, channel
    last = len(gltf.document["animations"]) - 1
    got = np.array([pointer_value(gltf, last, pointer, t / fps) for t in times], dtype=np.float64) / factor
    rounding = _rounding(times, values)
    if channel.method == "exact":
        assert channel.max_error <= rounding, channel
    assert np.all(np.abs(got - values) <= channel.max_error + rounding), channel


def _expected_local(node: str, values: dict[tuple[str, str], np.ndarray], k: int) -> np.ndarray:
    def get(channel: str, default: float) -> float:
        found = values.get((node, channel))
        return default if found is None else float(found[k])

    t = [get(f"{a} Translate", 0.0) for a in "XYZ"]
    r = np.array([get(f"{a} Rotate", 0.0) for a in "XYZ"])
    s = [get(f"{a} Scale", 1.0) for a in "XYZ"]
    matrix = np.eye(4)
    matrix[:3, :3] = _rotation(r) @ np.diag(s)
    matrix[:3, 3] = t
    return matrix


def _check_usd(text: str, usda: str, report: ExportDocument) -> None:
    """The stage passes usd-core's validators; each op's spline, evaluated by usd-core, is
    within the channel's reported error of ``animsdl eval`` (1e-9 where exact), and every prim's
    ``ComputeLocalToWorldTransform`` is the product of the expected local transforms."""
    layer = Sdf.Layer.CreateAnonymous(".usda")
    assert layer.ImportFromString(usda)
    stage = Usd.Stage.Open(layer)
    registry = UsdValidation.ValidationRegistry()
    errors = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators()).Validate(stage)
    assert [e.GetMessage() for e in errors] == []
    assert stage.GetTimeCodesPerSecond() == report.fps and stage.GetFramesPerSecond() == report.fps
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (report.start, report.end)
    times = _grid(report)
    expected = _samples(text, times)
    prims = {
        p.GetCustomDataByKey("sdl_node"): p
        for p in stage.Traverse()
        if p.GetCustomDataByKey("sdl_node") is not None
    }
    ops = {"Translate": "translate", "Rotate": "rotate", "Scale": "scale"}
    bound_of: dict[str, float] = {}
    for channel in report.channels:
        values = expected[(channel.node, channel.channel)]
        if channel.channel == "Visibility":
            shown_attribute = prims[channel.node].GetAttribute("visibility")
            shown = np.array([shown_attribute.Get(float(t)) == UsdGeom.Tokens.inherited for t in times])
            assert channel.max_error == float(np.any(shown != (values != 0))), channel
            continue
        attribute = prims[channel.node].GetAttribute(
            f"xformOp:{ops[channel.channel.split()[1]]}{channel.channel[0]}"
        )
        got = np.array([attribute.Get(float(t)) for t in times])
        error = float(np.max(np.abs(got - values)))
        if channel.method == "exact":
            assert error <= 1e-9 * max(1.0, float(np.max(np.abs(values)))), channel
        elif channel.jumps:
            assert error <= channel.max_error + 1e-9, channel
        else:
            assert channel.tolerance is not None and error <= channel.tolerance * (1 + 1e-9) + 1e-12, channel
        weight = np.pi / 180 if channel.channel.endswith("Rotate") else 1.0
        bound_of[channel.node] = bound_of.get(channel.node, 0.0) + error * weight
    for node, prim in prims.items():
        chain = [node]
        while "." in chain[-1]:
            chain.append(chain[-1].rpartition(".")[0])
        chain.reverse()
        allowed = sum(bound_of.get(n, 0.0) for n in chain)
        for k, t in enumerate(times[:: max(1, len(times) // 25)]):
            world = np.eye(4)
            for link in chain:
                if link in prims:
                    world = world @ _expected_local(link, expected, k * max(1, len(times) // 25))
            got = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(float(t))).T
            scale = max(1.0, float(np.max(np.abs(world))))
            assert np.max(np.abs(got - world)) <= (1e-9 + 4 * allowed) * scale * len(chain), (node, t)


@pytest.mark.parametrize("path", list(_corpus()), ids=lambda p: p.name)
def test_the_corpus_exports_to_valid_gltf_glb_and_usd_that_agree_with_eval(
    path: Path, gltf_validator: GltfValidator
) -> None:
    text = path.read_text(encoding="utf-8-sig", errors="replace")
    source = Source(path.name, path.read_bytes())
    first = operations.export_source(source, Reading(on_disk=True), ExportOptions(to="usda"))
    if first.document is None:
        pytest.skip(f"{path.name} has errors")
    start = max(0.0, first.document.start)
    end = max(first.document.end, start)
    for to in ("glb", "gltf"):
        exporting = operations.export_source(
            Source(str(path), path.read_bytes()),
            Reading(on_disk=True),
            ExportOptions(to=to, start=start, end=end),
        )
        assert exporting.content is not None and exporting.document is not None
        _check_gltf(text, exporting.content, exporting.document, gltf_validator)
    assert first.content is not None
    _check_usd(text, first.content.decode(), first.document)


def test_the_cylinder_glb_follows_the_motion_path_at_frames_1_to_30(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], gltf_validator: GltfValidator
) -> None:
    out, report = tmp_path / "cylinder.glb", tmp_path / "report.json"
    assert main(["export", str(CYLINDER), "--to", "glb", "-o", str(out), "--report", str(report)]) == 0
    summary = capsys.readouterr().err
    assert "glb: 1 exact, 3 fitted, 1 sampled, 3 left out" in summary
    data = out.read_bytes()
    issues = gltf_validator.validate(data, "cylinder.glb")
    assert issues["numErrors"] == issues["numWarnings"] == issues["numInfos"] == 0
    gltf = load(data)
    document = ExportDocument.model_validate_json(report.read_text())
    frames = np.arange(1.0, 31.0)
    assert main(["eval", str(CYLINDER), "--times", ",".join(str(f) for f in frames)]) == 0
    samples = json.loads(capsys.readouterr().out)
    values = {(c["node"], c["channel"]): np.array(c["values"]) for c in samples["channels"] if c["values"]}
    cylinder = next(i for i, n in enumerate(gltf.document["nodes"]) if n.get("name") == "cylinder")
    tolerance = {c.channel: c.tolerance or 0.0 for c in document.channels if c.node == "0"}
    for k, frame in enumerate(frames):
        trs = node_trs(gltf, 0, cylinder, frame / 24)
        for axis, name in enumerate(("X Translate", "Y Translate", "Z Translate")):
            assert abs(trs["translation"][axis] - values[("0", name)][k]) <= tolerance[name] + 1e-6
        assert abs(trs["scale"][0] - values[("0", "X Scale")][k]) <= 1e-6
    left = {(x.node, x.channel) for x in document.left_out}
    assert left == {("0.2.0", "X Position"), ("0.2.0", "Y Position"), ("0.2.0", "Z Position")}
    names = [n.get("name") for n in gltf.document["nodes"]]
    assert names == ["cylinder", "cyl_body", None, None]
    assert gltf.document["nodes"][0]["children"] == [1, 2, 3]


def test_the_cylinder_usda_reads_back_with_the_same_values(tmp_path: Path) -> None:
    out, report = tmp_path / "cylinder.usda", tmp_path / "report.json"
    assert main(["export", str(CYLINDER), "--to", "usda", "-o", str(out), "--report", str(report)]) == 0
    document = ExportDocument.model_validate_json(report.read_text())
    _check_usd(CYLINDER.read_text(), out.read_text(), document)
    assert {c.target for c in document.channels} >= {
        "xformOp:translateX",
        "xformOp:rotateZ",
        "xformOp:scaleX",
    }


_VALUE = st.integers(-40, 40).map(lambda n: n / 4)
_TANGENTS = st.sampled_from(["TAN_SMOOTH", "TAN_LINEAR", "TAN_FLAT", "TAN_STEP", "TAN_FIXED"])
_ENDS = st.sampled_from(["CONSTANT", "LINEAR", "CYCLE", "OSCILLATE", "IDENTITY"])


@st.composite
def _curve(draw: st.DrawFn, name: str, warp: bool = False) -> str:
    count = draw(st.integers(1, 4))
    times = sorted(draw(st.sets(st.integers(0, 40), min_size=count, max_size=count)))
    rows = []
    for t in times:
        value = t / 2 + draw(st.integers(0, 3)) if warp else draw(_VALUE)
        slope = 0.5 if warp else draw(_VALUE)
        kind = "TAN_SMOOTH" if warp else draw(_TANGENTS)
        rows.append(f"pv({t / 2}, {value}, {kind}, (1, {slope}), {kind}, (1, {slope}))")
    pre, post = ("IDENTITY", "IDENTITY") if warp else (draw(_ENDS), draw(_ENDS))
    return f"parameter_curve {name} ( in = PRE_{pre}, out = POST_{post}, cvs = ( {', '.join(rows)} ) );\n"


@st.composite
def _scenes(draw: st.DrawFn) -> str:
    parts = ["DEFINITION\n"] + [draw(_curve(f"p{i}")) for i in range(3)] + [draw(_curve("w", warp=True))]
    cvs = ", ".join(f"cv(({draw(_VALUE)}, {draw(_VALUE)}, {draw(_VALUE)}), 1)" for _ in range(4))
    parts.append(f"curve c ( degree = 3, knots = (0, 0, 0, 1, 1, 1), cvs = ( {cvs} ) );\n")
    parts.append("motion_curve m ( c, in = PRE_CONSTANT, out = POST_CONSTANT );\nscalar k = 1.5;\n")
    actions = st.sampled_from(["p0", "p1", "p2", "p0 ( w )", "m [X] ( w )", "m [Y]", "k"])
    channels = [f"{axis} {kind}" for kind in ("Translate", "Rotate", "Scale") for axis in "XYZ"]
    channels.append("Visibility")

    def block(depth: int) -> str:
        chosen = draw(st.lists(st.sampled_from(channels), max_size=4, unique=True))
        body = " ".join(f'channel "{c}" ( {draw(actions)} );' for c in chosen)
        children = "".join(block(depth + 1) for _ in range(draw(st.integers(0, 2 if depth < 2 else 0))))
        kind = draw(st.sampled_from(["dag", "dag", "empty"])) if depth else "dag"
        if kind == "empty" and not children:
            return "{ }"
        return f'{{ type "Dag Node" ( n{depth}_{draw(st.integers(0, 99))} ); {body} {children} }}'

    parts.append(f"HIERARCHY\n{block(0)}\n")
    return "".join(parts)


#: Found by the test: a cycle's last vertex under a warp, a value the channel has at one time of
#: the check grid alone (the fit held it a stair long; now a seam, ``tracks.fitted_instants``).
_INSTANT_UNDER_A_WARP = (
    "DEFINITION\n"
    "parameter_curve p0 ( in = PRE_CONSTANT, out = POST_CYCLE, cvs = ( pv(0.0, 0.0, TAN_STEP, (1, 0.0), "
    "TAN_STEP, (1, 0.0)), pv(0.5, 0.25, TAN_SMOOTH, (1, 0.0), TAN_SMOOTH, (1, 0.0)) ) );\n"
    "parameter_curve w ( in = PRE_IDENTITY, out = POST_IDENTITY, cvs = ( pv(0.0, 0.0, TAN_SMOOTH, (1, 0.5), "
    "TAN_SMOOTH, (1, 0.5)) ) );\n"
    'HIERARCHY\n{ type "Dag Node" ( n0_0 ); channel "X Rotate" ( p0 ( w ) );  }\n'
)


@settings(max_examples=25, deadline=None)
@given(text=_scenes())
@example(text=_INSTANT_UNDER_A_WARP)
def test_random_files_export_to_valid_files_that_agree_with_eval(
    text: str, gltf_validator: GltfValidator
) -> None:
    note(text)
    options = {"start": 0.0, "end": 24.0}
    for to in ("glb", "gltf"):
        exporting = _export(text, "random.sdl", ExportOptions(to=to, **options))
        assert exporting.content is not None and exporting.document is not None
        _check_gltf(text, exporting.content, exporting.document, gltf_validator)
    usd = _export(text, "random.sdl", ExportOptions(to="usda", **options))
    assert usd.content is not None and usd.document is not None
    _check_usd(text, usd.content.decode(), usd.document)


def _without_animation(gltf: dict[str, Any], views: int, accessors: int, animations: int) -> dict[str, Any]:
    """Everything of the model's but the export's additions (which come after the model's own)."""
    kept = {k: v for k, v in gltf.items() if k not in ("buffers", "bufferViews", "accessors", "animations")}
    kept["accessors"] = gltf.get("accessors", [])[:accessors]
    kept["animations"] = gltf.get("animations", [])[:animations]
    kept["bufferViews"] = [
        {k: v for k, v in view.items() if k not in ("buffer", "byteOffset")}
        for view in gltf["bufferViews"][:views]
    ]
    return kept


@pytest.mark.parametrize("to", ["glb", "gltf"])
def test_a_camera_and_a_light_go_out_as_gltf_objects_with_their_properties_animated(
    to: str, gltf_validator: GltfValidator
) -> None:
    text = CAMERA_LIGHT.read_text()
    exporting = _export(text, "camera-light-export.sdl", ExportOptions(to=to))
    assert exporting.content is not None and exporting.document is not None
    report = exporting.document
    _check_gltf(text, exporting.content, report, gltf_validator)
    # The validator checks no pointer's target: its infos say so, and nothing else.
    issues = gltf_validator.validate(exporting.content, f"x.{to}")
    assert {m["code"] for m in issues["messages"]} == {"INCOMPLETE_EXTENSION_SUPPORT"}
    document = load(exporting.content).document
    assert {"KHR_animation_pointer", "KHR_lights_punctual"} <= set(document["extensionsUsed"])
    camera, light = document["nodes"][1], document["nodes"][2]
    assert document["cameras"][camera["camera"]]["type"] == "perspective"
    lights = document["extensions"]["KHR_lights_punctual"]["lights"]
    assert lights[light["extensions"]["KHR_lights_punctual"]["light"]]["type"] == "spot"
    targets = {c.channel: (c.target, c.interpolation, c.method) for c in report.channels if c.node != "0"}
    assert targets == {
        "Angle of View": ("/cameras/0/perspective/yfov", "CUBICSPLINE", "exact"),
        "Near Clipping Plane": ("/cameras/0/perspective/znear", "STEP", "exact"),
        "Far Clipping Plane": ("/cameras/0/perspective/zfar", "STEP", "exact"),
        "Intensity": ("/extensions/KHR_lights_punctual/lights/0/intensity", "CUBICSPLINE", "sampled"),
        "Spread": ("/extensions/KHR_lights_punctual/lights/0/spot/outerConeAngle", "CUBICSPLINE", "exact"),
    }
    assert [c.jumps for c in report.channels if c.channel == "Intensity"] == [1]
    assert [(x.node, x.channel) for x in report.left_out] == [("0.0", "F Stop"), ("0.1", "Penumbra")]


def test_usd_and_onto_a_model_list_the_camera_and_light_channels_as_left_out() -> None:
    text = CAMERA_LIGHT.read_text()
    wanted = ["Angle of View", "Near Clipping Plane", "Far Clipping Plane", "Intensity", "Spread"]
    usd = _export(text, "c.sdl", ExportOptions(to="usda")).document
    assert usd is not None
    assert [x.channel for x in usd.left_out if "writes no cameras" in x.reason] == wanted
    onto = _export(text, "c.sdl", ExportOptions(to="glb"), model=(MODELS / "model.glb").read_bytes())
    assert onto.document is not None and onto.content is not None
    assert [x.channel for x in onto.document.left_out if "adds no cameras" in x.reason] == wanted
    assert all(c.channel not in wanted for c in onto.document.channels)
    assert "cameras" not in load(onto.content).document


def _view_bytes(gltf: Gltf, count: int) -> list[bytes]:
    out = []
    for view in gltf.document["bufferViews"][:count]:
        data = gltf.buffers[view["buffer"]]
        start = view.get("byteOffset", 0)
        out.append(data[start : start + view["byteLength"]])
    return out


@pytest.mark.parametrize("model_name", ["model.glb", "model.gltf"])
@pytest.mark.parametrize("to", ["glb", "gltf"])
def test_onto_a_model_by_structure_keeps_the_model_and_animates_its_nodes(
    model_name: str, to: str, gltf_validator: GltfValidator
) -> None:
    model_bytes = (MODELS / model_name).read_bytes()
    model = load(model_bytes)
    text = CYLINDER.read_text()
    exporting = _export(text, "cylinder.sdl", ExportOptions(to=to), model=model_bytes)
    assert exporting.content is not None and exporting.document is not None
    report = exporting.document
    assert report.onto is not None
    assert [(m.node, m.model_node) for m in report.onto.matched] == [
        ("0", 0),
        ("0.0", 1),
        ("0.1", 2),
        ("0.2", 3),
    ]
    assert report.onto.untouched == [4] and report.onto.unmatched == []
    _check_gltf(text, exporting.content, report, gltf_validator)
    result = load(exporting.content)
    counts = (len(model.document["bufferViews"]), len(model.document["accessors"]), 0)
    assert _without_animation(result.document, *counts) == _without_animation(model.document, *counts)
    assert _view_bytes(result, counts[0]) == _view_bytes(model, counts[0])
    # The cylinder node keeps its own Y and Z scale (only X Scale is animated).
    trs = node_trs(result, 0, 0, 10 / 24)
    assert trs["scale"][1:].tolist() == [2.0, 3.0]


def test_onto_by_names_and_from_a_root_reports_what_found_no_node(gltf_validator: GltfValidator) -> None:
    model_bytes = (MODELS / "model.gltf").read_bytes()
    text = CYLINDER.read_text()
    named = _export(text, "cylinder.sdl", ExportOptions(to="glb", match="names"), model=model_bytes).document
    assert named is not None and named.onto is not None
    assert [(m.node, m.model_name) for m in named.onto.matched] == [("0", "cylinder"), ("0.0", "cyl_body")]
    assert [(u.node, u.reason) for u in named.onto.unmatched] == [
        ("0.1", "the block has no name to match"),
        ("0.2", "the block has no name to match"),
    ]
    rooted = _export(text, "cylinder.sdl", ExportOptions(to="glb", root="cyl_body"), model=model_bytes)
    assert rooted.document is not None and rooted.document.onto is not None
    onto = rooted.document.onto
    assert [(m.node, m.model_node) for m in onto.matched] == [("0", 1)]
    assert sorted(u.node for u in onto.unmatched) == ["0.0", "0.1", "0.2"]
    # The body's rotation channel found no node: listed as left out, not dropped.
    assert any(x.node == "0.0" and x.channel == "Z Rotate" for x in rooted.document.left_out)
    assert rooted.content is not None
    issues = gltf_validator.validate(rooted.content, "rooted.glb")
    assert (issues["numErrors"], issues["numWarnings"]) == (0, 0)


@pytest.mark.parametrize(
    ("model", "message"),
    [
        (b"not a model", "neither a GLB file nor glTF JSON"),
        (b'{"asset": {"version": "1.0"}}', "not glTF 2.0"),
        (
            b'{"asset": {"version": "2.0"}, "buffers": [{"uri": "mesh.bin", "byteLength": 4}]}',
            "external file",
        ),
        (b'{"asset": {"version": "2.0"}, "nodes": [{"children": [0]}]}', "not a tree"),
        (b'{"asset": {"version": "2.0"}, "bufferViews": 7}', "not a list of objects"),
        (b"glTF\x02\x00\x00\x00\x10\x00\x00\x00xxxx", "shorter than its header"),
        (b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
        (b'{"asset": {"version": "2.0"}}', "no node to apply"),
    ],
)
def test_a_model_that_cannot_take_the_animation_is_refused(model: bytes, message: str) -> None:
    with pytest.raises(operations.ExportError, match=message):
        operations.export_source(
            Source("c.sdl", CYLINDER.read_bytes()), Reading(), ExportOptions(to="glb"), model=model
        )


def test_a_model_node_with_a_matrix_or_an_odd_name_is_reported_not_animated() -> None:
    model = (
        b'{"asset": {"version": "2.0"}, "nodes": [{"name": 5, "matrix": "x", "children": [1]}, {"name": 7}]}'
    )
    exporting = _export(CYLINDER.read_text(), "c.sdl", ExportOptions(to="glb"), model=model)
    assert exporting.document is not None and exporting.document.onto is not None
    onto = exporting.document.onto
    assert [(m.node, m.model_node, m.model_name) for m in onto.matched] == [("0.0", 1, None)]
    assert ("0", "model node 0 has a matrix, which glTF lets no animation target") in [
        (u.node, u.reason) for u in onto.unmatched
    ]


def test_the_cli_refuses_a_file_with_errors_and_bad_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    broken = FIXTURES / "invalid" / "ik-manual.sdl"
    assert main(["export", str(broken), "--to", "glb", "-o", str(tmp_path / "x.glb")]) == 1
    assert "SDL201" in capsys.readouterr().err and not (tmp_path / "x.glb").exists()
    with pytest.raises(SystemExit) as stopped:
        main(["export", str(CYLINDER), "--to", "glb", "--start", "-3"])
    assert stopped.value.code == 2 and "start at time 0" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stopped:
        main(["export", str(CYLINDER), "--to", "usda", "--onto", str(MODELS / "model.glb")])
    assert stopped.value.code == 2


@pytest.mark.anyio
async def test_the_endpoint_answers_glb_gltf_usda_and_the_report(api: httpx.AsyncClient) -> None:
    body = CYLINDER.read_bytes()
    answer = await api.post("/v1/export", params={"filename": "cylinder.sdl"}, content=body)
    assert answer.status_code == 200 and answer.headers["content-type"] == "model/gltf-binary"
    assert answer.headers["content-disposition"] == 'attachment; filename="cylinder.glb"'
    assert answer.content[:4] == b"glTF"
    for to, media in (("gltf", "model/gltf+json"), ("usda", "model/vnd.usda")):
        answer = await api.post("/v1/export", params={"to": to}, content=body)
        assert answer.status_code == 200 and answer.headers["content-type"] == media
    report = await api.post("/v1/export", params={"format": "report"}, content=body)
    assert report.json()["summary"] == {"exact": 1, "fitted": 3, "sampled": 1, "left_out": 3}
    onto = await api.post(
        "/v1/export",
        params={"to": "glb", "format": "report"},
        files={"file": ("cylinder.sdl", body), "model": ("model.glb", (MODELS / "model.glb").read_bytes())},
    )
    assert onto.status_code == 200 and len(onto.json()["onto"]["matched"]) == 4


@pytest.mark.anyio
async def test_the_endpoint_refuses_with_problems_never_a_server_error(api: httpx.AsyncClient) -> None:
    body = CYLINDER.read_bytes()
    broken = await api.post("/v1/export", content=(FIXTURES / "invalid" / "ik-manual.sdl").read_bytes())
    assert broken.status_code == 422 and broken.json()["valid"] is False
    for params, files in (
        ({"to": "obj"}, None),
        ({"start": "-1"}, None),
        ({"fps": "0"}, None),
        ({"to": "usda"}, {"file": ("c.sdl", body), "model": ("m.glb", b"glTF")}),
        ({}, {"file": ("c.sdl", body), "model": ("m.glb", b"\x00" * 64)}),
        (
            {"root": "nobody"},
            {"file": ("c.sdl", body), "model": ("m.gltf", (MODELS / "model.gltf").read_bytes())},
        ),
    ):
        answer = await api.post("/v1/export", params=params, content=None if files else body, files=files)
        assert answer.status_code == 422, (params, answer.text)
        assert answer.headers["content-type"] == "application/problem+json"
    twice = await api.post("/v1/export", files=[("file", ("a.sdl", body)), ("file", ("b.sdl", body))])
    assert twice.status_code == 400
    no_file = await api.post("/v1/export", files={"model": ("m.glb", b"x")})
    assert no_file.status_code == 400


def test_openusd_is_imported_only_to_write_usd() -> None:
    """Importing OpenUSD's library takes a quarter of a second: a command or a server that
    writes no USD file never pays it."""
    import subprocess
    import sys

    script = (
        "import sys, animsdl.cli, animsdl.app; from animsdl import operations; "
        "print('pxr' in sys.modules); "
        "operations.export_source(operations.Source('c.sdl', open(sys.argv[1], 'rb').read()), "
        "operations.Reading(), operations.ExportOptions(to='usda')); "
        "print('pxr' in sys.modules)"
    )
    done = subprocess.run(
        [sys.executable, "-c", script, str(CYLINDER)], capture_output=True, text=True, check=True
    )
    assert done.stdout.split() == ["False", "True"]
