"""The Posture tab in headless Chromium: the elbow slider changes the elbow and the torque
shown, and a locked joint stays put while a real mouse drags the hand's gizmo."""

import numpy as np
import pytest

from human_model.transforms import wxyz_to_rotation

from .conftest import open_viser_page
from .page_js import mouse_drag, wait_row_changed

pytestmark = pytest.mark.e2e

TIMEOUT_MS = 30_000

JS_QUAT = """(name) => { const o = window.__viserMutable?.nodeRefFromName?.[name];
  return o ? [o.quaternion.w, o.quaternion.x, o.quaternion.y, o.quaternion.z] : null; }"""


def _open(browser_context, server):
    page = open_viser_page(browser_context, f"http://127.0.0.1:{server.get_port()}/")
    page.wait_for_function(
        "() => window.__viserMutable?.nodeRefFromName?.['/human/r_forearm/mesh']?.visible",
        timeout=TIMEOUT_MS,
    )
    return page


def _row(page, dof):
    return page.locator("tr", has_text=dof).first.inner_text(timeout=TIMEOUT_MS)


def _input_of(page, label):
    """The visible number box of the GUI input labelled ``label``."""
    row = page.locator("label", has_text=label).locator(
        "xpath=ancestor::div[contains(@class, 'Flex-root')][1]"
    )
    return row.locator("input:not([type='hidden'])").locator("visible=true").first


def _relative_rotation(page, parent, child):
    """``R_parent^T R_child`` of two scene frames as the page has them."""

    a, b = (np.asarray(page.evaluate(JS_QUAT, n)) for n in (parent, child))
    return wxyz_to_rotation(a).T @ wxyz_to_rotation(b)


def _wait_version(app, version):
    return app.wait_for_version(version, 30, population=True).assessment


def test_the_elbow_slider_changes_the_elbow_and_the_torque_shown(browser_context, designer):
    server, app = designer
    page = _open(browser_context, server)
    try:
        page.get_by_role("tab", name="Results").click()
        before_row = _row(page, "r_elbow_flexion")
        before = app.latest.assessment
        page.get_by_role("tab", name="Posture").click()
        box = _input_of(page, "r_elbow_flexion")
        box.fill("60")
        box.press("Enter")
        page.wait_for_function(
            "() => document.body.innerText.includes('Locked: r_elbow_flexion 60.0°')",
            timeout=TIMEOUT_MS,
        )
        after = _wait_version(app, app.state.version)
        assert after.posture.angles_deg["r_elbow_flexion"] == pytest.approx(60.0, abs=1e-9)
        assert abs(before.posture.angles_deg["r_elbow_flexion"] - 60.0) > 5.0
        # the page draws the new elbow: the forearm turned against the upper arm by 60 deg flexion
        rel = _relative_rotation(page, "/human/r_upper_arm", "/human/r_forearm")
        human_q = after.kinematics
        want = human_q.frame("r_upper_arm").rotation.T @ human_q.frame("r_forearm").rotation
        np.testing.assert_allclose(rel, want, atol=1e-5)
        page.get_by_role("tab", name="Results").click()
        wait_row_changed(page, "r_elbow_flexion", before_row, TIMEOUT_MS)
        shown = float(_row(page, "r_elbow_flexion").split("\t")[1].strip("* "))
        assert shown == pytest.approx(after.dof("r_elbow_flexion").torque_Nm, abs=0.051)
        assert abs(shown - before.dof("r_elbow_flexion").torque_Nm) > 0.5
    finally:
        page.close()


def test_a_locked_joint_stays_put_during_a_real_drag(browser_context, designer):
    server, app = designer
    page = _open(browser_context, server)
    try:
        page.get_by_role("tab", name="Posture").click()
        page.get_by_label("Lock this joint").check()  # the joint shown first is r_elbow
        page.wait_for_function(
            "() => document.body.innerText.includes('Locked: r_elbow_flexion')",
            timeout=TIMEOUT_MS,
        )
        locked = _wait_version(app, app.state.version)
        held = {d: locked.posture.angles_deg[d] for d in ("r_elbow_flexion", "r_elbow_pronation")}
        rel_before = _relative_rotation(page, "/human/r_upper_arm", "/human/r_forearm")
        x0 = page.evaluate(
            "() => window.__viserMutable.nodeRefFromName['/human/r_hand'].position.x"
        )
        scale = 0.22
        mouse_drag(page, "/targets/right_hand", [0.6 * scale, 0, 0], [1.3 * scale, 0, 0], 15)
        page.wait_for_function(
            f"""() => window.__viserMutable.nodeRefFromName['/human/r_hand'].position.x
                 > {x0} + 0.03""",
            timeout=TIMEOUT_MS,
        )
        assert app.state.scenario.task.targets["right_hand"].position_m[0] > 0.41
        moved = _wait_version(app, app.state.version)
        for dof, angle in held.items():
            assert moved.posture.angles_deg[dof] == pytest.approx(angle, abs=1e-9)
        page.wait_for_timeout(500)  # the last pose reaches the page
        rel_after = _relative_rotation(page, "/human/r_upper_arm", "/human/r_forearm")
        np.testing.assert_allclose(rel_after, rel_before, atol=1e-5)
        assert app.state.scenario.posture.locked_dofs == list(held)
    finally:
        page.close()
