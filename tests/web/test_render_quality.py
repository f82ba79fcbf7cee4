"""Rendering quality without a browser: the renderer classification, and per-browser state
over raw websockets that answer the page probe as a browser would."""

import json
import time

import pytest
import viser

from app.web.render_quality import (
    CHOICE_KEY,
    PROBE_KEY,
    SETTINGS,
    ClientQuality,
    Probe,
    RenderQualityPanel,
    choose_quality,
    is_software_renderer,
    parse_probe,
    pixel_ratio_script,
    status_markdown,
)
from app.web.viser_internals import PAGE_STORAGE_PREFIX
from app.web.wsclient import WsClient

from .conftest import wait_clients

TIMEOUT_S = 20.0
SWIFTSHADER = "ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero)), SwiftShader driver)"
NVIDIA = "ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 (0x00002504) Direct3D11 vs_5_0 ps_5_0, D3D11)"


@pytest.mark.parametrize(
    ("renderer", "software"),
    [
        (SWIFTSHADER, True),
        ("Google SwiftShader", True),
        ("llvmpipe (LLVM 15.0.6, 256 bits)", True),
        ("ANGLE (Mesa, llvmpipe (LLVM 15.0.7 256 bits), OpenGL 4.5)", True),
        ("softpipe", True),
        ("ANGLE (Microsoft, Microsoft Basic Render Driver Direct3D11 vs_5_0 ps_5_0, D3D11)", True),
        ("Software Adapter", True),
        (NVIDIA, False),
        ("ANGLE (Intel, Mesa Intel(R) UHD Graphics 620 (KBL GT2), OpenGL 4.6)", False),
        ("Apple M1", False),
        ("ANGLE (AMD, AMD Radeon RX 6800 XT Direct3D11 vs_5_0 ps_5_0, D3D11)", False),
        ("Mali-G78", False),
    ],
)
def test_software_renderers_are_recognised(renderer, software):
    assert is_software_renderer(renderer) is software
    quality, reason = choose_quality(Probe(renderer, pixel_ratio_settable=True))
    assert quality == ("fast" if software else "full")
    assert ("software" in reason) is software


def test_no_answer_keeps_full_and_garbled_answers_are_no_answer():
    assert choose_quality(None) == ("full", "renderer unknown")
    assert parse_probe(None) is None
    assert parse_probe("not json") is None
    assert parse_probe('{"renderer": "x"}') is None
    assert parse_probe('["renderer"]') is None
    assert parse_probe('{"renderer": "x", "devSettings": false}') == Probe("x", False)
    assert parse_probe('{"renderer": "x", "devSettings": true, "chosen": "full"}') == Probe(
        "x", True, "full"
    )
    assert parse_probe('{"renderer": "x", "devSettings": true, "chosen": 3}') == Probe("x", True)


def test_a_quality_chosen_in_the_browser_wins_and_a_strange_one_is_ignored():
    assert choose_quality(Probe(SWIFTSHADER, True, "full")) == ("full", "chosen in this browser")
    assert choose_quality(Probe(NVIDIA, True, "fast")) == ("fast", "chosen in this browser")
    assert choose_quality(Probe(SWIFTSHADER, True, "ultra"))[0] == "fast"


def test_fast_sets_every_lever_down_and_full_restores_viser_defaults():
    fast, full = SETTINGS["fast"], SETTINGS["full"]
    assert (fast.shadows, fast.environment_map) == (False, False)
    assert fast.pixel_ratio is not None and 0.0 < fast.pixel_ratio < 1.0
    assert (full.shadows, full.environment_map, full.pixel_ratio) == (True, True, None)
    assert "fixedDpr: 0.5" in pixel_ratio_script(0.5)
    assert "fixedDpr: null" in pixel_ratio_script(None)


def test_the_status_names_the_choice_and_the_renderer():
    text = status_markdown(
        ClientQuality("fast", "software WebGL detected", Probe(SWIFTSHADER, True))
    )
    assert text.startswith("Rendering: **fast** (software WebGL detected)")
    assert SWIFTSHADER in text
    no_dpr = status_markdown(ClientQuality("fast", "x", Probe(SWIFTSHADER, False)))
    assert "no pixel-ratio setting" in no_dpr
    assert "checking" in status_markdown(None)


