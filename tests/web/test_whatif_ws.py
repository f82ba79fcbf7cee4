"""The What-if tab through the websocket protocol: sweeps and heat maps driven as a browser
drives them (no browser)."""

import math

import numpy as np
import pytest

from app.pipeline.heatmap import heatmap_colors
from app.pipeline.sweep import best_index, sweep
from app.web.panels.whatif_panel import HEATMAP_NODE

from .conftest import TIMEOUT_S, wait_clients
from .test_app_ws import _gui, _note, _wait_until


def _press(client, button):
    client.send(_gui(button, True))


def _updates(client, handle, key, start=0):
    return [
        m["updates"][key]
        for m in client.messages(start)
        if m["type"] == "GuiUpdateMessage"
        and m["uuid"] == handle._impl.uuid
        and key in m["updates"]
    ]


def test_a_sweep_runs_from_the_gui_with_progress_a_plot_and_the_best_value(designer, ws_clients):
    server, app = designer
    panel = app.whatif_panel
    a, b = ws_clients(), ws_clients()
    wait_clients(server, 2)
    a.send(_gui(panel.variable, "tool mass (kg)"))
    # the default range of the drilling study: 0 to twice its 5 kg drill
    _wait_until(lambda: (panel.sweep_from.value, panel.sweep_to.value) == (0.0, 10.0))
    a.send(_gui(panel.steps, 6))
    _wait_until(lambda: panel.steps.value == 6)
    start_b = b.count()
    _press(a, panel.run_sweep)
    _wait_until(lambda: panel.last_sweep is not None)
    assert panel.jobs.wait("sweep", TIMEOUT_S)
    result = panel.last_sweep
    values = [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
    assert [p.value for p in result.points] == values and not result.cancelled
    # the same numbers as the pipeline's sweep of the study
    assert result == sweep(app.state.scenario, "tool_mass_kg", values)
    assert result.best_index == best_index(result.points)
    # the other browser saw the progress bar advance to 100 and the plot get the data (the
    # job is done on the server before its last messages reach the browser: wait for them)
    b.wait_for(
        lambda m: (
            m["type"] == "GuiUpdateMessage"
            and m["uuid"] == panel.sweep_progress._impl.uuid
            and m["updates"].get("value") == 100.0
        ),
        TIMEOUT_S,
        start=start_b,
    )
    progress = _updates(b, panel.sweep_progress, "value", start_b)
    assert progress and progress == sorted(progress) and progress[-1] == 100.0
    b.wait_for(
        lambda m: (
            m["type"] == "GuiUpdateMessage"
            and m["uuid"] == panel.chart._impl.uuid
            and "data" in m["updates"]
        ),
        TIMEOUT_S,
        start=start_b,
    )
    x, endurance, peak, capable, _rula, best = panel.chart.data
    assert x.tolist() == values
    assert np.allclose(peak, [100 * p.peak_relative_load for p in result.points])
    assert np.allclose(capable, [p.percent_capable for p in result.points])
    finite = [p.endurance_s for p in result.points if math.isfinite(p.endurance_s)]
    assert np.allclose(endurance[np.isfinite([p.endurance_s for p in result.points])], finite)
    assert best.tolist().index(100.0) == result.best_index
    text = panel.sweep_text.content
    assert f"Best tool mass (kg): {result.best.value:.3g}" in text
    assert "(best)" in panel.sweep_table.content
    assert not panel.jobs.running("sweep") and panel.cancel_sweep.disabled


def test_cancel_stops_a_long_sweep_and_a_new_run_replaces_the_old(designer, ws_clients):
    server, app = designer
    panel = app.whatif_panel
    a = ws_clients()
    wait_clients(server, 1)
    a.send(_gui(panel.variable, "work height (m)"))
    a.send(_gui(panel.steps, 501))
    _wait_until(lambda: panel.steps.value == 501 and panel.variable.value == "work height (m)")
    _press(a, panel.run_sweep)
    _wait_until(lambda: panel.sweep_progress.value > 0.0)
    assert not panel.cancel_sweep.disabled
    _press(a, panel.cancel_sweep)
    assert panel.jobs.wait("sweep", TIMEOUT_S)
    cancelled = panel.last_sweep
    assert cancelled.cancelled and 0 < len(cancelled.points) < 501
    assert panel.sweep_progress.value < 100.0
    assert "Cancelled after" in panel.sweep_text.content
    assert panel.cancel_sweep.disabled
    # Run again (long), then Run a short one at once: the first is cancelled and dropped
    _press(a, panel.run_sweep)
    _wait_until(lambda: panel.jobs.running("sweep"))
    first = panel.jobs.current("sweep")
    a.send(_gui(panel.steps, 3))
    _wait_until(lambda: panel.steps.value == 3)
    _press(a, panel.run_sweep)
    _wait_until(lambda: panel.jobs.current("sweep") is not first)
    assert first.done.wait(TIMEOUT_S) and first.cancel.is_set()
    assert panel.jobs.wait("sweep", TIMEOUT_S)
    assert len(panel.last_sweep.points) == 3 and not panel.last_sweep.cancelled


def test_the_heat_map_points_appear_recolour_and_clear(designer, ws_clients):
    server, app = designer
    panel = app.whatif_panel
    a, b = ws_clients(), ws_clients()
    wait_clients(server, 2)
    hand = app.state.scenario.task.targets["right_hand"].position_m
    assert panel.centre.value == hand  # the default centre is the hand target
    a.send(_gui(panel.resolution, 5))
    a.send(_gui(panel.width, 0.6))
    _wait_until(lambda: panel.resolution.value == 5 and panel.width.value == 0.6)
    start_b = b.count()
    _press(a, panel.run_heat)
    b.wait_for(
        lambda m: m["type"] == "PointCloudMessage" and m["name"] == HEATMAP_NODE,
        TIMEOUT_S,
        start=start_b,
    )
    assert panel.jobs.wait("heatmap", TIMEOUT_S)
    hm = panel.last_heatmap
    assert hm.n == 25 and not hm.cancelled
    assert np.allclose(hm.points_m.mean(axis=0), hand)
    assert np.ptp(hm.points_m[:, 1]) == pytest.approx(0.6)  # frontal: the width along y
    _wait_until(
        lambda: (
            "25 of 25 targets" in panel.legend.content and "out of reach" in panel.legend.content
        )
    )
    progress = _updates(b, panel.heat_progress, "value", start_b)
    assert progress and progress[-1] == 100.0
    # another metric recolours the same points without solving again
    start_b = b.count()
    a.send(_gui(panel.metric, "% capable"))
    b.wait_for(
        lambda m: m["type"] == "PointCloudMessage" and m["name"] == HEATMAP_NODE,
        TIMEOUT_S,
        start=start_b,
    )
    assert panel.last_heatmap is hm
    expected = heatmap_colors(hm.percent_capable, "percent_capable", hm.reached)
    assert np.array_equal(np.asarray(panel._points.colors), expected)
    _wait_until(lambda: "99 % or more capable" in panel.legend.content)
    start_b = b.count()
    _press(a, panel.clear_heat)
    b.wait_for(
        lambda m: m["type"] == "RemoveSceneNodeMessage" and m["name"] == HEATMAP_NODE,
        TIMEOUT_S,
        start=start_b,
    )
    _wait_until(lambda: panel.last_heatmap is None and panel.legend.content == "")


def test_hostile_values_are_refused_with_a_message_and_the_inputs_kept(designer, ws_clients):
    server, app = designer
    panel = app.whatif_panel
    a = ws_clients()
    wait_clients(server, 1)
    low, variable = panel.sweep_from.value, panel.variable.value
    start = a.count()
    a.send(_gui(panel.sweep_from, math.nan))
    a.wait_for(_note("Value not accepted"), TIMEOUT_S, start=start)
    _wait_until(lambda: panel.sweep_from.value == low)
    steps = panel.steps.value
    a.send(_gui(panel.steps, 1e308))  # past 64 bits: dropped before viser casts it
    a.send(_gui(panel.steps, 600))  # over the longest sweep: clamped to it
    _wait_until(lambda: panel.steps.value == 501)
    assert steps != 501
    start = a.count()
    a.send(_gui(panel.variable, "../../etc/passwd"))
    a.wait_for(_note("Value not accepted"), TIMEOUT_S, start=start)
    _wait_until(lambda: panel.variable.value == variable)
    a.send(_gui(panel.resolution, 1e308))  # past 64 bits: dropped before viser casts it
    a.send(_gui(panel.resolution, 99))  # over the largest grid: clamped to it
    _wait_until(lambda: panel.resolution.value == 40)
    start = a.count()
    a.send(_gui(panel.centre, [1.0, 2.0]))
    a.wait_for(_note("Value not accepted"), TIMEOUT_S, start=start)
    assert len(panel.centre.value) == 3
    # a study without hand targets cannot sweep the work height: Run says so
    app.state.update(
        lambda s: s.model_copy(update={"task": s.task.model_copy(update={"targets": {}})}),
        "test",
    )
    a.send(_gui(panel.variable, "work height (m)"))
    _wait_until(lambda: panel.variable.value == "work height (m)")
    start = a.count()
    _press(a, panel.run_sweep)
    a.wait_for(_note("Sweep not started"), TIMEOUT_S, start=start)
    assert not panel.jobs.running("sweep")
