"""``write_document`` (``sdl/writing/model.py``): SDL text from the core model alone reads back
to the same model and samples, and is already in the canonical layout."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings

from animsdl.sdl.batch import Source, read_batch
from animsdl.sdl.model import ActionRef, Body, Channel, Document, Extrapolation, ParameterCurve, Scalar
from animsdl.sdl.offsets import make_span
from animsdl.sdl.reading import Result, read
from animsdl.sdl.writing import format_text, write_document

from .conftest import FIXTURES
from .writing_support import model, samples, scenes, valid_fixtures


def assert_writes_back(before: Result) -> str:
    assert before.document is not None
    written = write_document(before.document)
    after = read(written, before.path)
    assert after.valid, [d.message for d in after.diagnostics]
    assert model(after, diagnostics=False) == model(before, diagnostics=False)
    assert samples(after) == samples(before)
    assert format_text(written) == written
    assert after.document is not None and write_document(after.document) == written
    return written


@pytest.mark.parametrize("name", valid_fixtures())
def test_every_valid_fixture_writes_back_to_its_model(name: str) -> None:
    assert_writes_back(read((FIXTURES / "valid" / name).read_bytes(), name))


@settings(max_examples=60)
@given(scenes())
def test_generated_scenes_write_back_to_their_model(text: str) -> None:
    assert_writes_back(read(text, "scene.sdl"))


def test_files_that_include_others_write_their_include_lines() -> None:
    root = FIXTURES / "valid" / "include-resolution"
    paths = ["scene.sdl", "lib/walk.sdl", "lib/constants.sdl"]
    results = read_batch([Source(p, (root / p).read_bytes()) for p in paths])
    written = [write_document(r.document) for r in results if r.document is not None]
    assert written[0].startswith('#include "lib/walk.sdl"\n\nDEFINITION\n')
    again = read_batch([Source(p, w.encode()) for p, w in zip(paths, written, strict=True)])
    for before, after in zip(results, again, strict=True):
        assert model(after, diagnostics=False) == model(before, diagnostics=False)
        assert samples(after) == samples(before)


def test_the_cylinder_is_written_as_alias_lays_it_out() -> None:
    written = assert_writes_back(read((FIXTURES / "valid" / "cylinder.sdl").read_bytes(), "cylinder.sdl"))
    assert written.splitlines()[:3] == [
        "DEFINITION",
        "curve curve#2 (degree = 3, knots = (0.0, 0.0, 0.0, 1.0, 1.0, 1.0), cvs = (",
        "    cv((0.0, 0.0, 0.0), 1.0),",
    ]
    assert '    { }\n    {\n        {\n            type "Surface CV" (2, 4);\n' in written


def test_a_model_made_in_code_numbers_read_back_bit_for_bit() -> None:
    """What ``bake`` does: a document with no source text, its spans all empty."""
    nowhere = make_span(0, 0)
    times = np.array([1.0, 2.0 / 3.0, 1e-300 + 5.0])
    times.sort()
    curve = ParameterCurve.from_columns(
        "baked.X_Translate",
        nowhere,
        nowhere,
        pre=Extrapolation.LINEAR,
        post=Extrapolation.CYCLE,
        times=times,
        values=np.array([0.1 + 0.2, -0.0, 1e308]),
        in_types=np.array([7, 7, 7], np.int8),
        out_types=np.array([7, 7, 7], np.int8),
        in_tangents=np.array([[-1.0, -1 / 3], [-1.0, 0.0], [-1.0, 5e-324]]),
        out_tangents=np.array([[1.0, 1 / 3], [1.0, 0.0], [1.0, 2.0**-1074]]),
    )
    doc = Document("", {curve.name: curve, "k": Scalar("k", nowhere, nowhere, value=1 / 7)})
    row = doc.hierarchy.open(0)
    doc.hierarchy.bodies[row] = Body(
        "0",
        item_type="Dag Node",
        item_type_written='Dag "Node"',
        arguments=["box"],
        channels=[
            Channel("X Translate", "X Translate", nowhere, nowhere, ActionRef(curve.name, nowhere)),
            Channel("Y Translate", "Y\\Translate", nowhere, nowhere, ActionRef("k", nowhere)),
        ],
    )
    doc.hierarchy.close(1)
    written = write_document(doc)
    back = read(written).document
    assert back is not None
    (read_curve, scalar) = back.declarations.values()
    assert isinstance(read_curve, ParameterCurve) and isinstance(scalar, Scalar)
    for field in ("times", "values", "in_tangents", "out_tangents"):
        assert getattr(read_curve, field).tobytes() == getattr(curve, field).tobytes()
    assert (read_curve.pre, read_curve.post, scalar.value) == (
        Extrapolation.LINEAR,
        Extrapolation.CYCLE,
        1 / 7,
    )
    (node,) = back.nodes()
    assert node.item_type_written == 'Dag "Node"'
    assert [c.written for c in node.channels] == ["X Translate", "Y\\Translate"]
    assert format_text(written, back) == written
