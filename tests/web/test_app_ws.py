"""The designer through the websocket protocol, as browsers drive it (no browser)."""

import io
import json
import time
import uuid

import pytest
import trimesh
import viser._messages as vm

from app.scenario.io import scenario_to_json
from app.web import start_app
from app.web.studies import AUTOSAVE_NAME
from app.web.viser_internals import gui_uuid
from app.web.wsclient import upload_messages

from .conftest import TIMEOUT_S, wait_clients
from .ws_messages import click_message


def _gizmo(name, position, phase="update"):
    kinds = {
        "start": "TransformControlsDragStartMessage",
        "end": "TransformControlsDragEndMessage",
    }
    if phase in kinds:
        return {"type": kinds[phase], "name": name, "owner": ""}
    return {
        "type": "TransformControlsUpdateMessage",
        "name": name,
        "wxyz": (1.0, 0.0, 0.0, 0.0),
        "position": tuple(position),
        "owner": "",
    }


def _gui(handle, value):
    return {"type": "GuiUpdateMessage", "uuid": handle._impl.uuid, "updates": {"value": value}}


def _drag(client, name, positions):
    client.send(_gizmo(name, positions[0], "start"))
    for p in positions:
        client.send(_gizmo(name, p))
    client.send(_gizmo(name, positions[-1], "end"))


def _wait_until(predicate, timeout_s=TIMEOUT_S):
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError("condition not met")
        time.sleep(0.01)


def _note(title_part):
    def match(m):
        return m["type"] == "NotificationShowMessage" and title_part in m["props"]["title"]

    return match


def _shoulder(app):
    return app.latest.assessment.dof("r_shoulder_flexion")


def test_a_new_browser_receives_the_current_study(designer, ws_clients):
    server, app = designer
    client = ws_clients()
    client.wait_for(lambda m: m["type"] == "ReplayDoneMessage", TIMEOUT_S)
    msgs = client.messages()
    meshes = {m["name"] for m in msgs if m["type"] == "MeshMessage"}
    assert {"/human/r_upper_arm/mesh", "/workstation/object_0/part_0", "/tool/mesh"} <= meshes
    gizmos = {m["name"] for m in msgs if m["type"] == "TransformControlsMessage"}
    effectors = ("right_hand", "left_hand", "right_foot", "left_foot")
    assert gizmos == {f"/targets/{e}" for e in effectors} | {"/placement/gizmo"}


def test_dragging_the_hand_gizmo_solves_ik_and_broadcasts_to_every_browser(designer, ws_clients):
    server, app = designer
    a, b = ws_clients(), ws_clients()
    wait_clients(server, 2)
    before = _shoulder(app)
    hand_before = app.latest.assessment.q.copy()
    start_b = b.count()
    v0 = app.state.version
    # reach 12 cm further forward (x): the drill's weight and thrust act further out
    _drag(a, "/targets/right_hand", [(0.38 + 0.03 * i, -0.2, 1.25) for i in range(1, 5)])
    _wait_until(lambda: app.state.scenario.task.targets["right_hand"].position_m[0] > 0.49)
    result = app.wait_for_version(app.state.version, TIMEOUT_S, population=True)
    assert result.request.version > v0
    after = _shoulder(app)
    assert after.torque_Nm > before.torque_Nm + 2.0
    assert after.relative_load > before.relative_load
    assert not (app.latest.assessment.q == hand_before).all()
    # the other browser gets the gizmo pose and the moved hand
    b.wait_for(
        lambda m: (
            m["type"] == "SetPositionMessage"
            and m["name"] == "/targets/right_hand"
            and m["position"][0] > 0.49
        ),
        TIMEOUT_S,
        start=start_b,
    )
    b.wait_for(
        lambda m: m["type"] == "SetPositionMessage" and m["name"] == "/human/r_hand",
        TIMEOUT_S,
        start=start_b,
    )
    assert f"{after.torque_Nm:.1f}" in app.results_panel.table.content


