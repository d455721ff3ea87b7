"""Reading the plots in Chromium: the value under the cursor from the mouse and from the
keyboard, axes labelled with their units, the frame scrubber's table of every channel, the tree
linked to the plots, and the range fields checked with messages (Enter plots again).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from .conftest import FIXTURES
from .page_support import Page, accessible, browser, expect, page, server

__all__ = ["browser", "page", "server"]

pytestmark = [pytest.mark.browser, pytest.mark.server]

CYLINDER = FIXTURES / "valid" / "cylinder.sdl"


def _cylinder(page: Page) -> None:
    page.set_input_files("#files", str(CYLINDER))
    expect(page.locator("#status")).to_have_text("1 file checked, 0 invalid.")


def test_the_keyboard_moves_a_cursor_that_reads_the_value(page: Page) -> None:
    _cylinder(page)
    plot = page.locator(".plot[data-channel='X Scale']")
    plot.scroll_into_view_if_needed()
    expect(plot.locator("canvas")).to_have_count(1)
    plot.focus()
    readout = plot.locator(".readout")
    page.keyboard.press("Home")
    expect(readout).to_have_text("frame 1: value 1, vertex 1")
    page.keyboard.press("End")
    expect(readout).to_have_text("frame 30: value 4, vertex 4")
    page.keyboard.press("ArrowLeft")
    expect(readout).to_have_text("frame 29.9516: value 3.99997")
    page.keyboard.press("PageDown")
    expect(readout).to_contain_text("frame 29.4674: value")
    accessible(page, "a plot read from the keyboard")


def test_the_first_plots_are_asked_for_before_the_whole_model(page: Page) -> None:
    """The model first comes without its vertices; the plots' samples are asked for on it, and
    the whole model (the vertex marks) after them."""
    asked: list[str] = []
    page.on("request", lambda request: asked.append(request.url.split("/v1/")[-1]))
    _cylinder(page)
    parses = [a for a in asked if a.startswith("parse")]
    assert parses == ["parse?vertices=false", "parse"], asked
    assert (
        asked.index("parse?vertices=false")
        < min(asked.index(a) for a in asked if a.startswith("evaluate"))
        < asked.index("parse")
    ), asked


def test_pointing_at_a_plot_reads_the_value(page: Page) -> None:
    _cylinder(page)
    plot = page.locator(".plot[data-channel='X Scale']")
    plot.scroll_into_view_if_needed()
    over = plot.locator(".u-over")
    box = over.bounding_box()
    assert box is not None
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    expect(plot.locator(".readout")).to_contain_text("frame 15.")


def test_axes_say_frames_and_degrees_for_rotations(page: Page) -> None:
    _cylinder(page)
    rotate = page.locator(".plot[data-channel='Z Rotate']")
    rotate.scroll_into_view_if_needed()
    expect(rotate.locator("canvas")).to_have_count(1)
    labels = page.evaluate(
        "['Z Rotate', 'X Scale'].map((c) => document.querySelector(`.plot[data-channel='${c}']`)"
        ".chart.axes.map((a) => a.label))"
    )
    assert labels == [["frame", "degrees"], ["frame", "value"]]
    expect(rotate.locator(".summary")).to_have_text("Over frames 1 to 30, degrees from 0 to 360.")


def test_the_scrubber_gives_every_channel_at_a_frame(page: Page) -> None:
    _cylinder(page)
    table = page.locator("table.at-frame")
    expect(table.locator("tbody tr")).to_have_count(8)
    expect(page.locator(".scrubber output.frame")).to_have_text("frame 1")
    page.locator("#f0-frame").fill("599")
    expect(page.locator(".scrubber output.frame")).to_have_text("frame 30")
    row = table.locator("tr[data-key='0/X Scale']")
    expect(row.locator("td.value")).to_have_text("4")
    expect(table.locator("tr[data-key='0.0/Z Rotate'] td.value")).to_have_text("360")
    accessible(page, "the frame scrubber")


def test_a_tree_channel_leads_to_its_plot(page: Page) -> None:
    _cylinder(page)
    page.locator("[data-node='0.0'] a.to-plot", has_text="Z Rotate").click()
    target = page.locator(".plot:target")
    expect(target).to_have_attribute("data-channel", "Z Rotate")
    expect(target).to_be_in_viewport()


@pytest.mark.parametrize(
    ("start", "end", "count", "says", "field"),
    [
        ("20", "5", "600", "The range is reversed: From 20 is after To 5.", "#end"),
        ("", "", "1", "Samples must be a whole number from 2 to 20,000 (not 1).", "#count"),
        ("", "", "-5", "Samples must be a whole number from 2 to 20,000 (not -5).", "#count"),
        ("", "", "100000", "Samples must be a whole number from 2 to 20,000 (not 100000).", "#count"),
        ("", "", "2.5", "Samples must be a whole number from 2 to 20,000 (not 2.5).", "#count"),
    ],
)
def test_a_range_that_cannot_be_plotted_is_said_and_nothing_is_changed(
    page: Page, start: str, end: str, count: str, says: str, field: str
) -> None:
    _cylinder(page)
    page.fill("#start", start)
    page.fill("#end", end)
    page.fill("#count", count)
    message = page.locator("#range-message")
    expect(message).to_have_text(says)
    expect(page.locator(field)).to_have_attribute("aria-invalid", "true")
    page.locator("#count").press("Enter")
    expect(page.locator("#status")).to_have_text("The plot range is not usable: see the message under it.")
    expect(page.locator(".plot.channel canvas").first).to_be_attached()
    accessible(page, f"a range refused ({start}, {end}, {count})")


def test_a_from_past_the_files_last_frame_is_said_in_its_plots(page: Page) -> None:
    _cylinder(page)
    page.fill("#start", "200")
    page.locator("#start").press("Enter")
    expect(page.locator(".plots .problem")).to_have_text(
        "From 200 is after To 30 (the file's last frame): nothing to plot."
    )


def test_enter_in_a_range_field_plots_again_over_that_range(page: Page) -> None:
    _cylinder(page)
    page.fill("#start", "-10")
    page.fill("#end", "50")
    page.fill("#count", "61")
    expect(page.locator("#range-message")).to_be_hidden()
    page.locator("#end").press("Enter")
    expect(page.locator("#status")).to_have_text("Plotted again over -10 to 50, 61 samples.")
    expect(page.locator(".scrubber output.frame")).to_have_text("frame -10")
    with page.expect_download() as info:
        page.locator("button.download[data-kind='CSV samples']").click()
    rows = Path(info.value.path()).read_text().splitlines()
    assert rows[1].split(",")[0] == "-10.0" and rows[-1].split(",")[0] == "50.0" and len(rows) == 62


def test_ten_thousand_vertices_and_a_hundred_channels(page: Page, tmp_path: Path) -> None:
    lines = ["DEFINITION\nparameter_curve long ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ("]
    lines.append(
        ",\n".join(
            f"pv({t}, {(t * 7919) % 101 / 10}, TAN_FLAT, (-1, 0), TAN_FLAT, (1, 0))" for t in range(10_000)
        )
    )
    lines.append(") );\n")
    lines.append(
        "HIERARCHY\n"
        + "".join(f'{{ type "Dag Node" ( n{i} ); channel "X Translate" ( long ); }}\n' for i in range(100))
    )
    path = tmp_path / "large.sdl"
    path.write_text("".join(lines))
    page.set_input_files("#files", str(path))
    plots = page.locator(".plot.channel")
    expect(plots).to_have_count(100)
    # Sampled a batch of nodes at a time and drawn as they come into view: the first and the
    # last, each with 10,000 vertices.
    for plot in (plots.first, plots.last, page.locator(".plot.action").first):
        plot.scroll_into_view_if_needed()
        expect(plot.locator("canvas")).to_be_visible()
    expect(page.locator("table.at-frame tbody tr")).to_have_count(100)
    expect(page.locator("table.at-frame tr[data-key='99/X Translate'] td.value")).not_to_have_text(
        "not sampled yet"
    )
