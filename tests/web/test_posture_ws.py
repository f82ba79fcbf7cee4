"""The Posture panel through the websocket protocol: sliders, locks, resets, hand orientation.

Each edit is sent as a browser sends it and checked in the study, the published assessment
(angles, torques), the results table and the autosave.
"""

import json
import time

import numpy as np
import pytest

from app.web.edits.posture import joint_dofs
from human_model.transforms import rotation_to_wxyz, wxyz_to_rotation

from .conftest import TIMEOUT_S, wait_clients
from .ws_messages import click_message


def gui(handle, value):
    return {"type": "GuiUpdateMessage", "uuid": handle._impl.uuid, "updates": {"value": value}}


def gizmo(name, position, wxyz=(1.0, 0.0, 0.0, 0.0), phase="update"):
    kinds = {"start": "TransformControlsDragStartMessage", "end": "TransformControlsDragEndMessage"}
    if phase in kinds:
        return {"type": kinds[phase], "name": name, "owner": ""}
    return {
        "type": "TransformControlsUpdateMessage",
        "name": name,
        "wxyz": tuple(wxyz),
        "position": tuple(position),
        "owner": "",
    }


def drag(client, name, poses):
    client.send(gizmo(name, poses[0][0], phase="start"))
    for position, wxyz in poses:
        client.send(gizmo(name, position, wxyz))
    client.send(gizmo(name, poses[-1][0], phase="end"))


def wait_until(predicate, timeout_s=TIMEOUT_S):
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError("condition not met")
        time.sleep(0.01)


def settled(app):
    """The result of the newest study version (with the population)."""
    return app.wait_for_version(app.state.version, TIMEOUT_S, population=True).assessment


def angle(assessment, dof):
    return assessment.posture.angles_deg[dof]


