"""The 3D preview in Chromium (``web/static/js/preview.js``): the cylinder exported by
``/v1/export`` as GLB, played with the vendored three.js; its markers move on the canvas as the
frame changes, play and pause drive the frame, and the table beside it holds the channels'
values at the frame as ``/v1/evaluate`` gives them. Every request stays on the server (the page
fixture's guard fails the test otherwise)."""

from __future__ import annotations

import hashlib
import math

import httpx
import pytest

from .conftest import FIXTURES
from .page_support import Page, accessible, browser, expect, page, server
from .test_page import STATIC

__all__ = ["browser", "page", "server"]

pytestmark = [pytest.mark.browser, pytest.mark.server]

CYLINDER = FIXTURES / "valid" / "cylinder.sdl"

#: The markers' colour (``MARKER_COLOUR`` in preview.js): the test finds them on the canvas by it.
_MARKER = (0xE0, 0x24, 0x5E)

#: Reads the canvas back (drawn with preserveDrawingBuffer) and returns the centre of the pixels
#: of the markers' colour, and how many there are: written here, not taken from preview.js.
_MARKER_CENTRE = """([r, g, b]) => {
  const canvas = document.querySelector(".preview canvas");
  const copy = document.createElement("canvas");
  copy.width = canvas.width; copy.height = canvas.height;
  const context = copy.getContext("2d");
  context.drawImage(canvas, 0, 0);
  const data = context.getImageData(0, 0, copy.width, copy.height).data;
  let x = 0, y = 0, n = 0;
  for (let i = 0; i < data.length; i += 4) {
    if (Math.abs(data[i] - r) < 8 && Math.abs(data[i + 1] - g) < 8 && Math.abs(data[i + 2] - b) < 8) {
      const p = i / 4; x += p % copy.width; y += Math.floor(p / copy.width); n += 1;
    }
  }
  return n ? [x / n, y / n, n] : [null, null, 0];
}"""


def _open_preview(page: Page) -> None:
    page.set_input_files("#files", str(CYLINDER))
    expect(page.locator("#status")).to_have_text("1 file checked, 0 invalid.")
    page.get_by_role("button", name="Show the 3D preview").click()
    expect(page.locator(".preview-status")).to_contain_text("Playing frames 1 to 30")


def _at(page: Page, frame: int) -> tuple[float, float, int]:
    page.get_by_label("Preview frame", exact=True).fill(str(frame))
    expect(page.locator(".preview")).to_have_attribute("data-frame", str(frame))
    x, y, count = page.evaluate(_MARKER_CENTRE, list(_MARKER))
    return x, y, count


def test_the_cylinder_moves_on_screen_as_the_frame_changes(page: Page) -> None:
    _open_preview(page)
    positions = [_at(page, frame) for frame in (1, 15, 30)]
    assert all(count > 20 for _, _, count in positions), positions  # markers drawn at each frame
    (x1, y1, _), (x15, y15, _), (x30, y30, _) = positions
    assert math.hypot(x30 - x1, y30 - y1) > 20, positions
    assert math.hypot(x15 - x1, y15 - y1) > 5, positions
    assert _at(page, 1)[:2] == (x1, y1)  # the same frame draws the same picture
    accessible(page, "the 3D preview")


def test_the_table_holds_the_values_evaluate_gives_at_the_frame(page: Page, server: str) -> None:
    _open_preview(page)
    _at(page, 17)
    table = page.locator(".preview-panel .frame-values")
    expect(table.locator("caption")).to_have_text("Channel values at frame 17")
    samples = httpx.post(
        f"{server}/v1/evaluate?times=17",
        content=CYLINDER.read_bytes(),
        headers={"content-type": "text/plain"},
    ).json()
    cells = table.locator("tbody td.number")
    expect(cells).to_have_count(len(samples["channels"]))
    for cell, channel in zip(cells.all_inner_texts(), samples["channels"], strict=True):
        if channel["values"] is None:
            assert cell == "not evaluated"
        else:  # shown to ten significant digits
            assert math.isclose(float(cell), channel["values"][0], rel_tol=1e-9, abs_tol=1e-12), (
                cell,
                channel,
            )


def test_play_advances_the_frame_and_pause_holds_it(page: Page) -> None:
    _open_preview(page)
    preview = page.locator(".preview")
    play = page.get_by_role("button", name="Play")
    play.click()
    page.wait_for_function("() => Number(document.querySelector('.preview').dataset.frame) > 2")
    page.get_by_role("button", name="Pause").click()
    held = preview.get_attribute("data-frame")
    page.wait_for_timeout(300)
    assert preview.get_attribute("data-frame") == held


def test_three_is_vendored_with_its_licence_and_checksums() -> None:
    folder = STATIC / "vendor" / "three"
    note = (folder / "README.md").read_text()
    for name in (
        "build/three.core.js",
        "build/three.module.js",
        "examples/jsm/loaders/GLTFLoader.js",
        "examples/jsm/utils/BufferGeometryUtils.js",
        "examples/jsm/utils/SkeletonUtils.js",
        "examples/jsm/controls/OrbitControls.js",
    ):
        assert f"{hashlib.sha256((folder / name).read_bytes()).hexdigest()}  {name}" in note, name
    assert "MIT" in (folder / "LICENSE").read_text()
