"""The browser page, in Debian's Chromium driven by Playwright, against a real uvicorn: batches,
verdicts and diagnostics, downloads, the states of files that are not SDL, the human catalogue,
dark mode and the favicon; axe-core finds no violation in any state reached.

Every test watches every request the page makes: one to any host but the server fails it (the
page must work with no internet). Screenshots go to tests/artifacts/ (ignored by git).
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import httpx
import pytest

from bench.sdlgen import generate

from .conftest import FIXTURES
from .page_support import Browser, Page, accessible, browser, expect, new_page, page, server, shot
from .server import running_server

__all__ = ["browser", "page", "server"]

pytestmark = [pytest.mark.browser, pytest.mark.server]

STATIC = Path(__file__).resolve().parent.parent / "service" / "animsdl" / "web" / "static"
CYLINDER = FIXTURES / "valid" / "cylinder.sdl"
IK_MANUAL = FIXTURES / "invalid" / "ik-manual.sdl"
INCLUDES = FIXTURES / "valid" / "include-resolution"


def test_cylinder_is_valid_with_its_tree_and_a_plot_per_channel(page: Page) -> None:
    page.set_input_files("#files", str(CYLINDER))
    article = page.locator("article.file")
    expect(article.locator(".verdict")).to_have_text("valid")
    expect(article.locator(".tree [data-node]")).to_have_count(5)
    expect(article.locator("[data-node='0.2.0'] summary")).to_contain_text("Surface CV (2, 4)")
    expect(article.locator(".plot.channel")).to_have_count(8)
    expect(article.locator(".plot.action")).to_have_count(7)
    # Drawn as they come near the view.
    article.locator(".plot.channel").last.scroll_into_view_if_needed()
    expect(article.locator(".plot.channel canvas")).to_have_count(8)
    expect(article.locator(".plot[data-channel='X Translate'] figcaption")).to_contain_text(
        "motion_path [X] (param_curve.Timing)"
    )
    expect(page.locator("#status")).to_have_text("1 file checked, 0 invalid.")
    accessible(page, "a valid file")


def test_a_folder_with_includes_is_valid_as_in_the_cli(page: Page) -> None:
    """The folder keeps its relative paths: scene.sdl's `#include "lib/walk.sdl"` resolves, and
    the model and plots of scene.sdl see what it includes."""
    page.set_input_files("#folder", str(INCLUDES))
    expect(page.locator(".batch-verdict")).to_contain_text("3 files checked, 0 invalid")
    expect(page.locator(".batch-list li")).to_have_count(3)
    expect(page.locator(".batch-list li a")).to_have_text(
        [
            "include-resolution/scene.sdl",
            "include-resolution/lib/walk.sdl",
            "include-resolution/lib/constants.sdl",
        ]
    )
    expect(page.locator(".batch-list .verdict")).to_have_text(["valid", "valid", "valid"])
    scene = page.locator("article.file").first
    expect(scene.locator(".diagnostic")).to_have_count(0)
    expect(scene.locator(".plot.channel canvas")).to_have_count(2)
    expect(scene.locator(".plot.channel .broken")).to_have_count(0)
    expect(page.locator("#status")).to_have_text("3 files checked, 0 invalid.")
    accessible(page, "a folder of three files")


def test_files_chosen_without_their_folder_do_not_resolve(page: Page) -> None:
    """Chosen one by one, lib/walk.sdl is just walk.sdl: the include is reported, not guessed."""
    page.set_input_files("#files", [str(INCLUDES / "scene.sdl"), str(INCLUDES / "lib" / "walk.sdl")])
    expect(page.locator(".batch-list .verdict").first).to_have_text("invalid")
    expect(page.locator("article.file").first.locator(".diagnostic[data-code='SDL106']")).to_have_count(1)


def test_a_dropped_folder_keeps_its_paths(page: Page) -> None:
    """A drop hands the page directory entries; the page walks them (stand-ins for Chromium's
    FileSystemEntry objects, which a script cannot make, with the same methods)."""
    files = {
        "/scene/scene.sdl": (INCLUDES / "scene.sdl").read_text(),
        "/scene/lib/walk.sdl": (INCLUDES / "lib" / "walk.sdl").read_text(),
        "/scene/lib/constants.sdl": (INCLUDES / "lib" / "constants.sdl").read_text(),
        "/scene/notes.txt": "not SDL",
    }
    page.evaluate(
        """(files) => {
        const file = (path) => ({ isFile: true, isDirectory: false, fullPath: path,
            file: (ok) => ok(new File([files[path]], path.split("/").pop())) });
        const folder = (path) => {
            const inside = Object.keys(files).filter((p) => p.startsWith(path + "/"))
                .map((p) => p.slice(path.length + 1).split("/")[0]);
            const names = [...new Set(inside)];
            return { isFile: false, isDirectory: true, fullPath: path, createReader: () => {
                let given = false;
                return { readEntries: (ok) => { const now = given ? [] : names.map((n) =>
                    files[path + "/" + n] !== undefined ? file(path + "/" + n) : folder(path + "/" + n));
                    given = true; ok(now); } };
            } };
        };
        const transfer = new DataTransfer();
        transfer.items.add(new File(["x"], "scene"));
        const item = transfer.items[0];
        Object.defineProperty(item, "webkitGetAsEntry", { value: () => folder("/scene") });
        const fake = { types: ["Files"], files: transfer.files, items: [item] };
        const drop = new DragEvent("drop", { bubbles: true, cancelable: true });
        Object.defineProperty(drop, "dataTransfer", { value: fake });
        document.querySelector("footer").dispatchEvent(drop);
    }""",
        files,
    )
    expect(page.locator(".batch-verdict")).to_contain_text(
        "3 files checked, 0 invalid (1 file of the folders left out"
    )
    expect(page.locator(".batch-list li a").first).to_have_text("scene/scene.sdl")


def test_ik_manual_shows_two_errors_and_marks_line_27(page: Page) -> None:
    page.set_input_files("#files", str(IK_MANUAL))
    errors = page.locator(".diagnostic.error")
    expect(errors).to_have_count(2)
    assert [errors.nth(i).get_attribute("data-line") for i in range(2)] == ["27", "29"]
    expect(errors.nth(0).locator(".position")).to_have_text("line 27, column 61")
    expect(errors.nth(0).locator("a")).to_have_attribute("href", "/rules/SDL201")
    expect(errors.nth(0).locator(".excerpt .hit")).to_have_text(":")
    errors.nth(0).locator(".message").click()
    expect(page.locator("#f0-line-27")).to_have_class("line marked")
    expect(page.locator(".source .line.marked")).to_have_count(1)
    errors.nth(1).locator("button.goto").press("Enter")
    expect(page.locator("#f0-line-29")).to_have_class("line marked")
    accessible(page, "a file with errors")


def test_the_error_column_is_in_sight_on_a_phone(browser: Browser, server: str) -> None:
    """Column 61 of ik-manual.sdl is past a phone's width: the excerpt and the source view are
    scrolled sideways so that the highlighted ':' shows."""
    phone, guarded = new_page(browser, server, viewport={"width": 390, "height": 844})
    phone.set_input_files("#files", str(IK_MANUAL))
    first = phone.locator(".diagnostic.error").first
    expect(first).to_have_count(1)
    first.scroll_into_view_if_needed()
    hit = first.locator(".excerpt .hit")
    expect(hit).to_be_in_viewport()
    phone.wait_for_function("document.querySelector('.excerpt').scrollLeft > 0")
    assert _inside(phone, ".diagnostic .excerpt", ".diagnostic .excerpt .hit")
    first.locator("button.goto").click()
    expect(phone.locator("#f0-line-27")).to_have_class("line marked")
    assert _inside(phone, ".source", "#f0-line-27 .hit")
    overflow = phone.evaluate("document.documentElement.scrollWidth - window.innerWidth")
    shot(phone, "phone")
    accessible(phone, "a phone")
    guarded.context.close()
    guarded.check()
    assert overflow <= 1


def _inside(opened: Page, box: str, part: str) -> bool:
    """Whether ``part`` is horizontally within the visible width of the scroll box ``box``."""
    return bool(
        opened.evaluate(
            """([box, part]) => {
            const b = document.querySelector(box).getBoundingClientRect();
            const p = document.querySelector(part).getBoundingClientRect();
            return p.left >= b.left && p.right <= b.right;
        }""",
            [box, part],
        )
    )


def test_a_windows_1252_file_shows_its_text_and_one_warning(page: Page) -> None:
    page.set_input_files("#files", str(FIXTURES / "invalid" / "sdl003-windows-1252.sdl"))
    article = page.locator("article.file")
    expect(article.locator(".verdict")).to_have_text("valid")
    expect(article.locator(".diagnostic.warning")).to_have_count(1)
    expect(article.locator(".diagnostic.warning .position")).to_have_text("line 2, column 8")
    expect(page.locator("#f0-line-2")).to_contain_text("/* Fran\u00e7ois\u2019s curve, \u201csmooth\u201d")


@pytest.mark.parametrize(
    ("name", "content", "says"),
    [
        ("picture.png", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01", "not text"),
        ("empty.sdl", b"", "This file is empty."),
    ],
    ids=["png", "empty"],
)
def test_a_file_that_is_no_text_says_so_and_offers_no_samples(
    page: Page, tmp_path: Path, name: str, content: bytes, says: str
) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    page.set_input_files("#files", str(path))
    article = page.locator("article.file")
    expect(article.locator(".verdict")).to_have_text("invalid")
    expect(article).to_contain_text(says)
    expect(page.locator("#status")).to_have_text("1 file checked, 1 invalid.")
    expect(article.locator(".source")).to_have_count(0)
    expect(article.locator(".excerpt")).to_have_count(0)
    expect(article.locator("button.download")).to_have_count(0)
    expect(article).not_to_contain_text("library of actions")
    accessible(page, f"a file that is not text ({name})")


def test_a_json_file_has_errors_and_no_hierarchy_is_said_as_such(page: Page, tmp_path: Path) -> None:
    path = tmp_path / "data.json"
    path.write_text('{"frames": [1, 2, 3]}\n')
    page.set_input_files("#files", str(path))
    article = page.locator("article.file")
    expect(article.locator(".verdict")).to_have_text("invalid")
    expect(page.locator("#status")).to_have_text("1 file checked, 1 invalid.")
    expect(article.locator(".part:has(h3:text-is('Hierarchy'))")).to_contain_text(
        "The file has errors: this is what could be read"
    )
    expect(article).not_to_contain_text("library of actions")
    expect(article.locator("button.download")).to_have_count(0)


def test_pasted_text_is_checked(page: Page) -> None:
    page.locator("#paste-panel summary").click()
    page.fill("#paste", CYLINDER.read_text())
    page.fill("#paste-name", "typed.sdl")
    page.click("#check-paste")
    expect(page.locator("article.file h2")).to_contain_text("typed.sdl")
    expect(page.locator("article.file .verdict")).to_have_text("valid")


def test_files_dropped_anywhere_are_checked(page: Page) -> None:
    """On the zone or outside it: the page never lets the browser open the file instead."""
    text = json.dumps(IK_MANUAL.read_text())
    for where in ("#drop", "footer"):
        prevented = page.evaluate(f"""() => {{
            const transfer = new DataTransfer();
            transfer.items.add(new File([{text}], "dropped.sdl", {{ type: "text/plain" }}));
            const zone = document.querySelector("{where}");
            zone.dispatchEvent(new DragEvent("dragover", {{ dataTransfer: transfer, bubbles: true, cancelable: true }}));
            const drop = new DragEvent("drop", {{ dataTransfer: transfer, bubbles: true, cancelable: true }});
            zone.dispatchEvent(drop);
            return drop.defaultPrevented;
        }}""")
        assert prevented, where
        expect(page.locator("article.file h2")).to_contain_text("dropped.sdl")
        expect(page.locator(".diagnostic.error")).to_have_count(2)


def test_several_files_at_once(page: Page) -> None:
    page.set_input_files("#files", [str(CYLINDER), str(IK_MANUAL)])
    expect(page.locator("article.file")).to_have_count(2)
    expect(page.locator("article.file .verdict")).to_have_text(["valid", "invalid"])
    expect(page.locator(".batch-list .verdict")).to_have_text(["valid", "invalid"])
    expect(page.locator("#status")).to_have_text("2 files checked, 1 invalid.")


def test_each_download_is_what_the_api_returns(page: Page, server: str) -> None:
    page.set_input_files("#files", str(IK_MANUAL))
    expect(page.locator(".plot.channel")).to_have_count(3)
    for button in page.locator("button.download").all():
        with page.expect_download() as info:
            button.click()
        downloaded = Path(info.value.path()).read_bytes()
        asked = button.get_attribute("data-request")
        assert asked is not None
        direct = httpx.post(
            f"{server}{asked}", files={"file": ("ik-manual.sdl", IK_MANUAL.read_bytes())}
        ).content
        kind = button.get_attribute("data-kind")
        if kind == "CSV samples":
            assert downloaded == direct and downloaded.startswith(b"time,ik.0/X Translate")
        else:
            assert json.loads(downloaded) == json.loads(direct), kind


def test_the_batch_report_is_the_whole_batch(page: Page, server: str) -> None:
    page.set_input_files("#folder", str(INCLUDES))
    expect(page.locator(".batch-verdict")).to_contain_text("3 files checked")
    with page.expect_download() as info:
        page.locator(".batch button.download[data-kind='JSON report']").click()
    report = json.loads(Path(info.value.path()).read_bytes())
    assert report["valid"] is True
    assert [f["path"] for f in report["files"]] == [
        "include-resolution/scene.sdl",
        "include-resolution/lib/walk.sdl",
        "include-resolution/lib/constants.sdl",
    ]


def test_a_file_over_the_limit_says_the_limit_in_words(browser: Browser, tmp_path: Path) -> None:
    big = tmp_path / "big.sdl"
    big.write_text(CYLINDER.read_text() * 40)
    with running_server(env={"ANIMSDL_MAX_BODY_BYTES": str(64 * 1024)}) as small:
        limited, guarded = new_page(browser, small)
        limited.set_input_files("#files", str(big))
        problem = limited.locator(".batch .problem")
        expect(problem).to_contain_text("too large")
        expect(problem).to_contain_text("at most 0.0625 MiB")
        expect(limited.locator("#status")).to_have_text("1 file: the check could not be done.")
        shot(limited, "a file over the limit")
        guarded.context.close()
        guarded.check()


def test_controls_are_labelled_and_reachable_by_keyboard(page: Page) -> None:
    for control in ("#files", "#folder", "#paste", "#paste-name", "#start", "#end", "#count", "#old", "#new"):
        label = page.locator(f"label[for='{control[1:]}']")
        expect(label).to_have_count(1)
    page.keyboard.press("Tab")
    assert page.evaluate("document.activeElement.id") == "files"
    page.keyboard.press("Tab")
    assert page.evaluate("document.activeElement.id") == "folder"
    accessible(page, "the empty page")


def test_assets_are_all_served_from_the_package(server: str) -> None:
    page_html = httpx.get(f"{server}/").text
    for asset in (
        "/static/app.js",
        "/static/app.css",
        "/static/vendor/uplot/uPlot.iife.min.js",
        "/static/vendor/uplot/uPlot.min.css",
        "/static/favicon.svg",
    ):
        assert asset in page_html and httpx.get(f"{server}{asset}").status_code == 200
    for package, names, licence in (
        ("uplot", ("uPlot.iife.min.js", "uPlot.min.css"), "MIT"),
        ("swagger-ui", ("swagger-ui-bundle.js", "swagger-ui.css"), "Apache"),
    ):
        note = (STATIC / "vendor" / package / "README.md").read_text()
        for name in names:
            digest = hashlib.sha256((STATIC / "vendor" / package / name).read_bytes()).hexdigest()
            assert f"{digest}  {name}" in note, name
        assert licence in (STATIC / "vendor" / package / "LICENSE").read_text()


@pytest.mark.parametrize("path", ["/", "/rules", "/rules/SDL201", "/problems/not-found", "/docs"])
def test_every_page_has_the_favicon(server: str, path: str) -> None:
    assert re.search(
        r'<link rel="(shortcut )?icon" href="/static/favicon.svg"', httpx.get(f"{server}{path}").text
    )


def test_the_footer_leads_to_the_human_catalogue(page: Page) -> None:
    page.locator("footer a", has_text="Diagnostic catalogue").click()
    expect(page).to_have_url(re.compile(r"/rules$"))
    expect(page.locator("h1")).to_have_text("Diagnostic catalogue")
    expect(page.locator(".rules a[href='/rules/SDL201']")).to_have_count(1)
    accessible(page, "the catalogue")
    page.locator(".rules a[href='/rules/SDL201']").click()
    expect(page.locator("h1")).to_contain_text("SDL201")
    accessible(page, "a rule's page")


def test_dark_mode_follows_the_system_setting(browser: Browser, server: str) -> None:
    dark, guarded = new_page(browser, server, color_scheme="dark")
    dark.set_input_files("#files", str(IK_MANUAL))
    expect(dark.locator(".plot.channel canvas")).to_have_count(3)
    background = dark.evaluate("getComputedStyle(document.body).backgroundColor")
    assert background == "rgb(18, 18, 23)"
    accessible(dark, "dark mode")
    dark.goto(f"{server}/rules")
    assert dark.evaluate("getComputedStyle(document.body).backgroundColor") == "rgb(28, 28, 34)"
    shot(dark, "dark mode, a rule's page")
    guarded.context.close()
    guarded.check()


def test_api_docs_need_no_internet(page: Page, server: str) -> None:
    page.goto(f"{server}/docs")
    expect(page.locator(".swagger-ui .title")).to_contain_text("animsdl")
    expect(page.locator(".opblock-summary-path", has_text="/v1/validate")).to_have_count(1)


def test_generated_scenes_render(page: Page, tmp_path: Path) -> None:
    path = tmp_path / "scene.sdl"
    path.write_text(generate(200_000, depth=12))
    page.set_input_files("#files", str(path))
    expect(page.locator("article.file .verdict")).to_have_text("valid")
