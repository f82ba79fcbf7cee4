"""Replay of a recorded motion in headless Chromium: Play advances frames, the cursor moves."""

import re
import time

import numpy as np
import pytest

from .conftest import open_viser_page

pytestmark = pytest.mark.e2e

TIMEOUT_MS = 30_000
FRAME_TEXT = re.compile(r"frame (\d+)/(\d+)")


def _frame_in_page(page) -> int:
    match = FRAME_TEXT.search(page.inner_text("body"))
    return int(match.group(1)) if match else 0


def _cursor_x(panel) -> float:
    x, _torque, cursor = panel.torque_chart.data
    return float(np.asarray(x)[np.argmax(np.asarray(cursor))])


def test_play_advances_frames_and_the_cursor(browser_context, designer):
    server, app = designer
    panel = app.motion_panel
    page = open_viser_page(browser_context, f"http://127.0.0.1:{server.get_port()}/")
    try:
        page.get_by_role("tab", name="Motion").click()
        page.get_by_role("button", name="Load the example motion").click()
        data = panel.wait_loaded(1, 30)
        page.wait_for_function(
            "() => /frame 1\\//.test(document.body.innerText)", timeout=TIMEOUT_MS
        )
        page.wait_for_selector(".uplot", timeout=TIMEOUT_MS)
        hand = "() => window.__viserMutable?.nodeRefFromName?.['/human/r_hand']?.position?.z"
        z0 = page.evaluate(hand)
        x0 = _cursor_x(panel)
        speed = page.locator("label", has_text="Speed").locator(
            "xpath=ancestor::div[contains(@class, 'Flex-root')][1]"
        )
        speed.locator("input:not([type='hidden'])").click()
        page.get_by_role("option", name="0.25×").click()  # 12 s: time to see it and pause
        deadline = time.monotonic() + 30
        while panel.speed.value != "0.25×" and time.monotonic() < deadline:
            time.sleep(0.05)
        assert panel.speed.value == "0.25×"
        page.get_by_role("button", name="Play").click()
        page.wait_for_function(
            "() => { const m = /frame (\\d+)\\//.exec(document.body.innerText);"
            " return m !== null && Number(m[1]) > 10; }",
            timeout=TIMEOUT_MS,
        )
        assert _frame_in_page(page) > 10
        deadline = time.monotonic() + 30
        while _cursor_x(panel) <= x0 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _cursor_x(panel) > x0
        assert panel.frame > 0
        page.wait_for_function(f"() => Math.abs(({hand})() - ({z0})) > 1e-3", timeout=TIMEOUT_MS)
        page.get_by_role("button", name="Pause").click()
        deadline = time.monotonic() + 30
        while panel.playback.playing and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not panel.playback.playing
        assert 0 < panel.frame <= data.n_frames - 1
    finally:
        page.close()
