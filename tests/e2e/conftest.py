"""Headless Debian Chromium through Playwright (never ``playwright install``)."""

import shutil
import tempfile

import pytest
from playwright.sync_api import sync_playwright

from app.web import start_app

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]


@pytest.fixture(scope="session")
def browser_context():
    if shutil.which(CHROMIUM) is None:
        pytest.fail(
            f"{CHROMIUM} is missing: run `make test` (it installs Debian's chromium as root)"
        )
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            tempfile.mkdtemp(prefix="wd-chromium-"),
            executable_path=CHROMIUM,
            headless=True,
            args=ARGS,
            viewport={"width": 1024, "height": 640},
        )
        yield ctx
        ctx.close()


def open_viser_page(ctx, url: str):
    page = ctx.new_page()
    page.goto(url)
    page.wait_for_function(
        "() => !document.body.innerText.includes('Connecting...')", timeout=30_000
    )
    page.wait_for_selector("canvas", timeout=30_000)
    page.wait_for_function(
        "() => (window.__viserTestpoints?.rendererInfo?.render?.triangles ?? 0) > 1000",
        timeout=30_000,
    )
    return page


@pytest.fixture()
def designer(tmp_path):
    """The designer on port 0 with its studies folder, its first full result published."""
    server, app = start_app(None, tmp_path / "studies", port=0)
    app.wait_for_version(0, 30, population=True)
    try:
        yield server, app
    finally:
        app.stop()
        server.stop()
