"""The Workstation panel with a real CAD upload over the websocket: the unit decision shown
and changed in one click, parts hidden, placement helpers, and pick-a-target on a surface."""

import time
from pathlib import Path

import numpy as np
import pytest

from app.web.edits import tool_axis_wxyz
from app.web.wsclient import upload_messages
from app.workstation import FUSELAGE_RADIUS_M
from human_model.transforms import wxyz_to_rotation

from .conftest import TIMEOUT_S, wait_clients
from .test_app_ws import _gui, _note, _wait_until
from .ws_messages import click_message

REALDATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "realdata" / "cad"
TABLE = REALDATA / "makerspace_machineryTable.stl"


def _upload(app, client, path: Path) -> int:
    n = len(app.state.scenario.workstation.objects)
    for m in upload_messages(
        app.study_panel.upload_mesh._impl.uuid, f"t-{path.name}", path.name, path.read_bytes()
    ):
        client.send(m)
    _wait_until(lambda: len(app.state.scenario.workstation.objects) == n + 1)
    return n


def _drawn(app, index, predicate):
    def ok():
        shown = app.scene.workstation.shown(index)
        return shown is not None and predicate(shown)

    _wait_until(ok)
    return app.scene.workstation.shown(index)


def _click(name, origin, direction):
    return click_message(name, origin, direction)


@pytest.fixture()
def table(designer, ws_clients):
    server, app = designer
    client = ws_clients()
    wait_clients(server, 1)
    start = client.count()
    index = _upload(app, client, TABLE)
    note = client.wait_for(_note("Mesh imported: read as millimetres"), TIMEOUT_S, start=start)
    assert "cad_units" not in note.message["props"]["body"]  # words, not codes, for people
    app.wait_for_version(app.state.version, TIMEOUT_S)
    return app, client, index


def test_an_uploaded_millimetre_table_is_read_as_millimetres_and_stands_on_the_floor(table):
    app, _client, index = table
    obj = app.state.scenario.workstation.objects[index]
    assert (obj.units, obj.resolved_units, obj.resolved_up) == ("auto", "mm", "z")
    panel = app.workstation_panel
    assert panel.selection.value == obj.name
    _wait_until(lambda: "read as millimetres: 1.80 x 0.73 x 0.78 m" in panel.import_info.content)
    assert "160 faces" in panel.import_info.content and "2 parts" in panel.import_info.content
    low, high = app.scene.workstation.world_bounds(index, obj)
    assert low[2] == pytest.approx(0.0, abs=1e-6)  # on the floor
    np.testing.assert_allclose(high - low, [1.80, 0.725, 0.78], atol=1e-4)


def test_one_click_changes_the_unit_and_the_mesh_rescales_in_place(table):
    app, client, index = table
    panel = app.workstation_panel
    client.send(_gui(panel.units, "cm"))
    _wait_until(lambda: app.state.scenario.workstation.objects[index].units == "cm")
    obj = app.state.scenario.workstation.objects[index]
    assert obj.resolved_units == "cm"
    shown = _drawn(app, index, lambda s: s.imported is not None and s.imported.units == "cm")
    np.testing.assert_allclose(shown.imported.extents_m, [18.0, 7.25, 7.8], atol=1e-3)
    _wait_until(lambda: "read as centimetres: 18.00 x 7.25 x 7.80 m" in panel.import_info.content)
    # metres would make it 1.8 km: refused, the study keeps centimetres
    version = app.state.version
    start = client.count()
    client.send(_gui(panel.units, "m"))
    note = client.wait_for(_note("Units not changed"), TIMEOUT_S, start=start)
    assert "1800 m across" in note.message["props"]["body"]
    assert app.state.version == version
    assert app.state.scenario.workstation.objects[index].units == "cm"
    _wait_until(lambda: panel.units.value == "cm")


