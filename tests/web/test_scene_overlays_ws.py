"""The EADS scene's overlays and the View panel through the websocket protocol (no browser):
hole numbers and the drilled hole, the missed-target line and distance, camera presets."""

import math
import time

import numpy as np
import pytest

from app.drill_mesh import drill_tip_world_m
from app.junction_holes import DRILLED_HOLE_MAX_DISTANCE_M, hole_numbers, hole_positions_local
from app.web.panels.view_panel import PRESETS, camera_preset
from app.web.scene import human_of
from human_model.reach import reach_envelope

from .conftest import TIMEOUT_S, wait_clients

FAR_TARGET_M = (0.38, -0.2, 2.45)
"""The hand target 2.45 m up, far above a 50th-percentile man's reach."""


def _wait_until(predicate, timeout_s=TIMEOUT_S):
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError("condition not met")
        time.sleep(0.01)


def _move_target(client, position):
    name = "/targets/right_hand"
    client.send({"type": "TransformControlsDragStartMessage", "name": name, "owner": ""})
    client.send(
        {
            "type": "TransformControlsUpdateMessage",
            "name": name,
            "wxyz": (1.0, 0.0, 0.0, 0.0),
            "position": tuple(position),
            "owner": "",
        }
    )
    client.send({"type": "TransformControlsDragEndMessage", "name": name, "owner": ""})


def _settled(app, position):
    _wait_until(lambda: app.state.scenario.task.targets["right_hand"].position_m == position)
    return app.wait_for_version(app.state.version, TIMEOUT_S)


def _last(messages, kind, name):
    found = [m for m in messages if m["type"] == kind and m.get("name") == name]
    return found[-1] if found else None


def test_the_holes_are_numbered_and_the_drilled_one_is_ringed(designer, ws_clients):
    server, app = designer
    client = ws_clients()
    client.wait_for(lambda m: m["type"] == "ReplayDoneMessage", TIMEOUT_S)
    msgs = client.messages()
    labels = {m["name"]: m["props"]["text"] for m in msgs if m["type"] == "LabelMessage"}
    for number in hole_numbers():
        assert labels[f"/overlays/holes/label_{number}"].split(" ")[0] == str(number)
    # the drilled hole: the nearest to the bit tip, recomputed from Pinocchio's hand placement
    scenario = app.state.scenario
    human = human_of(scenario.worker)
    grip = human.effector_placement(app.latest.assessment.q, "right_hand")
    tip = drill_tip_world_m(grip.rotation, grip.translation)
    holes_obj = next(
        o for o in scenario.workstation.objects if o.builtin == "fuselage_junction_holes"
    )
    holes = hole_positions_local() + np.asarray(holes_obj.position_m)
    nearest = int(np.argmin(np.linalg.norm(holes - tip, axis=1)))
    assert np.linalg.norm(holes[nearest] - tip) < 0.05  # the drill is at the skin
    drilled = app.scene.overlays.holes.drilled
    assert drilled == nearest
    ring = app.scene.overlays.holes.ring
    assert ring.visible
    assert np.linalg.norm(np.asarray(ring.position) - holes[nearest]) < 0.05
    # odd numbers and the drilled hole are labelled, the other even ones not
    for k, number in enumerate(hole_numbers()):
        label = app.scene.overlays.holes.labels[k]
        assert label.visible == (number % 2 == 1 or k == drilled)
        assert label.text == (f"{number} · drilling" if k == drilled else str(number))


def test_a_missed_target_shows_the_line_and_distance_and_a_reached_one_hides_them(
    designer, ws_clients
):
    server, app = designer
    client = ws_clients()
    wait_clients(server, 1)
    assert "right_hand" not in app.scene.overlays.lines  # reached: nothing drawn yet
    start = client.count()
    _move_target(client, FAR_TARGET_M)
    result = _settled(app, FAR_TARGET_M)
    residual = result.assessment.posture.residuals["right_hand"].position_m
    assert residual > 0.3
    line = app.scene.overlays.lines["right_hand"]
    assert line.line.visible and line.label.visible and line.mark.visible
    assert np.asarray(line.mark.position) == pytest.approx(FAR_TARGET_M, abs=1e-6)
    expected = f"{residual * 1000:.0f} mm out of reach"
    assert line.label.text == expected
    hand = human_of(app.state.scenario.worker).effector_placement(result.assessment.q, "right_hand")
    points = np.asarray(line.line.points)[0]
    assert points[0] == pytest.approx(hand.translation, abs=1e-5)
    assert points[1] == pytest.approx(FAR_TARGET_M, abs=1e-6)
    assert math.dist(points[0], points[1]) == pytest.approx(residual, abs=1e-5)
    # the browser was told: the line and label exist, with the distance as text
    root = "/overlays/unreached/right_hand"
    client.wait_for(
        lambda m: m["type"] == "LabelMessage" and m["name"] == f"{root}/distance", TIMEOUT_S, start
    )
    client.wait_for(
        lambda m: (
            m["type"] == "SceneNodeUpdateMessage"
            and m["name"] == f"{root}/distance"
            and m["updates"].get("text") == expected
        ),
        TIMEOUT_S,
        start,
    )
    # back at the hole: hidden
    start = client.count()
    _move_target(client, (0.38, -0.2, 1.25))
    _settled(app, (0.38, -0.2, 1.25))
    assert not line.line.visible and not line.label.visible and not line.mark.visible
    hidden = client.wait_for(
        lambda m: m["type"] == "SetSceneNodeVisibilityMessage" and m["name"] == f"{root}/line",
        TIMEOUT_S,
        start,
    )
    assert hidden.message["visible"] is False


