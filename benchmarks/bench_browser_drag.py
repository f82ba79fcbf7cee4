"""Browser drag: frames per second and mouse-to-hand latency in headless Chromium, software WebGL.

The real designer (:func:`app.web.start_app`, the default drilling study) runs in this
process; headless Debian Chromium with SwiftShader (as the e2e tests launch it) opens it in
one 1024x640 page. Each round drags the right-hand gizmo with the real mouse, 40 steps 50 ms
apart along its X arrow (forward, then back on the next round), once per rendering mode, the
modes interleaved so the shared machine's drift hits them alike.

Measured in the page (a hook on the three.js scene's ``onAfterRender``, i.e. per frame drawn):

- frames per second: frames drawn between the first and the last mouse move of the drag;
- mouse move -> hand on screen, per step: from the ``pointermove`` event of step i until the
  first frame drawn with the right hand (``/human/r_hand``) at a pose solved from a gizmo
  target sent at or after step i. The chain is followed through the server: each drawn hand
  pose is matched to the published result that holds it, that result to the gizmo update it
  solved (its target), and that update to the last mouse move before the server received it
  (page and server times are both the system clock). Steps the browser's 50 ms throttle
  merged count from their own move, so the figure is how far behind the mouse the hand is;
- first response: the drag's first move until the hand first moves.

Modes: ``full`` (viser's defaults: shadows, environment map, adaptive pixel ratio) and
``fast`` (:data:`app.web.render_quality.SETTINGS`); with ``--levers`` also ``fast`` with one
lever back at its full setting each, which shows what each lever is worth. Ratios are against
``full`` in the same run (median of the per-round values). The aims (issue 15): >= 15 fps
during the drag in ``fast``, and the hand within 150 ms of the mouse (median).

Run: ``.venv/bin/python benchmarks/bench_browser_drag.py [--rounds N] [--levers]``.
"""

from __future__ import annotations

import argparse
import bisect
import dataclasses
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from playwright.sync_api import Page, sync_playwright

from app.web import start_app
from app.web.app import DesignerApp
from app.web.assessment_runner import Result
from app.web.edits import target_of
from app.web.render_quality import SETTINGS, QualitySettings, apply_settings
from app.web.scene import GIZMO_SCALE
from app.web.state import Change
from benchmarks._stats import machine_line
from tests.e2e.conftest import ARGS, CHROMIUM

EFFECTOR = "right_hand"
GIZMO = f"/targets/{EFFECTOR}"
HAND = "/human/r_hand"
STEPS = 40
STEP_MS = 50
SETTLE_MS = 2500
"""Pause after a mode is set and after each drag (the last results, the page's settle frames)."""
AIM_FPS = 15.0
AIM_LATENCY_MS = 150.0

JS_PROJECT = """([name, off]) => { const m = window.__viserMutable, o = m.nodeRefFromName[name];
  const V = o.position.constructor; const v = new V(off[0], off[1], off[2]);
  o.localToWorld(v); v.project(m.camera);
  const r = m.canvas.getBoundingClientRect();
  return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height]; }"""

JS_HOOK = f"""() => {{
  const m = window.__viserMutable, scene = m.scene, origin = performance.timeOrigin;
  const rec = {{ frames: [], hands: [], moves: [] }};
  window.__wdBench = rec;
  let last = null;
  scene.onAfterRender = () => {{
    const t = origin + performance.now();
    rec.frames.push(t);
    const hand = m.nodeRefFromName['{HAND}'];
    if (!hand) return;
    const p = [hand.position.x, hand.position.y, hand.position.z];
    if (last === null || p[0] !== last[0] || p[1] !== last[1] || p[2] !== last[2]) {{
      rec.hands.push([t, p]);
      last = p;
    }}
  }};
  window.addEventListener('pointermove', (e) => rec.moves.push(origin + e.timeStamp),
                          {{ capture: true }});
}}"""
JS_RESET = "() => { const r = window.__wdBench; r.frames = []; r.hands = []; r.moves = []; }"
JS_TAKE = "() => window.__wdBench"


@dataclass
class DragRecord:
    """One drag, as measured (times in s, system clock)."""

    fps: float
    latency_s: np.ndarray
    """Per mouse move: until a hand pose solved from it or a later move is drawn."""
    first_response_s: float
    drawn_hand_poses: int


