"""A missed target in headless Chromium: dragging the right-hand target far above the worker
draws the red line from the hand to it with the distance left, and setting it back hides it."""

import pytest

from app.web.edits import with_target

from .conftest import open_viser_page
from .page_js import mouse_drag

pytestmark = pytest.mark.e2e

TIMEOUT_MS = 30_000
LINE = "/overlays/unreached/right_hand/line"
LABEL = "/overlays/unreached/right_hand/distance"
GIZMO = "/targets/right_hand"
GIZMO_SCALE = 0.22
HOLE_TARGET_M = (0.38, -0.2, 1.25)

JS_VISIBLE = f"() => window.__viserMutable?.nodeRefFromName?.['{LINE}']?.visible ?? null"
JS_LABEL_TEXT = f"""() => {{
  const node = window.__viserSceneTree?.getState()?.['{LABEL}'];
  return node ? node.message.props.text : null; }}"""
JS_LABEL_VISIBLE = f"""(() => {{
  const node = window.__viserSceneTree?.getState()?.['{LABEL}'];
  return node ? node.visibility : null; }})"""
"""Labels are drawn by viser's label renderer (no three.js node): read the scene tree."""


def _drag_up(page, metres):
    """A real mouse drag of the gizmo's z arrow, ``metres`` up (as projected on screen)."""
    mouse_drag(page, GIZMO, [0, 0, 0.6 * GIZMO_SCALE], [0, 0, 0.6 * GIZMO_SCALE + metres], 20)


def test_dragging_the_hand_target_out_of_reach_draws_the_line_and_distance(
    browser_context, designer
):
    server, app = designer
    page = open_viser_page(browser_context, f"http://127.0.0.1:{server.get_port()}/")
    try:
        page.wait_for_function(
            f"() => window.__viserMutable?.nodeRefFromName?.['{GIZMO}'] !== undefined",
            timeout=TIMEOUT_MS,
        )
        assert page.evaluate(JS_VISIBLE) in (None, False)  # the default target is reached
        _drag_up(page, 1.0)
        page.wait_for_function(JS_VISIBLE + " === true", timeout=TIMEOUT_MS)
        target_z = app.state.scenario.task.targets["right_hand"].position_m[2]
        assert target_z > 2.1  # far above a 50th-percentile man's reach
        result = app.wait_for_version(app.state.version, 30)
        missed_mm = result.assessment.posture.residuals["right_hand"].position_m * 1000
        assert missed_mm > 100
        page.wait_for_function(
            f"() => ({JS_LABEL_TEXT})() === '{missed_mm:.0f} mm out of reach'",
            timeout=TIMEOUT_MS,
        )
        page.wait_for_function(JS_LABEL_VISIBLE + "() === true", timeout=TIMEOUT_MS)
        # set back at the hole (as the Task panel would): the line and the label go
        app.state.update(
            lambda st: with_target(st, "right_hand", HOLE_TARGET_M), "test", live=False
        )
        page.wait_for_function(JS_VISIBLE + " === false", timeout=TIMEOUT_MS)
        page.wait_for_function(JS_LABEL_VISIBLE + "() === false", timeout=TIMEOUT_MS)
        residual = app.latest.assessment.posture.residuals["right_hand"].position_m
        assert residual < 0.005
    finally:
        page.close()
