"""Rendering quality in headless Chromium (software WebGL: SwiftShader): the page gets
``fast`` by itself and shows it, switching one browser to ``full`` leaves the other's, and a
reload brings the choice back."""

import pytest

from app.web.render_quality import SETTINGS
from app.web.viser_internals import PAGE_DEV_SETTINGS

from .conftest import open_viser_page

pytestmark = pytest.mark.e2e

TIMEOUT_MS = 30_000

PAGE_STATE = f"""() => {{
  const m = window.__viserMutable, canvas = m?.canvas;
  if (!canvas || !m.scene) return null;
  let shadowLights = 0, lights = 0, ambient = 0;
  m.scene.traverse((o) => {{
    if (o.isDirectionalLight) {{ lights += 1; if (o.castShadow) shadowLights += 1; }}
    if (o.isAmbientLight && o.visible) ambient += o.intensity;
  }});
  return {{
    pixelRatio: canvas.width / canvas.clientWidth,
    fixedDpr: {PAGE_DEV_SETTINGS}?.get()?.fixedDpr ?? null,
    lights, shadowLights, ambient,
    environment: m.scene.environment !== null,
  }};
}}"""
"""The page's three.js state the quality levers set (through viser's page globals)."""


def _wait_state(page, predicate: str):
    page.wait_for_function(
        f"() => {{ const s = ({PAGE_STATE})(); return s && ({predicate}); }}", timeout=TIMEOUT_MS
    )
    return page.evaluate(PAGE_STATE)


def _client_of(server, known: set[int]) -> int:
    (new,) = set(server.get_clients()) - known
    return new


def test_software_webgl_gets_fast_and_switching_one_browser_leaves_the_other(
    browser_context, designer
):
    server, app = designer
    url = f"http://127.0.0.1:{server.get_port()}/"
    first = open_viser_page(browser_context, url)
    second = None
    try:
        first_id = _client_of(server, set())
        first.get_by_text("Rendering: fast (software WebGL detected)").wait_for(timeout=TIMEOUT_MS)
        first.get_by_text("SwiftShader").first.wait_for(timeout=TIMEOUT_MS)
        fast = _wait_state(first, "s.fixedDpr === 0.5 && s.shadowLights === 0 && !s.environment")
        assert fast["pixelRatio"] == pytest.approx(SETTINGS["fast"].pixel_ratio, abs=0.01)
        assert fast["lights"] >= 1 and fast["ambient"] > 0.5  # lit without the environment map
        state = app.render_quality.state(first_id)
        assert state is not None and state.quality == "fast"
        assert state.probe is not None and "SwiftShader" in state.probe.renderer

        second = open_viser_page(browser_context, url)
        second_id = _client_of(server, {first_id})
        second.get_by_text("Rendering: fast (software WebGL detected)").wait_for(timeout=TIMEOUT_MS)
        _wait_state(second, "s.fixedDpr === 0.5 && s.shadowLights === 0")

        row = first.locator("label", has_text="Quality").locator(
            "xpath=ancestor::div[contains(@class, 'Flex-root')][1]"
        )
        row.locator("input:not([type='hidden'])").click()
        first.get_by_role("option", name="full").click()
        first.get_by_text("Rendering: full (chosen)").wait_for(timeout=TIMEOUT_MS)
        full = _wait_state(first, "s.fixedDpr === null && s.shadowLights > 0 && s.environment")
        assert full["pixelRatio"] == pytest.approx(1.0, abs=0.3)  # viser's adaptive 0.75-1
        assert full["ambient"] == 0.0
        first_state = app.render_quality.state(first_id)
        assert first_state is not None and first_state.quality == "full"

        second.wait_for_timeout(1500)  # time for a wrong broadcast to arrive
        other = second.evaluate(PAGE_STATE)
        assert other["fixedDpr"] == 0.5 and other["shadowLights"] == 0
        assert not other["environment"]
        second_state = app.render_quality.state(second_id)
        assert second_state is not None and second_state.quality == "fast"
        assert second.get_by_text("Rendering: fast (software WebGL detected)").is_visible()

        # a reload is a new client, probed anew: the choice kept in this browser comes back
        known = set(server.get_clients())
        first.reload()
        first.get_by_text("Rendering: full (chosen in this browser)").wait_for(timeout=TIMEOUT_MS)
        _wait_state(first, "s.fixedDpr === null && s.shadowLights > 0 && s.environment")
        reloaded = set(server.get_clients()) - known
        assert reloaded and first_id not in server.get_clients()
    finally:
        first.close()
        if second is not None:
            second.close()