class ServerLog:
    """The gizmo updates the server accepted and the hand pose each published result shows."""

    def __init__(self, app: DesignerApp) -> None:
        self.app = app
        self._lock = threading.Lock()
        self.changes: list[tuple[float, tuple[float, ...]]] = []
        """(time received, target) per gizmo update of the right hand."""
        self.results: list[tuple[float, tuple[float, ...], tuple[float, ...]]] = []
        """(time published, target, hand position) per result."""
        app.state.subscribe(self._on_change)
        app.subscribe_results(self._on_result)

    def _on_change(self, change: Change) -> None:
        if change.source == f"gizmo:{EFFECTOR}":
            target = target_of(change.scenario, EFFECTOR)
            if target is not None:
                with self._lock:
                    self.changes.append((time.time(), tuple(target.position_m)))

    def _on_result(self, result: Result) -> None:
        target = target_of(result.request.scenario, EFFECTOR)
        if target is None:
            return
        hand = self.app.scene.frame_position("r_hand")
        with self._lock:
            self.results.append((time.time(), tuple(target.position_m), hand))

    def snapshot(self) -> tuple[list, list]:
        """Copies of ``changes`` and ``results``."""
        with self._lock:
            return list(self.changes), list(self.results)


def _same(a: tuple[float, ...], b: tuple[float, ...] | list[float]) -> bool:
    return bool(np.allclose(a, b, rtol=0.0, atol=1e-9))


def source_move(
    t_drawn: float,
    hand: list[float],
    moves: list[float],
    changes: list[tuple[float, tuple[float, ...]]],
    results: list[tuple[float, tuple[float, ...], tuple[float, ...]]],
) -> int | None:
    """Index of the last mouse move the drawn hand pose was solved from (None: not matched).

    The drawn pose -> the latest result published before it with that hand position -> the
    latest gizmo update with that result's target received before the result -> the last
    mouse move before that update.
    """
    result = next(
        (r for r in reversed(results) if r[0] <= t_drawn + 0.005 and _same(r[2], hand)), None
    )
    if result is None:
        return None
    change = next(
        (c for c in reversed(changes) if c[0] <= result[0] and _same(c[1], result[1])), None
    )
    if change is None:
        return None
    index = bisect.bisect_right(moves, change[0]) - 1
    return index if index >= 0 else None


def drag(page: Page, log: ServerLog, forward: bool) -> DragRecord:
    """One 40-step real-mouse drag of the right-hand gizmo along its X arrow."""
    a, b = (0.6, 1.3) if forward else (0.6, -0.1)
    sx, sy = page.evaluate(JS_PROJECT, [GIZMO, [a * GIZMO_SCALE, 0, 0]])
    ex, ey = page.evaluate(JS_PROJECT, [GIZMO, [b * GIZMO_SCALE, 0, 0]])
    page.mouse.move(sx, sy)
    page.wait_for_timeout(300)
    changes_before, results_before = (len(x) for x in log.snapshot())
    page.evaluate(JS_RESET)
    page.mouse.down()
    for i in range(1, STEPS + 1):
        page.mouse.move(sx + (ex - sx) * i / STEPS, sy + (ey - sy) * i / STEPS)
        page.wait_for_timeout(STEP_MS)
    page.mouse.up()
    page.wait_for_timeout(SETTLE_MS)
    rec = page.evaluate(JS_TAKE)
    changes, results = log.snapshot()
    changes, results = changes[changes_before:], results[results_before:]
    moves = [t / 1000.0 for t in rec["moves"]][-STEPS:]  # the drag's moves (not the approach)
    frames = [t / 1000.0 for t in rec["frames"]]
    t0, t1 = moves[0], moves[-1]
    fps = sum(1 for t in frames if t0 <= t <= t1) / (t1 - t0)
    hands = [(t / 1000.0, p) for t, p in rec["hands"] if t / 1000.0 >= t0]
    sources = [source_move(t, p, moves, changes, results) for t, p in hands]
    latency = []
    for i, t_move in enumerate(moves):
        later = [t for (t, _p), s in zip(hands, sources, strict=True) if s is not None and s >= i]
        if later:
            latency.append(min(later) - t_move)
    first = hands[0][0] - t0 if hands else float("nan")
    return DragRecord(fps, np.asarray(latency), first, len(hands))


