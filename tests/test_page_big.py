"""The page with big files, in Chromium: the verdict of an 8.4 MB file first (its time printed,
never asserted), a newer check cancelling the older one, every line of the source reachable,
6,000 diagnostics filtered and stepped through, and a 300-level hierarchy folded and labelled
short. axe-core finds no violation in these states (the big file's with one a tenth its size).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from bench.sdlgen import generate

from .conftest import FIXTURES
from .page_support import WAIT_MS, Page, Request, accessible, browser, expect, page
from .server import running_server

__all__ = ["browser", "page"]

pytestmark = [pytest.mark.browser, pytest.mark.server, pytest.mark.slow]

CYLINDER = FIXTURES / "valid" / "cylinder.sdl"


@pytest.fixture(scope="module")
def server() -> Iterator[str]:
    """The server with ten times the default listing limits: a user who raises them
    (``ANIMSDL_MAX_DIAGNOSTICS``, ``ANIMSDL_MAX_REPORT_DIAGNOSTICS``) gets lists of thousands,
    which the page must keep usable."""
    limits = {"ANIMSDL_MAX_DIAGNOSTICS": "10000", "ANIMSDL_MAX_REPORT_DIAGNOSTICS": "50000"}
    with running_server(env=limits) as base:
        yield base


@pytest.fixture(scope="module")
def big_file(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """8.4 MB as the issue tried it: thousands of curves, a 300-level chain; an error on its
    last line, past line 100,000."""
    path = tmp_path_factory.mktemp("big") / "big.sdl"
    text = generate(8_400_000, depth=300)
    path.write_text(text + "scalar late = ;\n")
    yield path


def _lines(path: Path) -> int:
    return path.read_text().count("\n")


#: Watches the page from inside it: when the verdict shows, and when the first channel's plot is
#: drawn (its figure scrolled into view as soon as it exists, as a reader would). Playwright's own
#: waits are not used for the times: each retry of a failing ``expect`` takes an accessibility
#: snapshot of the whole page (Playwright 1.5x), which on this page of 3,000 plots takes the main
#: thread for a second and more, and so slows down the very page being timed.
_WATCH = """() => {
  const started = performance.now();
  window.bigFileTimes = new Promise((resolve) => {
    const times = {};
    const look = () => {
      const verdict = document.querySelector("article.file h2 .verdict");
      if (verdict && times.verdict === undefined) times.verdict = performance.now() - started;
      const figure = document.querySelector(".plot.channel");
      if (figure && !times.scrolled) { times.scrolled = true; figure.scrollIntoView(); }
      if (document.querySelector(".plot.channel canvas")) {
        times.plot = performance.now() - started;
        watcher.disconnect();
        resolve(times);
      }
    };
    const watcher = new MutationObserver(look);
    watcher.observe(document.body, { childList: true, subtree: true });
    setTimeout(() => { watcher.disconnect(); resolve(times); }, WAIT_MS);
  });
}"""


def test_the_big_file_verdict_comes_before_its_model(page: Page, big_file: Path) -> None:
    page.evaluate(_WATCH.replace("WAIT_MS", str(WAIT_MS)))
    page.set_input_files("#files", str(big_file))
    times = page.evaluate("window.bigFileTimes")
    article = page.locator("article.file")
    expect(article.locator("h2 .verdict")).to_have_text("invalid")
    expect(article.locator(".diagnostic.error")).to_have_count(1)
    expect(article.locator(".plot.channel canvas").first).to_be_visible()
    expect(page.locator("#status")).to_have_text("1 file checked, 1 invalid.")
    print(
        f"\n8.4 MB file ({big_file.stat().st_size:,} bytes): verdict after {times['verdict'] / 1000:.2f} s, "
        f"first plot after {times['plot'] / 1000:.2f} s (measured, not asserted)"
    )
    assert page.evaluate("document.documentElement.scrollWidth - window.innerWidth") <= 1


def test_a_big_file_checked_is_accessible(page: Page, tmp_path: Path) -> None:
    """axe-core over the page of the test above, with a file a tenth of its size made the same
    way (300 plots in their scrolling box, the 300-level chain, the source view): the page of
    the 8.4 MB file has 40,000 elements and axe took 109 s over it (4.8 s over this one)."""
    path = tmp_path / "tenth.sdl"
    path.write_text(generate(840_000, depth=300) + "scalar late = ;\n")
    page.set_input_files("#files", str(path))
    expect(page.locator("#status")).to_have_text("1 file checked, 1 invalid.")
    first = page.locator(".plots-grid.many .plot.channel").first
    first.scroll_into_view_if_needed()
    expect(first.locator("canvas")).to_be_visible()
    accessible(page, "a big file")


def test_the_verdict_is_shown_while_the_model_is_read(page: Page, big_file: Path) -> None:
    """The verdict did not wait for the model: the status says it is still being read."""
    page.set_input_files("#files", str(big_file))
    expect(page.locator("#status")).to_have_text("1 file checked, 1 invalid. Reading the models and plots…")
    expect(page.locator("article.file h2 .verdict")).to_have_text("invalid")
    expect(page.locator("#status")).to_have_text("1 file checked, 1 invalid.")


def test_every_line_of_the_source_is_reachable(page: Page, big_file: Path) -> None:
    last = _lines(big_file)
    assert last > 100_000
    page.set_input_files("#files", str(big_file))
    error = page.locator(".diagnostic.error")
    expect(error).to_have_attribute("data-line", str(last))
    error.locator("button.goto").click()
    line = page.locator(f"#f0-line-{last}")
    expect(line).to_have_class("line marked")
    expect(line).to_be_in_viewport()
    expect(line).to_contain_text("scalar late = ;")
    # Only what is in sight is in the document.
    assert page.locator(".source .line").count() < 200
    # Scrolled by hand to either end, the view shows the first and the last line.
    view = page.locator(".source")
    view.evaluate("(v) => { v.scrollTop = 0; v.dispatchEvent(new Event('scroll')); }")
    expect(page.locator("#f0-line-1")).to_be_in_viewport()
    view.evaluate("(v) => { v.scrollTop = v.scrollHeight; v.dispatchEvent(new Event('scroll')); }")
    expect(line).to_be_in_viewport()
    assert view.evaluate("(v) => v.scrollHeight") <= 100_000


def test_a_new_check_cancels_the_old_one(page: Page, big_file: Path) -> None:
    failed: list[str] = []

    def record(request: Request) -> None:
        failed.append(f"{request.url} {request.failure}")

    page.on("requestfailed", record)
    page.set_input_files("#files", str(big_file))
    expect(page.locator(".batch-list li .verdict")).to_have_text("checking…")
    page.set_input_files("#files", str(CYLINDER))
    expect(page.locator("#status")).to_have_text("1 file checked, 0 invalid.")
    # Whichever of the old check's requests was under way (the verdict, the model or the first
    # samples: that depends on how fast the server reads) was cancelled.
    assert any(
        "ERR_ABORTED" in f and any(route in f for route in ("/v1/validate", "/v1/parse", "/v1/evaluate"))
        for f in failed
    ), failed
    expect(page.locator("article.file")).to_have_count(1)
    expect(page.locator("article.file h2 .path")).to_have_text("cylinder.sdl")
    # The old check's end would say "1 invalid": wait until the server has had time to finish
    # it and see that its answer went nowhere.
    page.wait_for_timeout(3_000)
    expect(page.locator("#status")).to_have_text("1 file checked, 0 invalid.")
    expect(page.locator("article.file h2 .path")).to_have_text("cylinder.sdl")


def _many(tmp_path: Path, scalars: int = 2000) -> Path:
    """``scalars`` errors (declared twice) and twice as many infos less one (unused, TAN_STEP
    without effect): 2,000 and 3,999 by default."""
    parts = ["DEFINITION\n"]
    parts += [f"scalar s{i} = 1;\n" for i in range(scalars)]
    parts += [f"scalar s{i} = 2;\n" for i in range(scalars)]
    parts += [
        f"parameter_curve p{i} ( in = PRE_CONSTANT, out = POST_CONSTANT, cvs = ( "
        "pv(1, 0, TAN_FLAT, (-1,0), TAN_FLAT, (1,0)), pv(2, 1, TAN_STEP, (-1,0), TAN_FLAT, (1,0)) ) );\n"
        for i in range(scalars // 2)
    ]
    parts.append('HIERARCHY\n{ type "Dag Node" ( box ); channel "X Translate" ( p0 ); }\n')
    path = tmp_path / "many.sdl"
    path.write_text("".join(parts))
    return path


def test_six_thousand_diagnostics_are_filtered_and_stepped_through(page: Page, tmp_path: Path) -> None:
    page.set_input_files("#files", str(_many(tmp_path)))
    article = page.locator("article.file")
    expect(article.locator(".diagnostic")).to_have_count(5999)
    # The list scrolls in a box of its own: the page stays a few screens tall.
    assert page.evaluate("document.documentElement.scrollHeight") < 12_000
    expect(article.locator(".filter.error")).to_have_text("2,000 errors")
    expect(article.locator(".filter.info")).to_have_text("3,999 infos")
    # Blocks, not list items: hiding 3,999 list items made Chromium number the rest again for
    # each one (12 s in headless Chromium; as blocks, 64 ms).
    assert page.evaluate("getComputedStyle(document.querySelector('.diagnostic')).display") == "block"
    article.locator(".filter.info input").uncheck()
    expect(article.locator(".diagnostic:visible")).to_have_count(2000)
    article.locator("button.next").click()
    current = article.locator(".diagnostic.current")
    expect(current).to_have_attribute("data-line", "2002")
    expect(article.locator(".where-in")).to_have_text("1 of 2,000: line 2002, column 8")
    expect(page.locator("#f0-line-2002")).to_have_class("line marked")
    # The keys: n and p, from anywhere in the file's article but its fields.
    page.keyboard.press("n")
    expect(current).to_have_attribute("data-line", "2003")
    page.keyboard.press("p")
    page.keyboard.press("p")
    expect(current).to_have_attribute("data-line", "4001")
    expect(article.locator(".where-in")).to_have_text("2,000 of 2,000: line 4001, column 8")
    article.locator(".filter.error input").uncheck()
    article.locator(".filter.info input").check()
    page.keyboard.press("n")
    expect(current).to_have_attribute("data-severity", "info")


def test_a_long_list_of_diagnostics_filtered_and_stepped_is_accessible(page: Page, tmp_path: Path) -> None:
    """axe-core over the list of the test above, in the same state, with a tenth of its items:
    they are alike, and over six thousand axe took four minutes (the CI's budget is 20)."""
    page.set_input_files("#files", str(_many(tmp_path, scalars=200)))
    article = page.locator("article.file")
    expect(article.locator(".diagnostic")).to_have_count(599)
    article.locator(".filter.error input").uncheck()
    page.keyboard.press("n")
    expect(article.locator(".diagnostic.current")).to_have_attribute("data-severity", "info")
    accessible(page, "a long list of diagnostics")


@pytest.mark.parametrize("depth", [300, 1000])
def test_a_deep_hierarchy_is_folded_and_labelled_short(page: Page, tmp_path: Path, depth: int) -> None:
    """Levels from 3 down start folded, nested a dozen levels then listed in order with their
    level: 1,000 levels neither widen the page nor nest thousands of elements deep. A node
    shows its name or the last part of its id; the whole id is its tooltip."""
    path = tmp_path / f"deep-{depth}.sdl"
    path.write_text(
        "HIERARCHY\n"
        + "".join(
            f'{{ type "Dag Node" ( n{i} );\n' if i % 2 else '{ type "Dag Node" ();\n' for i in range(depth)
        )
        + "}\n" * depth
    )
    page.set_input_files("#files", str(path))
    article = page.locator("article.file")
    expect(article.locator(".verdict").first).to_have_text("valid")
    expect(article.locator(".tree [data-node]")).to_have_count(depth)
    deepest_id = ".".join(["0"] * depth)
    deepest = article.locator(f"[data-node='{deepest_id}']")
    expect(deepest).to_be_hidden()
    expect(article.locator(".tree summary:visible")).to_have_count(4)
    tree_height = page.evaluate("document.querySelector('.tree').getBoundingClientRect().height")
    assert tree_height < 200
    expect(article.locator("[data-node='0.0'] > details > summary .id")).to_have_text("n1")
    expect(article.locator("[data-node='0'] > details > summary .id")).to_have_text("0")
    expect(deepest.locator("> details > summary .id")).to_have_attribute("title", deepest_id)
    article.locator("button.expand").click()
    expect(deepest).to_be_visible()
    expect(deepest.locator(".level")).to_have_text(f"level {depth - 1}")
    assert page.evaluate("document.documentElement.scrollWidth - window.innerWidth") <= 1
    article.locator("[data-node='0'] > details > summary").click()
    expect(deepest).to_be_hidden()
    accessible(page, f"a {depth}-level hierarchy")
