"""Rendering quality per browser: ``full`` (shadows, environment light) or ``fast`` for software WebGL.

With software WebGL (SwiftShader, llvmpipe: no GPU, many remote desktops and projectors)
every frame is drawn by the CPU, and a gizmo drag of the default study ran at 4.5 frames per
second. Measured there (``benchmarks/bench_browser_drag.py``), each lever roughly halves
a frame's cost: the shadow maps (three cascades of every mesh), the environment map's
image-based lighting, and the pixel count. ``fast`` turns all three down for that browser
only; the shared scene is untouched, so other browsers keep their own setting.

How each lever reaches one browser (viser 1.1.1):

- shadows: ``client.scene.configure_default_lights(cast_shadow=False)`` (public, per client);
  no light then casts a shadow and three.js renders no shadow map, whatever each mesh's
  ``cast_shadow``/``receive_shadow``;
- environment light: ``client.scene.configure_environment_map(None)`` (public, per client),
  with a client-scoped ambient light in its place so the worker is not darker;
- pixel ratio: viser's page reads it from its developer settings (``?fixedDpr=``); a script
  sent to that page (:func:`~app.web.viser_internals.run_javascript`) sets it live;
- the WebGL renderer string: the same script writes it to the page's local storage, which
  the server reads with the public ``client.local_storage.get_item``.

Antialiasing (the canvas's multisampling, 4 samples) is fixed when viser creates its WebGL
context, before the page connects, so no setting made afterwards reaches it.
"""

from __future__ import annotations

import json
import logging
import re
import threading
from dataclasses import dataclass
from typing import Literal

import viser

from .viser_internals import PAGE_DEV_SETTINGS, PAGE_STORAGE_PREFIX, run_javascript

log = logging.getLogger(__name__)

Quality = Literal["full", "fast"]
QUALITIES: tuple[Quality, ...] = ("full", "fast")

PROBE_KEY = "wd-webgl-probe"
"""The local storage key (without viser's prefix) the page's probe answers in."""
CHOICE_KEY = "wd-render-quality"
"""The local storage key holding the quality chosen in that browser (kept across reloads)."""
PROBE_TIMEOUT_S = 15.0
"""How long a browser gets to answer the probe (a raw websocket client never does)."""
SOFTWARE_RENDERERS = re.compile(
    r"swiftshader|llvmpipe|softpipe|software|microsoft basic render", re.IGNORECASE
)
"""WebGL renderer strings of CPU rasterisers (``SwiftShader``: Chromium's; ``llvmpipe`` and
``softpipe``: Mesa's; ``Microsoft Basic Render Driver``: Windows without a GPU driver)."""
AMBIENT_NAME = "/render_quality/ambient"
FAST_AMBIENT_INTENSITY = 1.2
"""Ambient light standing in for the environment map's light in ``fast``."""
DEFAULT_HDRI: Literal["city"] = "city"
"""viser's built-in environment map (``potsdamer_platz``), sent back when leaving ``fast``."""


@dataclass(frozen=True)
class QualitySettings:
    """What one quality level sets in a browser.

    Attributes:
        shadows: The default lights cast shadows.
        environment_map: The environment map lights the scene (image-based lighting).
        pixel_ratio: Canvas pixels per CSS pixel; ``None``: viser's adaptive ratio (the
            device's, lowered when frames are slow).
    """

    shadows: bool
    environment_map: bool
    pixel_ratio: float | None


SETTINGS: dict[Quality, QualitySettings] = {
    "full": QualitySettings(shadows=True, environment_map=True, pixel_ratio=None),
    "fast": QualitySettings(shadows=False, environment_map=False, pixel_ratio=0.5),
}


@dataclass(frozen=True)
class Probe:
    """What a browser's page reported about its WebGL.

    Attributes:
        renderer: The WebGL renderer string (unmasked when the browser allows), e.g.
            ``ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero)), SwiftShader driver)``.
        pixel_ratio_settable: viser's page has its developer settings (the pixel ratio lever).
        chosen: The quality last chosen in this browser (its local storage), if any.
    """

    renderer: str
    pixel_ratio_settable: bool
    chosen: str | None = None


def is_software_renderer(renderer: str) -> bool:
    """True when a WebGL renderer string names a CPU rasteriser (:data:`SOFTWARE_RENDERERS`)."""
    return SOFTWARE_RENDERERS.search(renderer) is not None


