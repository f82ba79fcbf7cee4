import math

import numpy as np
import pytest
import viser._messages as messages

from app.web.posture_viewer import start_posture_viewer
from app.web.security import is_loopback


@pytest.fixture()
def viewer(human_small):
    server, viewer = start_posture_viewer(human_small, host="127.0.0.1", port=0)
    yield viewer
    server.stop()


def test_binds_loopback_and_has_no_share_tunnel(viewer):
    server = viewer.server
    assert server.get_host() == "127.0.0.1" and is_loopback(server.get_host())
    handlers = server._websock_server._incoming_handlers
    assert not handlers.get(messages.ShareUrlRequest) and not handlers.get(
        messages.ShareUrlDisconnect
    )
    assert not is_loopback("0.0.0.0") and is_loopback("::1")


def test_one_slider_per_dof_and_the_scene_follows(viewer):
    human = viewer.human
    assert set(viewer.sliders) == set(human.dof_names)
    frame = viewer._frames["r_hand"]
    before = np.array(frame.position)
    viewer.sliders["r_shoulder_flexion"].value = 90.0  # fires the callback like a client edit
    after = np.array(frame.position)
    assert after[0] - before[0] > 0.3  # the hand swung forward
    assert viewer.q[human.dof_q_index("r_shoulder_flexion")] == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("value", [999.0, -999.0, math.nan])
def test_client_values_are_clamped_on_the_server(viewer, value):
    human = viewer.human
    viewer.set_angle_deg("r_elbow_flexion", value)
    assert human.within_limits(viewer.q)
    assert np.all(np.isfinite(viewer.q))


def test_reset(viewer):
    viewer.set_angle_deg("waist_flexion", 30.0)
    viewer.reset()
    np.testing.assert_allclose(viewer.q, viewer.human.q_neutral())