# ------------------------------------------------------------------ over websockets
@pytest.fixture()
def panel_server():
    """A bare viser server with the quality panel wired as the app wires it."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    panel = RenderQualityPanel(server, probe_timeout_s=1.5)
    server.on_client_connect(panel.on_connect)
    made: list[WsClient] = []
    try:
        yield server, panel, made
    finally:
        for c in made:
            c.close()
        server.stop()


class FakeBrowser:
    """A raw websocket that answers the page probe with ``renderer`` (None: never answers)."""

    def __init__(self, server, made, renderer: str | None, chosen: str | None = None) -> None:
        known = set(server.get_clients())
        self.ws = WsClient(server.get_port())
        made.append(self.ws)
        wait_clients(server, len(known) + 1)
        (self.client_id,) = set(server.get_clients()) - known
        if renderer is None:
            return
        request = self.ws.wait_for(
            lambda m: m["type"] == "LocalStorageGetItemRequestMessage", TIMEOUT_S
        ).message
        assert request["key"] == PROBE_KEY
        self.ws.send(
            {
                "type": "LocalStorageGetItemResponseMessage",
                "value": json.dumps({"renderer": renderer, "devSettings": True, "chosen": chosen}),
                "error": None,
                "request_uuid": request["request_uuid"],
            }
        )

    def selector_uuid(self) -> str:
        for m in self.ws.messages():
            if m.get("props", {}).get("label") == "Quality" and "uuid" in m:
                return str(m["uuid"])
        raise AssertionError("no Quality selector received")


def _wait_state(panel, client_id, quality=None):
    deadline = time.monotonic() + TIMEOUT_S
    while time.monotonic() < deadline:
        state = panel.state(client_id)
        if state is not None and (quality is None or state.quality == quality):
            return state
        time.sleep(0.02)
    raise TimeoutError(f"client {client_id} never reached {quality}")


def _lights(ws, start=0):
    return [m for m in ws.messages(start) if m["type"] == "EnableLightsMessage"]


def _scripts(ws, start=0):
    return [m["source"] for m in ws.messages(start) if m["type"] == "RunJavascriptMessage"]


def test_each_browser_gets_the_quality_of_its_own_renderer(panel_server):
    server, panel, made = panel_server
    soft = FakeBrowser(server, made, SWIFTSHADER)
    hard = FakeBrowser(server, made, NVIDIA)
    silent = FakeBrowser(server, made, None)
    assert _wait_state(panel, soft.client_id).quality == "fast"
    assert _wait_state(panel, hard.client_id).quality == "full"
    unknown = _wait_state(panel, silent.client_id)
    assert (unknown.quality, unknown.reason, unknown.probe) == ("full", "renderer unknown", None)

    soft.ws.wait_for(lambda m: m["type"] == "EnableLightsMessage", TIMEOUT_S)
    (lights,) = _lights(soft.ws)
    assert lights["cast_shadow"] is False
    (env,) = [m for m in soft.ws.messages() if m["type"] == "EnvironmentMapMessage"]
    assert env["hdri_data"] is None
    probe_js, dpr_js = _scripts(soft.ws)
    assert PAGE_STORAGE_PREFIX + PROBE_KEY in probe_js
    assert "fixedDpr: 0.5" in dpr_js
    hard.ws.wait_for(lambda m: m["type"] == "EnableLightsMessage", TIMEOUT_S)
    assert [m["cast_shadow"] for m in _lights(hard.ws)] == [True]
    assert "fixedDpr: null" in _scripts(hard.ws)[-1]
    # nothing of one browser's setting went to the others
    assert all(m["cast_shadow"] for m in _lights(hard.ws) + _lights(silent.ws))
    assert not any("fixedDpr: 0.5" in s for s in _scripts(hard.ws) + _scripts(silent.ws))


def test_switching_one_browser_leaves_the_other_and_a_reconnect_is_probed_anew(panel_server):
    server, panel, made = panel_server
    first = FakeBrowser(server, made, SWIFTSHADER)
    second = FakeBrowser(server, made, SWIFTSHADER)
    for browser in (first, second):
        _wait_state(panel, browser.client_id, "fast")
        browser.ws.wait_for(lambda m: m["type"] == "EnableLightsMessage", TIMEOUT_S)
    mark = second.ws.count()
    first_mark = first.ws.count()
    first.ws.send(
        {"type": "GuiUpdateMessage", "uuid": first.selector_uuid(), "updates": {"value": "full"}}
    )
    state = _wait_state(panel, first.client_id, "full")
    assert state.reason == "chosen" and state.probe == Probe(SWIFTSHADER, True)
    first.ws.wait_for(lambda m: m["type"] == "EnableLightsMessage", TIMEOUT_S, first_mark)
    assert [m["cast_shadow"] for m in _lights(first.ws, first_mark)] == [True]
    assert "fixedDpr: null" in _scripts(first.ws, first_mark)[-1]
    first.ws.wait_for(
        lambda m: (
            m["type"] == "LocalStorageSetItemMessage"
            and (m["key"], m["value"]) == (CHOICE_KEY, "full")
        ),
        TIMEOUT_S,
        first_mark,
    )
    time.sleep(0.3)
    assert not any(m["type"] == "LocalStorageSetItemMessage" for m in second.ws.messages())
    assert panel.state(second.client_id).quality == "fast"
    assert _lights(second.ws, mark) == [] and _scripts(second.ws, mark) == []

    # a crafted option that the dropdown does not have changes nothing
    first.ws.send(
        {"type": "GuiUpdateMessage", "uuid": first.selector_uuid(), "updates": {"value": "ultra"}}
    )
    time.sleep(0.3)
    assert panel.state(first.client_id).quality == "full"

    # the same browser reconnecting is a new client: probed and set again (its stored choice
    # comes back with the probe), the old one forgotten
    old_id = first.client_id
    first.ws.close()
    deadline = time.monotonic() + TIMEOUT_S
    while panel.state(old_id) is not None and time.monotonic() < deadline:
        time.sleep(0.02)
    assert panel.state(old_id) is None
    again = FakeBrowser(server, made, SWIFTSHADER, chosen="full")
    assert again.client_id != old_id
    state = _wait_state(panel, again.client_id)
    assert (state.quality, state.reason) == ("full", "chosen in this browser")
    fresh = FakeBrowser(server, made, SWIFTSHADER)  # another browser: nothing stored
    assert _wait_state(panel, fresh.client_id).quality == "fast"


def test_the_designer_sets_each_browser_s_quality(designer):
    server, app = designer
    made: list[WsClient] = []
    try:
        soft = FakeBrowser(server, made, SWIFTSHADER)
        state = _wait_state(app.render_quality, soft.client_id)
        assert state.quality == "fast" and state.reason == "software WebGL detected"
        soft.ws.wait_for(
            lambda m: m["type"] == "EnableLightsMessage" and m["cast_shadow"] is False, TIMEOUT_S
        )
    finally:
        for c in made:
            c.close()