def test_parts_are_listed_and_hideable(table):
    app, client, index = table
    panel = app.workstation_panel
    shown = _drawn(app, index, lambda s: len(s.part_names) == 2)
    assert tuple(panel.part.options) == shown.part_names
    first = shown.part_names[0]
    client.send(_gui(panel.part, first))
    _wait_until(lambda: panel.part.value == first)
    client.send(_gui(panel.toggle_part, True))
    _wait_until(lambda: app.state.scenario.workstation.objects[index].hidden_parts == (first,))
    _wait_until(lambda: shown.handles[0].visible is False)
    assert shown.handles[1].visible is True
    client.send(_gui(panel.toggle_part, True))
    _wait_until(lambda: app.state.scenario.workstation.objects[index].hidden_parts == ())


def test_placement_helpers_turn_put_in_front_and_on_the_floor(table):
    app, client, index = table
    panel = app.workstation_panel
    objects = lambda: app.state.scenario.workstation.objects  # noqa: E731
    before = objects()[index].orientation_wxyz
    client.send(_gui(panel.rotate, "x"))
    _wait_until(lambda: objects()[index].orientation_wxyz != before)
    w, x, y, z = objects()[index].orientation_wxyz
    assert (w, x) == pytest.approx((np.sqrt(0.5), np.sqrt(0.5))) and (y, z) == pytest.approx((0, 0))
    low, high = app.scene.workstation.world_bounds(index, objects()[index])
    np.testing.assert_allclose(high - low, [1.80, 0.78, 0.725], atol=1e-4)  # on its side
    client.send(_gui(panel.floor, True))
    _wait_until(
        lambda: (
            app.scene.workstation.world_bounds(index, objects()[index])[0][2]
            == pytest.approx(0.0, abs=1e-6)
        )
    )
    client.send(_gui(panel.front, True))

    def in_front():
        lo, hi = app.scene.workstation.world_bounds(index, objects()[index])
        return lo[0] == pytest.approx(0.35, abs=1e-6) and (lo[1] + hi[1]) / 2 == pytest.approx(
            0.0, abs=1e-6
        )

    _wait_until(in_front)


def test_pick_mode_puts_the_right_hand_target_on_the_clicked_surface(table):
    app, client, index = table
    panel = app.workstation_panel
    client.send(_gui(panel.front, True))  # the table top in reach, 0.35 m ahead
    obj_ok = lambda: app.scene.workstation.world_bounds(  # noqa: E731
        index, app.state.scenario.workstation.objects[index]
    )
    _wait_until(lambda: obj_ok()[0][0] == pytest.approx(0.35, abs=1e-6))
    app.wait_for_version(app.state.version, TIMEOUT_S)
    obj = app.state.scenario.workstation.objects[index]
    # aim inside an upward-facing top triangle, near one of its corners, close to the worker
    shown = app.scene.workstation.shown(index)
    part = shown.parts[0]
    up = (part.face_normals[:, 2] > 0.99) & (part.triangles_center[:, 2] > part.bounds[1][2] - 1e-6)
    tri = part.triangles[up] * obj.scale + np.asarray(obj.position_m)  # (n, 3 corners, 3)
    near_corners = np.concatenate(
        [0.8 * tri[:, k] + 0.1 * tri[:, (k + 1) % 3] + 0.1 * tri[:, (k + 2) % 3] for k in range(3)]
    )
    aim = near_corners[np.argmin(np.linalg.norm(near_corners - [0.45, 0.0, 0.78], axis=1))]
    assert aim[2] == pytest.approx(0.78, abs=1e-4)
    origin = aim + np.array([-0.2, -0.1, 0.8])  # from above, in front: nothing in between
    # pick mode off: a click changes nothing
    version = app.state.version
    client.send(_click(f"/workstation/object_{index}/part_0", origin, aim - origin))
    time.sleep(0.5)  # callbacks run in viser's thread pool: let the click's finish first
    assert app.state.version == version
    client.send(_gui(panel.pick_mode, True))
    _wait_until(lambda: panel.pick_mode.value is True)
    client.send(_click(f"/workstation/object_{index}/part_0", origin, aim - origin))
    _wait_until(
        lambda: np.allclose(
            app.state.scenario.task.targets["right_hand"].position_m, aim, atol=1e-6
        )
    )
    picked = f"right_hand target at ({aim[0]:.3f}, {aim[1]:.3f}, {aim[2]:.3f})"
    _wait_until(lambda: picked in panel.pick_info.content)
    result = app.wait_for_version(app.state.version, TIMEOUT_S)
    residual = result.assessment.posture.residuals["right_hand"].position_m
    assert residual < 0.02  # the posture follows: the hand reaches the picked point
    gizmo = app.scene.gizmos["right_hand"]
    np.testing.assert_allclose(gizmo.position, aim, atol=1e-6)