def test_out_of_range_gui_values_are_refused_and_the_input_restored(designer, ws_clients):
    server, app = designer
    a, b = ws_clients(), ws_clients()
    wait_clients(server, 2)
    mass = app.task_panel.tool_mass
    before = app.state.scenario
    start_a, start_b = a.count(), b.count()
    a.send(_gui(mass, 999.0))
    note = a.wait_for(_note("Value not accepted"), TIMEOUT_S, start=start_a)
    assert "outside the allowed range 0 to 50" in note.message["props"]["body"]
    assert app.state.scenario == before
    _wait_until(lambda: mass.value == before.task.tool.mass_kg)
    b.wait_for(
        lambda m: (
            m["type"] == "GuiUpdateMessage"
            and m["uuid"] == mass._impl.uuid
            and m["updates"].get("value") == before.task.tool.mass_kg
        ),
        TIMEOUT_S,
        start=start_b,
    )


def test_a_gui_edit_changes_the_results_for_everyone(designer, ws_clients):
    server, app = designer
    a, b = ws_clients(), ws_clients()
    wait_clients(server, 2)
    before = _shoulder(app).torque_Nm
    start_b = b.count()
    a.send(_gui(app.task_panel.tool_mass, 3.0))
    _wait_until(lambda: app.state.scenario.task.tool.mass_kg == 3.0)
    app.wait_for_version(app.state.version, TIMEOUT_S, population=True)
    after = _shoulder(app).torque_Nm
    assert after < before - 3.0  # 2 kg less, about 0.3 m from the shoulder
    table_uuid = app.results_panel.table._impl.uuid
    b.wait_for(
        lambda m: (
            m["type"] == "GuiUpdateMessage"
            and m["uuid"] == table_uuid
            and f"{after:.1f}" in str(m["updates"])
        ),
        TIMEOUT_S,
        start=start_b,
    )