def test_the_elbow_slider_sets_the_elbow_and_the_torque_shown(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    before = settled(app)
    elbow_torque = before.dof("r_elbow_flexion").torque_Nm
    a.send(gui(app.posture_panel.sliders["r_elbow_flexion"], 60.0))
    wait_until(lambda: app.state.scenario.posture is not None)
    after = settled(app)
    assert app.state.scenario.posture.locked_dofs == ["r_elbow_flexion"]
    assert angle(after, "r_elbow_flexion") == pytest.approx(60.0, abs=1e-9)
    assert abs(angle(before, "r_elbow_flexion") - 60.0) > 5.0
    torque = after.dof("r_elbow_flexion").torque_Nm
    assert abs(torque - elbow_torque) > 0.5
    wait_until(lambda: f"{torque:.1f}" in app.results_panel.table.content)
    wait_until(lambda: "Locked: r_elbow_flexion 60.0°" in app.posture_panel.status.content)
    # the hand still meets its target: the shoulder and trunk took up the change
    assert after.posture.converged
    # the study saved (atomically) holds the lock
    path = app.store.autosave_path
    wait_until(lambda: path.exists() and "locked_dofs" in path.read_text())
    saved = json.loads(path.read_text())["posture"]
    assert saved["locked_dofs"] == ["r_elbow_flexion"] and saved["solve_targets"] is True
    assert saved["angles_deg"]["r_elbow_flexion"] == pytest.approx(60.0)


def test_a_locked_joint_stays_put_during_a_drag(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    before = settled(app)
    elbow = joint_dofs()["r_elbow"]
    a.send(gui(app.posture_panel.joint_locks["r_elbow"], True))
    wait_until(lambda: app.state.scenario.posture is not None)
    locked = settled(app)
    held = {d: angle(before, d) for d in elbow}
    for d in elbow:
        assert angle(locked, d) == pytest.approx(held[d], abs=1e-9)
    wait_until(lambda: app.posture_panel.joint_locks["r_elbow"].value is True)
    poses = [((0.38 + 0.02 * i, -0.2, 1.25 + 0.01 * i), (1.0, 0.0, 0.0, 0.0)) for i in range(1, 6)]
    drag(a, "/targets/right_hand", poses)
    wait_until(lambda: app.state.scenario.task.targets["right_hand"].position_m[0] > 0.47)
    moved = settled(app)
    assert app.state.scenario.posture.locked_dofs == list(elbow)
    for d in elbow:
        assert angle(moved, d) == pytest.approx(held[d], abs=1e-9)
    assert abs(angle(moved, "r_shoulder_flexion") - angle(locked, "r_shoulder_flexion")) > 1.0
    # freeing the joint brings back the solved posture (as without any lock)
    a.send(gui(app.posture_panel.reset_all, True))
    wait_until(lambda: app.state.scenario.posture is None)
    free = settled(app)
    assert abs(angle(free, "r_elbow_flexion") - held["r_elbow_flexion"]) > 1.0
    wait_until(lambda: app.posture_panel.joint_locks["r_elbow"].value is False)


def test_reset_joint_frees_only_that_joint(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    start = settled(app)
    a.send(gui(app.posture_panel.sliders["r_elbow_flexion"], 50.0))
    wait_until(lambda: app.state.scenario.posture is not None)
    a.send(gui(app.posture_panel.sliders["neck_flexion"], 20.0))
    wait_until(lambda: len(app.state.scenario.posture.locked_dofs) == 2)
    settled(app)
    app.posture_panel.select("r_elbow")
    a.send(gui(app.posture_panel.joint_reset, True))
    wait_until(lambda: app.state.scenario.posture.locked_dofs == ["neck_flexion"])
    after = settled(app)
    assert angle(after, "neck_flexion") == pytest.approx(20.0, abs=1e-9)
    assert angle(after, "r_elbow_flexion") != pytest.approx(50.0, abs=0.5)
    assert angle(start, "neck_flexion") != pytest.approx(20.0, abs=0.5)


def test_out_of_range_or_bad_slider_values_change_nothing(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    before = app.state.scenario
    start = a.count()
    a.send(gui(app.posture_panel.sliders["r_elbow_flexion"], 400.0))
    note = a.wait_for(
        lambda m: (
            m["type"] == "NotificationShowMessage" and "Value not accepted" in m["props"]["title"]
        ),
        TIMEOUT_S,
        start=start,
    )
    assert (
        "r_elbow_flexion angle (deg): 400 is outside the allowed range"
        in note.message["props"]["body"]
    )
    assert app.state.scenario == before


def test_clicking_a_segment_shows_its_joint_sliders(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    a.send(click_message("/human/l_thigh/mesh"))
    panel = app.posture_panel
    hip = list(joint_dofs()["l_hip"])
    wait_until(lambda: panel.joint.value == "l_hip")
    wait_until(lambda: [s.label for s in panel.slots if s.visible] == hip)
    # the slot slider edits the DOF it shows
    a.send(gui(panel.slots[0], 15.0))
    wait_until(lambda: app.state.scenario.posture is not None)
    assert app.state.scenario.posture.angles_deg == {"l_hip_flexion": 15.0}


def test_hand_orientation_turns_the_rotate_gizmo_on_and_is_solved(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    settled(app)
    giz = app.scene.gizmos["right_hand"]
    assert giz.disable_rotations
    a.send(gui(app.posture_panel.oriented["right_hand"], True))
    wait_until(lambda: app.state.scenario.task.targets["right_hand"].orientation_wxyz is not None)
    settled(app)
    wait_until(lambda: giz.disable_rotations is False)
    # turn the hand 20 degrees about the world z axis with the rotate gizmo
    half = np.radians(20.0) / 2
    turned = (float(np.cos(half)), 0.0, 0.0, float(np.sin(half)))
    base = app.state.scenario.task.targets["right_hand"]
    w0 = wxyz_to_rotation(np.asarray(base.orientation_wxyz))
    want = wxyz_to_rotation(np.asarray(turned)) @ w0

    wxyz = tuple(float(c) for c in rotation_to_wxyz(want))
    drag(a, "/targets/right_hand", [(base.position_m, wxyz)])
    wait_until(
        lambda: np.allclose(
            app.state.scenario.task.targets["right_hand"].orientation_wxyz, wxyz, atol=1e-9
        )
    )
    result = settled(app)
    got = result.kinematics.frame("right_hand").rotation
    err = np.degrees(np.arccos(np.clip((np.trace(want.T @ got) - 1) / 2, -1, 1)))
    assert err < 3.0  # solved as an orientation task (the hand turned with the gizmo)
    a.send(gui(app.posture_panel.oriented["right_hand"], False))
    wait_until(lambda: app.state.scenario.task.targets["right_hand"].orientation_wxyz is None)
    settled(app)
    wait_until(lambda: giz.disable_rotations is True)
