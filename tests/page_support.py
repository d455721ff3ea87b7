"""What the browser tests of the page share: Debian's Chromium driven by Playwright against a
real uvicorn, a guard that fails a test when the page asks any host but the server, axe-core
run over the page, and screenshots in tests/artifacts/ (ignored by git).

axe-core is for the tests only: npm installs the pinned version into tests/.cache/ (ignored by
git) the first time, never into the package. Without Chromium (or npm) the tests are skipped,
unless ``ANIMSDL_REQUIRE_BROWSER`` is set (CI), where they fail.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import pytest

from .server import running_server

CHROMIUM = Path("/usr/bin/chromium")
ARTIFACTS = Path(__file__).parent / "artifacts"
AXE_VERSION = "4.14.1"
AXE_CACHE = Path(__file__).parent / ".cache" / f"axe-core-{AXE_VERSION}"

if not CHROMIUM.exists():
    if os.environ.get("ANIMSDL_REQUIRE_BROWSER"):
        raise RuntimeError(f"{CHROMIUM} is missing (.ci/run installs Debian's chromium)")
    pytest.skip(f"no {CHROMIUM}: install Debian's chromium to run the browser tests", allow_module_level=True)

from playwright.sync_api import Browser, BrowserContext, Page, Request, expect, sync_playwright  # noqa: E402

__all__ = [
    "ARTIFACTS",
    "WAIT_MS",
    "Browser",
    "Page",
    "Request",
    "accessible",
    "browser",
    "expect",
    "new_page",
    "page",
    "server",
    "shot",
]

#: How long any wait may last before the test fails (milliseconds). It only catches a page that
#: never gets there: nothing here measures speed, so it is far above what any machine needs.
WAIT_MS = 120_000
expect.set_options(timeout=WAIT_MS)

FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-default-apps",
]


@pytest.fixture(scope="module")
def server() -> Iterator[str]:
    with running_server() as base:
        yield base


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=FLAGS)
        yield launched
        launched.close()


class _Guarded:
    """A context whose requests to other hosts are refused and counted, and whose pages'
    script errors are collected: both must stay empty."""

    def __init__(self, context: BrowserContext, server: str) -> None:
        self.context = context
        self.elsewhere: list[str] = []
        self.errors: list[str] = []
        host = urlsplit(server).netloc

        def guard(route: Any) -> None:
            url = route.request.url
            if urlsplit(url).scheme in ("http", "https", "ws", "wss") and urlsplit(url).netloc != host:
                self.elsewhere.append(url)
                route.abort()
            else:
                route.continue_()

        context.route("**/*", guard)
        context.on(
            "page", lambda opened: opened.on("pageerror", lambda error: self.errors.append(str(error)))
        )

    def check(self) -> None:
        assert self.elsewhere == [], f"the page asked hosts other than the server: {self.elsewhere}"
        assert self.errors == [], f"the page raised: {self.errors}"


def new_page(browser: Browser, server: str, **options: Any) -> tuple[Page, _Guarded]:
    """A page of a fresh guarded context (``options`` for ``new_context``), at the server's /."""
    context = browser.new_context(**{"viewport": {"width": 1280, "height": 1600}, **options})
    context.set_default_timeout(WAIT_MS)
    guarded = _Guarded(context, server)
    opened = context.new_page()
    opened.goto(f"{server}/")
    return opened, guarded


@pytest.fixture
def page(browser: Browser, server: str, request: pytest.FixtureRequest) -> Iterator[Page]:
    opened, guarded = new_page(browser, server, accept_downloads=True)
    yield opened
    shot(opened, request.node.name)
    guarded.context.close()
    guarded.check()


def shot(opened: Page, name: str) -> None:
    ARTIFACTS.mkdir(exist_ok=True)
    opened.screenshot(path=str(ARTIFACTS / f"{name}.png"), full_page=True)


def _axe_script() -> Path:
    script = AXE_CACHE / "node_modules" / "axe-core" / "axe.min.js"
    if script.exists():
        return script
    npm = shutil.which("npm")
    if npm is None:
        if os.environ.get("ANIMSDL_REQUIRE_BROWSER"):
            raise RuntimeError("npm is missing (.ci/run installs it): axe-core cannot be fetched")
        pytest.skip("no npm: axe-core cannot be fetched for the accessibility checks")
    AXE_CACHE.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [
            npm,
            "install",
            "--no-save",
            "--no-audit",
            "--no-fund",
            "--prefix",
            str(AXE_CACHE),
            f"axe-core@{AXE_VERSION}",
        ],
        check=True,
        capture_output=True,
        timeout=600,
    )
    return script


def accessible(opened: Page, state: str) -> None:
    """axe-core over the whole page as it is now: no violation of any rule, any impact.
    ``state`` names what the page shows, for the failure message and a screenshot."""
    opened.add_script_tag(path=str(_axe_script()))
    violations = opened.evaluate(
        "async () => (await axe.run(document, { resultTypes: ['violations'] })).violations"
        ".map((v) => ({ id: v.id, impact: v.impact, nodes: v.nodes.slice(0, 3).map((n) => n.target.join(' ')) }))"
    )
    shot(opened, f"axe-{state}")
    assert violations == [], f"axe-core finds violations when the page shows {state}: {violations}"