def choose_quality(probe: Probe | None) -> tuple[Quality, str]:
    """The automatic quality for a browser and why.

    Args:
        probe: The page's report, or None when it did not answer (not a browser, or too slow).

    Returns:
        The quality chosen earlier in that browser, else ``("fast", reason)`` for software
        WebGL, else ``("full", reason)``.
    """
    if probe is None:
        return "full", "renderer unknown"
    if probe.chosen == "full":
        return "full", "chosen in this browser"
    if probe.chosen == "fast":
        return "fast", "chosen in this browser"
    if is_software_renderer(probe.renderer):
        return "fast", "software WebGL detected"
    return "full", "hardware WebGL"


def parse_probe(text: str | None) -> Probe | None:
    """The probe's answer (JSON written by :data:`PROBE_SCRIPT`), or None if absent or garbled."""
    if text is None:
        return None
    try:
        data = json.loads(text)
        if not isinstance(data, dict):
            return None
        chosen = data.get("chosen")
        return Probe(
            str(data["renderer"]),
            bool(data["devSettings"]),
            chosen if isinstance(chosen, str) else None,
        )
    except (ValueError, KeyError, TypeError):
        return None


PROBE_SCRIPT = f"""(() => {{
  let renderer = "unknown";
  try {{
    const canvas = document.createElement("canvas");
    const gl = canvas.getContext("webgl2") || canvas.getContext("webgl");
    if (gl) {{
      const info = gl.getExtension("WEBGL_debug_renderer_info");
      renderer = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
      const lose = gl.getExtension("WEBGL_lose_context");
      if (lose) lose.loseContext();
    }} else {{
      renderer = "no WebGL";
    }}
  }} catch (e) {{
    renderer = "WebGL error: " + e;
  }}
  const devSettings = !!({PAGE_DEV_SETTINGS});
  const chosen = localStorage.getItem({json.dumps(PAGE_STORAGE_PREFIX + CHOICE_KEY)});
  localStorage.setItem({json.dumps(PAGE_STORAGE_PREFIX + PROBE_KEY)},
                       JSON.stringify({{renderer, devSettings, chosen}}));
}})();"""
"""Page script: the WebGL renderer string, whether the pixel ratio lever exists, and the
quality chosen earlier in that browser."""


def pixel_ratio_script(pixel_ratio: float | None) -> str:
    """Page script setting viser's canvas pixel ratio (``None``: its adaptive ratio).

    The page's settings store may appear a moment after the page connects: it retries for 5 s.
    """
    value = "null" if pixel_ratio is None else repr(float(pixel_ratio))
    return f"""(() => {{
  let tries = 0;
  const apply = () => {{
    const store = {PAGE_DEV_SETTINGS};
    if (store) store.set({{fixedDpr: {value}}});
    else if (tries++ < 50) setTimeout(apply, 100);
  }};
  apply();
}})();"""


def apply_quality(client: viser.ClientHandle, quality: Quality) -> None:
    """Set ``quality``'s levers in one browser (nothing in the shared scene changes)."""
    apply_settings(client, SETTINGS[quality])


def apply_settings(client: viser.ClientHandle, settings: QualitySettings) -> None:
    """Set each lever of ``settings`` in one browser (the benchmark mixes them)."""
    with client.atomic():
        client.scene.configure_default_lights(enabled=True, cast_shadow=settings.shadows)
        if settings.environment_map:
            client.scene.configure_environment_map(DEFAULT_HDRI)
            client.scene.add_light_ambient(AMBIENT_NAME, intensity=0.0, visible=False)
        else:
            client.scene.configure_environment_map(None)
            client.scene.add_light_ambient(AMBIENT_NAME, intensity=FAST_AMBIENT_INTENSITY)
        run_javascript(client, pixel_ratio_script(settings.pixel_ratio))
    client.flush()


@dataclass(frozen=True)
class ClientQuality:
    """One browser's rendering quality.

    Attributes:
        quality: The level in effect.
        reason: Why (``software WebGL detected``, ``chosen``...).
        probe: What the page reported (None before it answered, or if it never does).
    """

    quality: Quality
    reason: str
    probe: Probe | None


def status_markdown(state: ClientQuality | None) -> str:
    """The panel's one-line status, e.g. ``Rendering: **fast** (software WebGL detected)``."""
    if state is None:
        return "Rendering: checking WebGL…"
    text = f"Rendering: **{state.quality}** ({state.reason})"
    if state.probe is not None:
        text += f"  \nWebGL: `{state.probe.renderer}`"
        if not state.probe.pixel_ratio_settable:
            text += "  \nThis viser page has no pixel-ratio setting: shadows and lights only."
    return text