def test_the_camera_buttons_move_only_the_clicking_browsers_camera(designer, ws_clients):
    server, app = designer
    a, b = ws_clients(), ws_clients()
    wait_clients(server, 2)
    placements = app.scene.overlays.placements
    for name in PRESETS:
        start_a, start_b = a.count(), b.count()
        button = app.view_panel.buttons[name]
        a.send({"type": "GuiUpdateMessage", "uuid": button._impl.uuid, "updates": {"value": True}})
        want = camera_preset(name, placements)
        got = a.wait_for(
            lambda m, want=want: (
                m["type"] == "SetCameraLookAtMessage"
                and m["look_at"] == pytest.approx(want.look_at_m)
            ),
            TIMEOUT_S,
            start_a,
        )
        assert got is not None
        position = _last(a.messages(start_a), "SetCameraPositionMessage", None)
        assert position is not None and position["position"] == pytest.approx(want.position_m)
        assert not [m for m in b.messages(start_b) if m["type"].startswith("SetCamera")]
    eye = camera_preset("Worker's eyes", placements)
    head = placements["head"]
    assert eye.position_m == pytest.approx(head.translation)
    gaze = np.subtract(eye.look_at_m, eye.position_m)
    assert gaze / np.linalg.norm(gaze) == pytest.approx(head.rotation[:, 0])


def test_the_reach_envelope_toggle_draws_the_hull_at_the_trunk(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    start = a.count()
    a.send(
        {
            "type": "GuiUpdateMessage",
            "uuid": app.view_panel.envelope._impl.uuid,
            "updates": {"value": True},
        }
    )
    a.wait_for(
        lambda m: m["type"] == "MeshMessage" and m["name"] == "/overlays/reach/hull",
        TIMEOUT_S,
        start,
    )
    reach = app.scene.overlays.reach
    _wait_until(lambda: reach.enabled)
    # the hand of the shown posture is inside the hull
    human = human_of(app.state.scenario.worker)
    q = app.latest.assessment.q
    env = reach_envelope(human)
    kin_base = app.latest.assessment.kinematics.joint_placement(env.base_joint_id)
    hand = human.effector_placement(q, "right_hand").translation
    local = kin_base.rotation.T @ (hand - kin_base.translation)
    assert env.contains(local[None, :], tolerance_m=0.01)[0]


def test_moving_the_drill_to_another_hole_moves_the_ring(designer, ws_clients):
    server, app = designer
    client = ws_clients()
    wait_clients(server, 1)
    before = app.scene.overlays.holes.drilled
    # the grip 0.30 m in front of the hole at -8 deg, as the default is for 0 deg
    a = np.radians(-8.0)
    hole = np.array([2.66 - 1.98 * np.cos(a), -0.2, 1.25 + 1.98 * np.sin(a)])
    grip = tuple(float(c) for c in hole - 0.30 * np.array([np.cos(a), 0.0, -np.sin(a)]))
    _move_target(client, grip)
    result = _settled(app, grip)
    human = human_of(app.state.scenario.worker)
    placement = human.effector_placement(result.assessment.q, "right_hand")
    tip = drill_tip_world_m(placement.rotation, placement.translation)
    holes = hole_positions_local() + np.array([2.66, -0.2, 1.25])
    distances = np.linalg.norm(holes - tip, axis=1)
    nearest = int(np.argmin(distances))
    # position-only IK: the forearm (so the bit) is not aimed, but here the tip is at the skin
    assert distances[nearest] < DRILLED_HOLE_MAX_DISTANCE_M
    assert app.scene.overlays.holes.drilled == nearest != before
    labels = app.scene.overlays.holes.labels
    assert labels[nearest].text.endswith("drilling") and labels[nearest].visible
    assert labels[before].text == str(hole_numbers()[before])