def test_wrongly_typed_values_change_nothing(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    before = app.state.scenario
    a.send(_gui(app.task_panel.tool_mass, "not-a-number"))
    a.send(_gui(app.worker_panel.sex, "robot"))
    a.send(_gizmo("/targets/right_hand", (float("nan"), 0.0, 1.0)))
    a.send(_gui(app.task_panel.thrust, 60.0))  # a valid edit after the bad ones
    _wait_until(lambda: app.state.scenario.task.hand_loads[0].force_N[0] == 60.0)
    s = app.state.scenario
    assert s.worker == before.worker and s.task.tool == before.task.tool
    assert s.task.targets == before.task.targets


def test_even_a_socket_that_never_sent_a_camera_message_is_clamped(designer, ws_clients):
    # viser fires gizmo callbacks for any socket (not only registered clients), so the
    # server-side clamp is what protects the study
    server, app = designer
    sneaky = ws_clients(send_camera=False)
    sneaky.wait_for(lambda m: m["type"] == "ReplayDoneMessage", TIMEOUT_S)
    sneaky.send(_gizmo("/targets/right_hand", (99.0, -0.2, -40.0), "start"))
    sneaky.send(_gizmo("/targets/right_hand", (99.0, -0.2, -40.0)))
    _wait_until(lambda: app.state.scenario.task.targets["right_hand"].position_m[0] != 0.38)
    assert app.state.scenario.task.targets["right_hand"].position_m == (3.0, -0.2, 0.0)


def test_the_share_tunnel_is_gone(designer, ws_clients):
    server, _app = designer
    client = ws_clients()
    client.wait_for(lambda m: m["type"] == "ReplayDoneMessage", TIMEOUT_S)
    themes = [m for m in client.messages() if m["type"] == "ThemeConfigurationMessage"]
    assert themes and themes[-1]["show_share_button"] is False
    handlers = server._websock_server._incoming_handlers  # private: what the server answers
    for message in (vm.ShareUrlRequest, vm.ShareUrlDisconnect):
        assert not handlers.get(message)


def test_every_change_autosaves_and_a_restart_resumes(designer, ws_clients, tmp_path):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    a.send(_gui(app.worker_panel.sex, "female"))
    path = app.store.autosave_path
    _wait_until(lambda: path.exists() and '"female"' in path.read_text())
    assert app.state.scenario.worker.sex == "female"
    server2, app2 = start_app(None, app.store.studies_dir, port=0)
    try:
        assert app2.state.scenario == app.state.scenario
        assert "Resumed" in app2.study_panel.status.content
    finally:
        app2.stop()
        server2.stop()


def test_save_as_names_a_file_inside_the_studies_folder(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    panel = app.study_panel
    a.send(_gui(panel.name, "../../escape attempt"))
    _wait_until(lambda: panel.name.value == "../../escape attempt")
    a.send(_gui(panel.save_as, True))
    saved = app.store.studies_dir / "escape attempt.json"
    _wait_until(saved.exists)
    assert json.loads(saved.read_text())["name"] == app.state.scenario.name
    assert not (app.store.studies_dir.parent.parent / "escape attempt.json").exists()
    _wait_until(lambda: "escape attempt.json" in panel.studies.options)


def test_loading_a_bad_file_shows_the_error_and_keeps_the_study(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    panel = app.study_panel
    bad = scenario_to_json(app.state.scenario).replace('"n_cycles": 5', '"n_cycles": -1')
    (app.store.studies_dir / "broken.json").write_text(bad)
    panel.refresh()
    before, version = app.state.scenario, app.state.version
    start = a.count()
    a.send(_gui(panel.studies, "broken.json"))
    _wait_until(lambda: panel.studies.value == "broken.json")
    a.send(_gui(panel.load, True))
    note = a.wait_for(_note("kept"), TIMEOUT_S, start=start)
    assert "n_cycles" in note.message["props"]["body"]
    assert "current one is kept" in note.message["props"]["title"]
    assert app.state.scenario == before and app.state.version == version
    # an uploaded bad study too
    start = a.count()
    for msg in upload_messages(panel.upload_study._impl.uuid, str(uuid.uuid4()), "x.json", b"{"):
        a.send(msg)
    note = a.wait_for(_note("kept"), TIMEOUT_S, start=start)
    assert "invalid JSON" in note.message["props"]["body"]
    assert app.state.scenario == before


def test_loading_a_good_study_replaces_it_for_everyone(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    panel = app.study_panel
    other = app.state.scenario.model_copy(update={"name": "other study"})
    text = scenario_to_json(other).replace('"mass_kg": 5.0', '"mass_kg": 2.0')
    for msg in upload_messages(
        panel.upload_study._impl.uuid, str(uuid.uuid4()), "o.json", text.encode()
    ):
        a.send(msg)
    _wait_until(lambda: app.state.scenario.name == "other study")
    _wait_until(lambda: app.task_panel.tool_mass.value == 2.0)


def test_uploading_a_mesh_adds_an_object_with_a_placement_gizmo(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    buf = io.BytesIO()
    trimesh.creation.box(extents=(0.3, 0.3, 0.3)).export(buf, file_type="stl")
    uid = app.study_panel.upload_mesh._impl.uuid
    n = len(app.state.scenario.workstation.objects)
    for msg in upload_messages(uid, str(uuid.uuid4()), "../../bracket.stl", buf.getvalue()):
        a.send(msg)
    _wait_until(lambda: len(app.state.scenario.workstation.objects) == n + 1)
    obj = app.state.scenario.workstation.objects[n]
    assert obj.file == "meshes/bracket.stl"
    assert (app.store.studies_dir / "meshes" / "bracket.stl").is_file()
    panel = app.workstation_panel
    _wait_until(lambda: panel.selection.value == "bracket" and panel.gizmo.visible)
    _drag(a, "/placement/gizmo", [(1.0, 0.5, 0.2), (1.2, 0.5, 99.0)])
    _wait_until(lambda: app.state.scenario.workstation.objects[n].position_m == (1.2, 0.5, 2.5))
    # not a mesh: refused with a message, the study keeps its objects
    start = a.count()
    for msg in upload_messages(uid, str(uuid.uuid4()), "junk.ply", b"garbage"):
        a.send(msg)
    note = a.wait_for(_note("Mesh not imported"), TIMEOUT_S, start=start)
    assert "Mesh not imported" in note.message["props"]["title"]
    assert len(app.state.scenario.workstation.objects) == n + 1


def test_clicking_a_segment_selects_its_joint_for_the_plots(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    a.send(click_message("/human/r_shank/mesh"))
    _wait_until(lambda: app.state.selected_joint == "r_knee")
    _wait_until(lambda: "r_knee" in app.fatigue_panel.text.content)
    assert app.fatigue_panel.joint.value == "r_knee"
    # a joint outside the three most loaded gets its curve from the pipeline too
    app.select_joint("l_ankle")
    assert "l_ankle" in app.fatigue_panel.text.content


def test_the_worker_panel_preset_switches_to_a_small_woman(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    a.send(_gui(app.worker_panel.presets, "5th % woman"))
    _wait_until(lambda: app.state.scenario.worker.sex == "female")
    result = app.wait_for_version(app.state.version, TIMEOUT_S)
    assert result.assessment.worker.stature_m < 1.6
    assert app.worker_panel.sex.value == "female"


def test_presentation_mode_enlarges_labels(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    a.send(_gui(app.presentation, True))
    _wait_until(lambda: app.scene.font_scale == 2.0)
    with app.scene._lock:  # set_font_scale holds it while it rescales the labels
        assert app.scene._labels
        assert all(label.font_screen_scale == 2.0 for label in app.scene._labels)


def test_autosave_file_is_written_atomically(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    a.send(_gui(app.task_panel.cycles, 7))
    _wait_until(
        lambda: app.store.saves >= 1 and '"n_cycles": 7' in app.store.autosave_path.read_text()
    )
    leftovers = [p.name for p in app.store.studies_dir.iterdir() if p.name.endswith(".tmp")]
    assert leftovers == []
    assert AUTOSAVE_NAME in {p.name for p in app.store.studies_dir.iterdir()}


def test_a_reconnecting_browser_gets_the_edited_study(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    a.send(_gui(app.task_panel.tool_mass, 3.5))
    _wait_until(lambda: app.state.scenario.task.tool.mass_kg == 3.5)
    result = app.wait_for_version(app.state.version, TIMEOUT_S)
    a.close()
    again = ws_clients()
    again.wait_for(lambda m: m["type"] == "ReplayDoneMessage", TIMEOUT_S)
    msgs = again.messages()
    uuid_mass = app.task_panel.tool_mass._impl.uuid
    values = [m["value"] for m in msgs if m.get("uuid") == uuid_mass and "value" in m]
    values += [
        m["updates"]["value"]
        for m in msgs
        if m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid_mass and "value" in m["updates"]
    ]
    assert values[-1] == 3.5
    torque = result.assessment.dof("r_shoulder_flexion").torque_Nm
    table = [m for m in msgs if m.get("uuid") == app.results_panel.table._impl.uuid]
    assert f"{torque:.1f}" in str(table[-1])


def test_exports_go_to_the_browser_that_asked(designer, ws_clients):
    server, app = designer
    a, b = ws_clients(), ws_clients()
    wait_clients(server, 2)
    start_a, start_b = a.count(), b.count()
    a.send(_gui(app.study_panel.export_csv, True))
    msg = a.wait_for(
        lambda m: m["type"] == "FileTransferStartDownload", TIMEOUT_S, start=start_a
    ).message
    assert msg["filename"] == "dofs.csv"
    part = a.wait_for(lambda m: m["type"] == "FileTransferPart", TIMEOUT_S, start=start_a)
    assert part.message["content"].startswith(b"name,group,torque_Nm")
    a.send(_gui(app.study_panel.export_json, True))
    a.wait_for(
        lambda m: m["type"] == "FileTransferStartDownload" and m["filename"] == "assessment.json",
        TIMEOUT_S,
        start=start_a,
    )
    assert not any(m["type"] == "FileTransferStartDownload" for m in b.messages(start_b))


def test_reset_returns_to_the_starting_study(designer, ws_clients):
    server, app = designer
    initial = app.state.scenario
    a = ws_clients()
    wait_clients(server, 1)
    a.send(_gui(app.task_panel.tool_mass, 1.0))
    _drag(a, "/targets/right_hand", [(0.45, -0.2, 1.3)])
    _wait_until(
        lambda: app.state.scenario.task.targets["right_hand"].position_m == (0.45, -0.2, 1.3)
    )
    a.send(_gui(app.study_panel.reset, True))
    _wait_until(lambda: app.state.scenario == initial)
    _wait_until(lambda: app.task_panel.tool_mass.value == 5.0)
    _wait_until(lambda: tuple(app.scene.gizmos["right_hand"].position) == (0.38, -0.2, 1.25))


def test_an_edit_and_a_reset_sent_at_once_land_in_the_order_sent(designer, ws_clients):
    server, app = designer
    initial = app.state.scenario
    a = ws_clients()
    wait_clients(server, 1)
    sources = []
    app.state.subscribe(lambda change: sources.append(change.source))
    mass_input = app.ctx.pending._input_locks[gui_uuid(app.task_panel.tool_mass)]
    with mass_input:  # the edit's callback waits here, as a slow callback would
        a.send(_gui(app.task_panel.tool_mass, 1.0))
        a.send(_gui(app.study_panel.reset, True))  # no wait between the two
        time.sleep(0.3)  # on viser's own pool the reset would run and land meanwhile
        assert sources == []
    _wait_until(lambda: len(sources) == 2)
    assert sources[0] == "gui:tool_mass" and app.state.scenario == initial
    _wait_until(lambda: app.task_panel.tool_mass.value == 5.0)


def test_reaching_further_shortens_the_endurance_shown(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    assert "fails at 209 s" in app.summary.content
    _drag(a, "/targets/right_hand", [(0.45, -0.2, 1.25), (0.5, -0.2, 1.25)])
    _wait_until(lambda: app.state.scenario.task.targets["right_hand"].position_m[0] == 0.5)
    result = app.wait_for_version(app.state.version, TIMEOUT_S, population=True)
    top = result.assessment.joints[0]
    assert top.joint == "r_shoulder" and top.ma.endurance_s < 150
    assert f"fails at {top.ma.endurance_s:.0f} s" in app.summary.content


def test_moving_all_objects_lowers_the_panel_and_its_holes_together(designer, ws_clients):
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    panel = app.workstation_panel
    a.send(_gui(panel.selection, "all objects"))
    _wait_until(lambda: panel.gizmo.visible)
    start = tuple(float(c) for c in panel.gizmo.position)
    before = [o.position_m for o in app.state.scenario.workstation.objects]
    assert start == pytest.approx(tuple(sum(p[i] for p in before) / len(before) for i in range(3)))
    lower = (start[0], start[1], start[2] - 0.15)
    _drag(a, "/placement/gizmo", [start, lower])
    # the panel and its holes go down together; the floor plate stays on the floor (z >= 0)
    _wait_until(
        lambda: all(
            o.position_m[2] == pytest.approx(max(p[2] - 0.15, 0.0))
            for o, p in zip(app.state.scenario.workstation.objects, before, strict=True)
        )
    )
    app.wait_for_version(app.state.version, TIMEOUT_S)
    assert app.scene.workstation.objects[0].frame.position[2] == pytest.approx(1.10)


def test_result_listeners_get_each_result_once_it_is_shown(designer, ws_clients):
    server, app = designer
    seen = []

    def listener(result):
        shoulder = result.assessment.dof("r_shoulder_flexion")
        shown = f"{shoulder.torque_Nm:.1f}" in app.results_panel.table.content
        seen.append((result.request.version, result.request.live, app.latest is result, shown))

    app.subscribe_results(listener)
    client = ws_clients()
    wait_clients(server, 1)
    v0 = app.state.version
    name = "/targets/right_hand"
    client.send(_gizmo(name, (0.42, -0.2, 1.25), "start"))
    client.send(_gizmo(name, (0.42, -0.2, 1.25)))
    _wait_until(lambda: any(live for _v, live, *_ in seen))  # a mid-drag result
    client.send(_gizmo(name, (0.46, -0.2, 1.25)))
    client.send(_gizmo(name, (0.46, -0.2, 1.25), "end"))
    _wait_until(lambda: app.state.scenario.task.targets["right_hand"].position_m[0] > 0.45)
    app.wait_for_version(app.state.version, TIMEOUT_S, population=True)
    _wait_until(lambda: any(v == app.state.version and not live for v, live, *_ in seen))
    assert all(latest and shown for _v, _live, latest, shown in seen)  # after the GUI write
    versions = [v for v, *_ in seen]
    assert versions == sorted(versions) and versions[0] > v0
