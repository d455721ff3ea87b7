"""Comparing two versions of a file on the page (/v1/diff), in Chromium: what changed, and
both curves of each changed channel on one plot, readable from the keyboard; a file with
errors is said with its diagnostics.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from .conftest import FIXTURES
from .page_support import Page, accessible, browser, expect, page, server

__all__ = ["browser", "page", "server"]

pytestmark = [pytest.mark.browser, pytest.mark.server]

CYLINDER = FIXTURES / "valid" / "cylinder.sdl"
IK_MANUAL = FIXTURES / "invalid" / "ik-manual.sdl"


def _compare(page: Page, old: Path, new: Path) -> None:
    page.locator("#compare-panel summary").click()
    page.set_input_files("#old", str(old))
    page.set_input_files("#new", str(new))
    page.locator("#compare-button").click()


def test_a_changed_channel_shows_both_curves(page: Page, tmp_path: Path) -> None:
    new = tmp_path / "cylinder-new.sdl"
    text = CYLINDER.read_text()
    changed = text.replace("parameter_vertex( 30.0 , 4.0 ,", "parameter_vertex( 30.0 , 6.0 ,")
    assert changed != text
    new.write_text(changed)
    _compare(page, CYLINDER, new)
    expect(page.locator(".compare-status")).to_have_text("Compared: they differ.")
    results = page.locator("#compare-results")
    expect(results.locator(".compare-verdict")).to_have_text(
        "cylinder.sdl → cylinder-new.sdl: changes below."
    )
    expect(results.locator(".changes.actions li")).to_have_text(
        ["param_curve.X_Scale (parameter_curve): changed, 1 vertex differ"]
    )
    expect(results.locator(".changes.channels li")).to_have_text(
        ["cylinder · X Scale: values differ by up to 2 at frame 30"]
    )
    overlay = results.locator(".plot.overlay[data-channel='X Scale']")
    expect(overlay.locator("canvas")).to_have_count(1)
    overlay.focus()
    page.keyboard.press("End")
    expect(overlay.locator(".readout")).to_have_text("frame 30: old 4, new 6")
    accessible(page, "a comparison")


def test_identical_files_are_the_same(page: Page) -> None:
    _compare(page, CYLINDER, CYLINDER)
    expect(page.locator(".compare-status")).to_have_text("Compared: the same.")
    expect(page.locator("#compare-results .plot")).to_have_count(0)


def test_a_file_with_errors_is_not_compared_and_its_errors_are_listed(page: Page) -> None:
    _compare(page, CYLINDER, IK_MANUAL)
    expect(page.locator(".compare-status")).to_have_text("Not compared: a file has errors.")
    errors = page.locator("#compare-results .problem li")
    expect(errors).to_have_count(2)
    expect(errors.first).to_contain_text("new ik-manual.sdl, line 27:")
    expect(errors.first.locator("a")).to_have_attribute("href", "/rules/SDL201")
    accessible(page, "a comparison refused")
