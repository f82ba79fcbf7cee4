"""Cost of the scene overlays (missed-target line, hole numbers and ring, reach envelope).

``DesignerScene.show`` of two alternating drilling results (every write changes a value) is
timed in this process on a real viser server with no browser, in four variants run in
interleaved blocks of ten:
without the overlays (``SceneOverlays.show`` a no-op: the baseline), with them, with the
reach envelope on, and for two results whose target is out of reach (the line drawn). The
reach envelope's first computation (once per worker) is timed on its own.

Run: ``.venv/bin/python benchmarks/bench_scene_overlays.py [--samples N]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import viser

from app.pipeline import AssessOptions, assess
from app.scenario import Scenario, load_scenario
from app.web.app import DEFAULT_SCENARIO
from app.web.edits import with_target
from app.web.scene import DesignerScene, human_of
from app.web.scene_overlays import SceneOverlays
from benchmarks._stats import machine_line, summary
from human_model.reach import reach_envelope


def _results(scenario: Scenario, targets: list[tuple[float, float, float]]) -> list:
    out = []
    for t in targets:
        s = with_target(scenario, "right_hand", t)
        out.append((assess(s, AssessOptions(population=False)), s))
    return out


def main() -> None:
    """Print the medians and p95 of each variant and their ratio to the baseline."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=200)
    args = parser.parse_args()
    print(machine_line())
    scenario = load_scenario(DEFAULT_SCENARIO).scenario
    reached = _results(scenario, [(0.38, -0.2, 1.25), (0.40, -0.2, 1.27)])
    missed = _results(scenario, [(0.38, -0.2, 2.40), (0.40, -0.2, 2.45)])
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        scene = DesignerScene(server, Path(tempfile.mkdtemp()), lambda _joint: None)
        real_show = scene.overlays.show
        variants: dict[str, list[float]] = {
            "no overlays": [],
            "overlays": [],
            "overlays + envelope": [],
            "missed": [],
        }
        for a, s in reached + missed:  # warm-up: meshes, labels, envelope
            scene.show(a, s)
        block = 10
        for _ in range(max(args.samples // block, 1)):
            for name, times in variants.items():  # blocks of each variant, interleaved
                results = missed if name == "missed" else reached
                scene.overlays.show = (  # type: ignore[method-assign]
                    (lambda *_a: None) if name == "no overlays" else real_show
                )
                scene.overlays.reach.set_enabled(name == "overlays + envelope")
                for j in range(block + 1):
                    a, s = results[j % 2]  # the previous call showed the other pose
                    t0 = time.perf_counter()
                    with server.atomic():
                        scene.show(a, s)
                    if j > 0:  # the block's first call changes variant: not timed
                        times.append(time.perf_counter() - t0)
        base = float(np.median(variants["no overlays"]))
        for name, times in variants.items():
            arr = np.array(times)
            print(f"scene.show, {name:20s}: {summary(arr)}  ratio {np.median(arr) / base:.2f}")
        human = human_of(scenario.worker)
        t0 = time.perf_counter()
        reach_envelope(human)
        print(f"reach envelope, first computation: {(time.perf_counter() - t0) * 1e3:.0f} ms")
        assert isinstance(scene.overlays, SceneOverlays)
    finally:
        server.stop()


if __name__ == "__main__":
    main()
