import io

import numpy as np
import pytest
from PIL import Image

from app.web.posture_viewer import start_posture_viewer

from .conftest import open_viser_page

pytestmark = pytest.mark.e2e

TRUNK_RGB = np.array([70, 110, 170])


def _trunk_pixels(png: bytes) -> int:
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    # lit and shaded variants of the trunk colour: blue clearly above red and green
    b, r, g = img[..., 2], img[..., 0], img[..., 1]
    return int(np.sum((b > r + 40) & (b > g + 20) & (b > 90)))


def test_the_page_shows_the_human_and_follows_a_slider(browser_context, human_small, tmp_path):
    server, viewer = start_posture_viewer(human_small, port=0)
    try:
        page = open_viser_page(browser_context, f"http://127.0.0.1:{server.get_port()}/")
        page.wait_for_timeout(1500)
        shot = page.screenshot(path=str(tmp_path / "viewer.png"))
        assert _trunk_pixels(shot) > 2000
        node = "/human/r_hand"
        js = f"() => window.__viserMutable?.nodeRefFromName?.['{node}']?.position?.x ?? null"
        x0 = page.evaluate(js)
        assert x0 is not None
        viewer.set_angle_deg("r_shoulder_flexion", 90.0)
        page.wait_for_function(f"() => ({js})() > {x0} + 0.3", timeout=15_000)
    finally:
        server.stop()