def modes(levers: bool) -> dict[str, QualitySettings]:
    """The rendering modes measured: full, fast, and (``levers``) fast with one lever back."""
    fast, full = SETTINGS["fast"], SETTINGS["full"]
    out = {"full": full, "fast": fast}
    if levers:
        out["fast+shadows"] = dataclasses.replace(fast, shadows=True)
        out["fast+envmap"] = dataclasses.replace(fast, environment_map=True)
        out["fast+dpr"] = dataclasses.replace(fast, pixel_ratio=None)
    return out


def main() -> None:
    """Run the drags and print fps and latency per mode, with ratios against ``full``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="drags per mode")
    parser.add_argument("--levers", action="store_true", help="also fast with one lever back")
    args = parser.parse_args()
    print(machine_line())
    server, app = start_app(None, Path(tempfile.mkdtemp()) / "studies", port=0)
    try:
        app.wait_for_version(0, 60, population=True)
        log = ServerLog(app)
        measured = modes(args.levers)
        records: dict[str, list[DragRecord]] = {name: [] for name in measured}
        with sync_playwright() as p:
            ctx = p.chromium.launch_persistent_context(
                tempfile.mkdtemp(prefix="wd-bench-"),
                executable_path=CHROMIUM,
                headless=True,
                args=ARGS,
                viewport={"width": 1024, "height": 640},
            )
            page = ctx.new_page()
            page.goto(f"http://127.0.0.1:{server.get_port()}/")
            page.wait_for_function(
                "() => (window.__viserTestpoints?.rendererInfo?.render?.triangles ?? 0) > 1000",
                timeout=60_000,
            )
            deadline = time.monotonic() + 30
            while not server.get_clients() and time.monotonic() < deadline:
                time.sleep(0.1)
            (client_id,) = server.get_clients()
            client = server.get_clients()[client_id]
            while app.render_quality.state(client_id) is None and time.monotonic() < deadline:
                time.sleep(0.1)  # the page's own probe has set its automatic quality
            renderer = app.render_quality.state(client_id)
            print(f"WebGL: {renderer.probe.renderer if renderer and renderer.probe else '?'}")
            page.wait_for_timeout(6000)  # SwiftShader warm-up
            page.evaluate(JS_HOOK)
            forward = True
            for _ in range(args.rounds):
                for name, settings in measured.items():
                    apply_settings(client, settings)
                    page.wait_for_timeout(SETTLE_MS)
                    records[name].append(drag(page, log, forward))
                    forward = not forward
            ctx.close()
    finally:
        app.stop()
        server.stop()
    report(records)


def report(records: dict[str, list[DragRecord]]) -> None:
    """Print per mode: fps per drag and median, latency median/p95, ratios against full."""
    base_fps = float(np.median([r.fps for r in records["full"]]))
    base_lat = float(np.median(np.concatenate([r.latency_s for r in records["full"]])))
    print(f"{STEPS}-step drags, {STEP_MS} ms apart; per mode {len(records['full'])} drags")
    for name, recs in records.items():
        fps = np.array([r.fps for r in recs])
        lat = np.concatenate([r.latency_s for r in recs]) * 1e3
        first = np.array([r.first_response_s for r in recs]) * 1e3
        print(
            f"{name:13s} fps {' '.join(f'{f:5.1f}' for f in fps)} (median {np.median(fps):5.1f},"
            f" x{np.median(fps) / base_fps:4.2f})  mouse->hand median {np.median(lat):6.0f} ms"
            f" (x{np.median(lat) / 1e3 / base_lat:4.2f}), p95 {np.percentile(lat, 95):6.0f} ms,"
            f" first move {np.median(first):5.0f} ms, {len(lat)} steps,"
            f" {sum(r.drawn_hand_poses for r in recs)} hand poses drawn"
        )
    fast_fps = float(np.median([r.fps for r in records["fast"]]))
    fast_lat = float(np.median(np.concatenate([r.latency_s for r in records["fast"]]))) * 1e3
    print(
        f"aims (fast): >= {AIM_FPS:.0f} fps: {'met' if fast_fps >= AIM_FPS else 'MISSED'}"
        f" ({fast_fps:.1f}); median <= {AIM_LATENCY_MS:.0f} ms:"
        f" {'met' if fast_lat <= AIM_LATENCY_MS else 'MISSED'} ({fast_lat:.0f} ms)"
    )


if __name__ == "__main__":
    main()