def test_pick_works_on_the_built_in_fuselage_section(designer, ws_clients):
    server, app = designer
    client = ws_clients()
    wait_clients(server, 1)
    objects = app.state.scenario.workstation.objects
    index = next(i for i, o in enumerate(objects) if o.builtin == "fuselage_section")
    panel = app.workstation_panel
    client.send(_gui(panel.pick_mode, True))
    client.send(_gui(panel.pick_effector, "left_hand"))
    _wait_until(lambda: panel.pick_effector.value == "left_hand")
    # the skin's outer face (radius 1.98 + 0.02 m) faces the worker; aim 5 cm below its axis
    origin, direction = (0.0, 0.1, 1.2), (1.0, 0.0, 0.0)
    client.send(_click(f"/workstation/object_{index}/part_0", origin, direction))
    _wait_until(lambda: "left_hand" in app.state.scenario.task.targets)
    x, y, z = app.state.scenario.task.targets["left_hand"].position_m
    assert y == pytest.approx(0.1) and z == pytest.approx(1.2)
    centre_x = objects[index].position_m[0]
    radius = FUSELAGE_RADIUS_M + 0.02
    expected = centre_x - radius * np.sqrt(1 - (0.05 / radius) ** 2)
    assert x == pytest.approx(expected, abs=1e-3)  # the 2.5 degree facets sag < 0.5 mm


def test_the_tool_axis_can_follow_the_surface_normal(designer, ws_clients):
    server, app = designer
    client = ws_clients()
    wait_clients(server, 1)
    objects = app.state.scenario.workstation.objects
    index = next(i for i, o in enumerate(objects) if o.builtin == "fuselage_section")
    panel = app.workstation_panel
    client.send(_gui(panel.pick_mode, True))
    client.send(_gui(panel.pick_normal, True))
    _wait_until(lambda: panel.pick_mode.value is True and panel.pick_normal.value is True)
    client.send(_click(f"/workstation/object_{index}/part_0", (0.0, -0.3, 1.3), (1.0, 0.0, 0.0)))
    _wait_until(
        lambda: (
            app.state.scenario.task.targets["right_hand"].orientation_wxyz is not None
            and app.state.scenario.task.targets["right_hand"].position_m[1] == pytest.approx(-0.3)
        )
    )
    target = app.state.scenario.task.targets["right_hand"]
    rotation = wxyz_to_rotation(np.asarray(target.orientation_wxyz))
    # the skin's outward normal at (x, -0.3, 1.3) points back at the worker: -x, tilted up
    # by asin(0.05 / 2.0); the hand's +z follows it, so the bit (-z) points into the skin
    radius = FUSELAGE_RADIUS_M + 0.02
    expected = np.array([-np.sqrt(1 - (0.05 / radius) ** 2), 0.0, 0.05 / radius])
    np.testing.assert_allclose(rotation[:, 2], expected, atol=0.02)


def test_tool_axis_rotation_takes_z_to_the_normal():
    for normal in ([1, 0, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [1, 2, -3]):
        n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
        rotation = wxyz_to_rotation(np.asarray(tool_axis_wxyz(normal)))
        np.testing.assert_allclose(rotation[:, 2], n, atol=1e-12)
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