class RenderQualityPanel:
    """A ``Rendering`` folder in each browser's own GUI, and that browser's quality.

    On connect the page is probed (:data:`PROBE_SCRIPT`) on a thread of its own, ``fast``
    is applied for software WebGL, and the folder shows the choice and a control to switch.
    A reconnect is a new client: it is probed and set anew (a quality chosen in the folder
    is kept in that browser's local storage, and the probe brings it back).

    Args:
        server: The viser server (only its per-client APIs are used).
        probe_timeout_s: How long a page gets to answer the probe.
    """

    def __init__(self, server: viser.ViserServer, probe_timeout_s: float = PROBE_TIMEOUT_S) -> None:
        self.server = server
        self.probe_timeout_s = probe_timeout_s
        self._lock = threading.Lock()
        self._states: dict[int, ClientQuality] = {}
        self._probes: dict[int, Probe | None] = {}
        self._status: dict[int, viser.GuiMarkdownHandle] = {}
        self._selectors: dict[int, viser.GuiDropdownHandle[Quality]] = {}
        self.probed = threading.Condition(self._lock)
        """Notified when a browser's probe is answered or times out (tests wait on it)."""
        server.on_client_disconnect(self._forget)

    def state(self, client_id: int) -> ClientQuality | None:
        """The quality of one browser (None until its probe is answered or timed out)."""
        with self._lock:
            return self._states.get(client_id)

    def on_connect(self, client: viser.ClientHandle) -> None:
        """Build the browser's folder and start its probe (call from ``on_client_connect``)."""
        with client.gui.add_folder("Rendering"):
            status = client.gui.add_markdown(status_markdown(None))
            selector = client.gui.add_dropdown("Quality", QUALITIES, initial_value="full")
        with self._lock:
            self._status[client.client_id] = status
            self._selectors[client.client_id] = selector
        selector.on_update(self._chosen)
        threading.Thread(
            target=self._probe, args=(client,), name=f"render-probe-{client.client_id}", daemon=True
        ).start()

    def set_quality(self, client: viser.ClientHandle, quality: Quality, reason: str) -> None:
        """Apply ``quality`` to one browser and show it in its folder."""
        if quality not in SETTINGS:
            raise ValueError(f"unknown rendering quality {quality!r}; expected one of {QUALITIES}")
        apply_quality(client, quality)
        with self._lock:
            state = ClientQuality(quality, reason, self._probes.get(client.client_id))
            self._states[client.client_id] = state
            status = self._status.get(client.client_id)
            selector = self._selectors.get(client.client_id)
        if status is not None:
            status.content = status_markdown(state)
        if selector is not None and selector.value != quality:
            selector.value = quality  # type: ignore[misc]  # fires _chosen, no client: ignored

    # ------------------------------------------------------------ internals
    def _probe(self, client: viser.ClientHandle) -> None:
        probe: Probe | None = None
        try:
            run_javascript(client, PROBE_SCRIPT)
            client.flush()
            probe = parse_probe(
                client.local_storage.get_item(PROBE_KEY, timeout=self.probe_timeout_s)
            )
        except (RuntimeError, TimeoutError) as exc:  # gone, or not a browser
            log.debug("render quality probe of client %s: %s", client.client_id, exc)
        quality, reason = choose_quality(probe)
        with self._lock:
            known = client.client_id in self._status  # not disconnected meanwhile
            if known:
                self._probes[client.client_id] = probe
            chosen = self._states.get(client.client_id)
        if known and chosen is None:  # the user did not switch before the answer came
            self.set_quality(client, quality, reason)
        elif known and chosen is not None:  # keep the user's choice, show the renderer
            self.set_quality(client, chosen.quality, chosen.reason)
        with self._lock:
            self.probed.notify_all()

    def _chosen(self, event: viser.GuiEvent) -> None:
        client = event.client
        if client is None:  # our own write of the selector
            return
        value = str(event.target.value)
        if value not in SETTINGS:  # a crafted update: viser does not check dropdown options
            return
        self.set_quality(client, value, "chosen")  # type: ignore[arg-type]
        client.local_storage.set_item(CHOICE_KEY, value)  # the next page load keeps it

    def _forget(self, client: viser.ClientHandle) -> None:
        with self._lock:
            self._states.pop(client.client_id, None)
            self._probes.pop(client.client_id, None)
            self._status.pop(client.client_id, None)
            self._selectors.pop(client.client_id, None)


__all__ = [
    "QUALITIES",
    "SETTINGS",
    "SOFTWARE_RENDERERS",
    "ClientQuality",
    "Probe",
    "Quality",
    "QualitySettings",
    "RenderQualityPanel",
    "apply_quality",
    "apply_settings",
    "choose_quality",
    "is_software_renderer",
    "parse_probe",
    "pixel_ratio_script",
    "status_markdown",
]
