"""``assess()`` on the default scenario (drilling, 10,000-worker population), IK included.

Prints median and p95 after warm-up for the full assessment and for the live path used while
dragging (no population), the ratio between them, and the median time of each stage.

Run: ``.venv/bin/python benchmarks/bench_assess.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from app.pipeline import AssessOptions, assess
from app.scenario import load_scenario
from benchmarks._stats import machine_line, summary, time_calls

SCENARIO = Path(__file__).resolve().parents[1] / "assets" / "scenarios" / "drilling.json"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=40)
    args = parser.parse_args()
    scenario = load_scenario(SCENARIO).scenario
    print(
        f"assess() benchmark on {SCENARIO.name}, {scenario.population.n_workers} workers; {machine_line()}"
    )
    full = time_calls(lambda: assess(scenario), args.repeats, warmup=3)
    live = time_calls(
        lambda: assess(scenario, AssessOptions(population=False)), args.repeats, warmup=3
    )
    print(f"full assessment (with population): {summary(full)}  (aim: median < 20 ms)")
    print(f"live path (no population):         {summary(live)}")
    print(f"ratio full / live (median): {np.median(full) / np.median(live):.2f}x")
    stages: dict[str, list[float]] = {}
    for _ in range(10):
        for key, value in assess(scenario).timing_ms.items():
            stages.setdefault(key, []).append(value)
    print("stages (median ms): " + ", ".join(f"{k} {np.median(v):.2f}" for k, v in stages.items()))


if __name__ == "__main__":
    main()
