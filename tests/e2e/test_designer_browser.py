"""The designer in headless Chromium: it renders, a real drag moves the hand, a GUI edit
changes the results, and a second browser sees it."""

import io
import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from .conftest import open_viser_page
from .page_js import mouse_drag, wait_row_changed

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
SCREENSHOT = ROOT / "docs" / "screenshot.png"
TIMEOUT_MS = 30_000


def _node_js(name: str, expr: str) -> str:
    return f"() => window.__viserMutable?.nodeRefFromName?.['{name}']?.{expr} ?? null"


def _open(browser_context, server):
    page = open_viser_page(browser_context, f"http://127.0.0.1:{server.get_port()}/")
    page.wait_for_function(
        _node_js("/human/r_upper_arm/mesh", "visible") + " === true", timeout=TIMEOUT_MS
    )
    return page


def _human_pixels(png: bytes) -> int:
    """Pixels in the load colours of the legend's lower buckets (green and yellow)."""
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    green = (g > r + 40) & (g > b + 25)
    yellow = (r > 150) & (g > 140) & (b < 110)
    return int(np.sum(green | yellow))


def _shoulder_row(page) -> str:
    return page.locator("tr", has_text="r_shoulder_flexion").first.inner_text(timeout=TIMEOUT_MS)


def _save_screenshot(png: bytes, path: Path) -> None:
    """Save a screenshot (kept under 300 kB); ``WD_UPDATE_SCREENSHOT=1`` writes the README's."""
    img = Image.open(io.BytesIO(png)).convert("RGB")
    buf = io.BytesIO()
    img.save(buf, format="PNG", optimize=True)
    if buf.tell() > 290_000:
        buf = io.BytesIO()
        img.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(buf, format="PNG")
    if os.environ.get("WD_UPDATE_SCREENSHOT") == "1":
        path = SCREENSHOT
    path.parent.mkdir(exist_ok=True)
    path.write_bytes(buf.getvalue())


def _close_notifications(page) -> None:
    for button in page.locator(".mantine-Notification-root button").all():
        try:
            button.click(timeout=2000)
        except Exception:  # noqa: BLE001 - a notification that closed by itself
            pass


def test_the_page_renders_the_human_and_a_real_drag_moves_the_hand(
    browser_context, designer, tmp_path
):
    server, app = designer
    page = _open(browser_context, server)
    try:
        page.get_by_role("tab", name="Results").click()
        page.wait_for_selector("text=r_shoulder_flexion", timeout=TIMEOUT_MS)
        if os.environ.get("WD_UPDATE_SCREENSHOT") == "1":  # the README's picture: full quality
            for client in server.get_clients().values():
                app.render_quality.set_quality(client, "full", "the README screenshot")
        _close_notifications(page)
        page.wait_for_timeout(2500)  # SwiftShader fade-in
        shot = page.screenshot()
        assert _human_pixels(shot) > 1500
        _save_screenshot(shot, tmp_path / "screenshot.png")
        before_row = _shoulder_row(page)
        x0 = page.evaluate(_node_js("/human/r_hand", "position.x"))
        gizmo = "/targets/right_hand"
        scale = 0.22
        mouse_drag(page, gizmo, [0.6 * scale, 0, 0], [1.3 * scale, 0, 0], 15)
        page.wait_for_function(
            f"() => ({_node_js('/human/r_hand', 'position.x')})() > {x0} + 0.05",
            timeout=TIMEOUT_MS,
        )
        target_x = app.state.scenario.task.targets["right_hand"].position_m[0]
        assert target_x > 0.43
        wait_row_changed(page, "r_shoulder_flexion", before_row, TIMEOUT_MS)
        torque = float(_shoulder_row(page).split("\t")[1].strip("* "))
        assert torque > 41.0  # reaching further forward loads the shoulder more (39.9 N·m before)
    finally:
        page.close()


def test_a_tool_mass_edit_changes_the_results_in_both_browsers(browser_context, designer):
    server, app = designer
    first = _open(browser_context, server)
    second = _open(browser_context, server)
    try:
        for page in (first, second):
            page.get_by_role("tab", name="Results").click()
            page.wait_for_selector("text=r_shoulder_flexion", timeout=TIMEOUT_MS)
        before = _shoulder_row(second)
        first.get_by_role("tab", name="Task").click()
        row = first.locator("label", has_text="Tool mass (kg)").locator(
            "xpath=ancestor::div[contains(@class, 'Flex-root')][1]"
        )
        box = row.locator("input:not([type='hidden'])")
        box.fill("2")
        box.press("Enter")
        for page in (first, second):
            if page is first:
                page.get_by_role("tab", name="Results").click()
            wait_row_changed(page, "r_shoulder_flexion", before, TIMEOUT_MS)
        assert app.state.scenario.task.tool.mass_kg == 2.0
        after = float(_shoulder_row(second).split("\t")[1].strip("* "))
        assert after < 39.9 - 3.0
        second.get_by_role("tab", name="Task").click()
        value = (
            second.locator("label", has_text="Tool mass (kg)")
            .locator("xpath=ancestor::div[contains(@class, 'Flex-root')][1]")
            .locator("input:not([type='hidden'])")
            .input_value()
        )
        assert float(value) == 2.0
    finally:
        first.close()
        second.close()
