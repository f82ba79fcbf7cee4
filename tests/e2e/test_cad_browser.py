"""A millimetre CAD file in the browser: uploaded, drawn at its real size beside the worker
(screenshot check), and a click on its surface in pick mode moves the right hand there."""

import io
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from .conftest import open_viser_page
from .page_js import JS_PROJECT
from .test_designer_browser import _close_notifications, _node_js

pytestmark = pytest.mark.e2e

TIMEOUT_MS = 30_000
REALDATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "realdata" / "cad"
TABLE = REALDATA / "makerspace_machineryTable.stl"


def _wait(predicate, page, timeout_ms=TIMEOUT_MS):
    for _ in range(timeout_ms // 100):
        if predicate():
            return
        page.wait_for_timeout(100)
    raise TimeoutError("condition not met")


def _rgb(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def test_a_millimetre_table_is_life_size_and_a_click_on_it_moves_the_right_hand(
    browser_context, designer, tmp_path
):
    server, app = designer
    page = open_viser_page(browser_context, f"http://127.0.0.1:{server.get_port()}/")
    try:
        page.wait_for_function(
            _node_js("/human/r_upper_arm/mesh", "visible") + " === true", timeout=TIMEOUT_MS
        )
        n = len(app.state.scenario.workstation.objects)
        node = f"/workstation/object_{n}"
        page.get_by_role("tab", name="Study").click()
        upload = tmp_path / TABLE.name
        shutil.copy(TABLE, upload)
        page.set_input_files(f"#file_upload_{app.study_panel.upload_mesh._impl.uuid}", upload)
        _wait(lambda: len(app.state.scenario.workstation.objects) == n + 1, page)
        page.wait_for_selector("text=read as millimetres: 1.80 x 0.73 x 0.78 m", timeout=TIMEOUT_MS)
        page.get_by_role("tab", name="Task").click()
        page.wait_for_selector("text=read as millimetres: 1.80 x 0.73 x 0.78 m", timeout=TIMEOUT_MS)
        page.get_by_role("button", name="Place in front of the worker").click()
        _wait(lambda: app.state.scenario.workstation.objects[n].position_m[0] == 0.35, page)
        page.wait_for_function(
            f"() => Math.abs(({_node_js(node, 'position.x')})() - 0.35) < 1e-6",
            timeout=TIMEOUT_MS,
        )
        # what the browser draws is 1.80 x 0.725 x 0.78 m (the part's own size, not 1800)
        size = page.evaluate(
            """(name) => { const o = window.__viserMutable.nodeRefFromName[name];
                 const g = o.children.find(c => c.geometry)?.geometry
                   ?? o.children[0].children.find(c => c.geometry).geometry;
                 g.computeBoundingBox(); const b = g.boundingBox;
                 return [b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z]; }""",
            f"{node}/part_0",
        )
        np.testing.assert_allclose(size, [1.80, 0.725, 0.78], atol=1e-3)

        # screenshot: hide the table, shoot, show it, shoot; the pixels that change are the
        # table, and their box on screen is the projection of a 1.80 x 0.725 x 0.78 m box
        _close_notifications(page)
        page.wait_for_timeout(2500)
        parts = app.scene.workstation.shown(n).handles

        def shot(visible: bool) -> np.ndarray:
            """Show or hide the table, wait for the browser to follow, and take a screenshot."""
            for h in parts:
                h.visible = visible
            page.wait_for_function(
                f"() => ({_node_js(node + '/part_0', 'visible')})() === {str(visible).lower()}",
                timeout=TIMEOUT_MS,
            )
            page.wait_for_timeout(1000)
            return _rgb(page.screenshot())

        without = shot(False)
        with_table = shot(True)
        # hide it once more: a pixel counts only if it follows the table both ways, so
        # anything else that changed meanwhile (a late recolour of the worker) is ignored
        without_again = shot(False)
        shot(True)
        panel_left = page.evaluate(
            """() => Math.min(...[...document.querySelectorAll('button')]
                 .filter(b => b.innerText.includes('Put on the floor'))
                 .map(b => b.getBoundingClientRect().left)) - 30"""
        )
        changed = (
            (np.abs(with_table - without).max(axis=2) > 25)
            & (np.abs(with_table - without_again).max(axis=2) > 25)
            & (np.abs(without - without_again).max(axis=2) <= 25)
        )
        changed[:, int(panel_left) :] = False  # the GUI panel is not the scene
        ys, xs = np.nonzero(changed)
        assert len(xs) > 2000
        corners = [[x, y, z] for x in (0, 1.8) for y in (0, 0.725) for z in (0, 0.78)]
        projected = np.array([page.evaluate(JS_PROJECT, [node, c]) for c in corners])
        box_w = projected[:, 0].max() - projected[:, 0].min()
        box_h = projected[:, 1].max() - projected[:, 1].min()
        seen_w = np.percentile(xs, 99.5) - np.percentile(xs, 0.5)
        seen_h = np.percentile(ys, 99.5) - np.percentile(ys, 0.5)
        sizes = (seen_w, box_w, seen_h, box_h)
        # the table may be cut by the fuselage in front of it or the worker: never larger
        assert 0.5 * box_w < seen_w <= 1.05 * box_w + 10, sizes
        assert 0.5 * box_h < seen_h <= 1.05 * box_h + 10, sizes
        # beside the worker at his scale: in the same picture, 0.78 m of table against the
        # worker's 1.75 m (the green and yellow pixels of the human, coloured by load)
        r, g, b = (without[..., k] for k in range(3))
        human = ((g > r + 40) & (g > b + 25)) | ((r > 150) & (g > 140) & (b < 110))
        human[:, int(panel_left) :] = False
        hy, _hx = np.nonzero(human)
        human_h = np.percentile(hy, 99.5) - np.percentile(hy, 0.5)
        assert 0.3 < seen_h / human_h < 0.75, (seen_h, human_h)

        # pick mode: click a point of the table top, the right hand target goes there
        page.get_by_text("Pick target on a surface").click()
        _wait(lambda: app.workstation_panel.pick_mode.value is True, page)
        obj = app.state.scenario.workstation.objects[n]
        part = app.scene.workstation.shown(n).parts[0]
        up = (part.face_normals[:, 2] > 0.99) & (
            part.triangles_center[:, 2] > part.bounds[1][2] - 1e-6
        )
        tri = part.triangles[up]
        inner = np.concatenate(
            [
                0.6 * tri[:, k] + 0.2 * tri[:, (k + 1) % 3] + 0.2 * tri[:, (k + 2) % 3]
                for k in range(3)
            ]
        )
        world = inner + np.asarray(obj.position_m)
        aim = world[np.argmin(np.linalg.norm(world - [0.38, -0.2, 0.78], axis=1))]
        # look at the table's front rail from the worker's left: nothing stands in between
        [client] = server.get_clients().values()
        client.camera.position = (-0.6, 1.6, 1.6)
        client.camera.look_at = (0.4, -0.1, 0.8)
        page.wait_for_timeout(1500)
        sx, sy = page.evaluate(JS_PROJECT, [node, (aim - np.asarray(obj.position_m)).tolist()])
        page.mouse.click(sx, sy)
        _wait(
            lambda: (
                np.linalg.norm(
                    np.asarray(app.state.scenario.task.targets["right_hand"].position_m) - aim
                )
                < 0.02
            ),
            page,
        )
        target = np.asarray(app.state.scenario.task.targets["right_hand"].position_m)
        assert target[2] == pytest.approx(0.78, abs=1e-3)  # on the top surface
        result = app.wait_for_version(app.state.version, 30)
        assert result.assessment.posture.residuals["right_hand"].position_m < 0.02
        page.wait_for_function(
            """([name, t]) => { const o = window.__viserMutable?.nodeRefFromName?.[name];
                 if (!o) return false; const p = o.position;
                 return Math.hypot(p.x - t[0], p.y - t[1], p.z - t[2]) < 0.02; }""",
            arg=["/targets/right_hand", target.tolist()],
            timeout=TIMEOUT_MS,
        )
    finally:
        page.close()
