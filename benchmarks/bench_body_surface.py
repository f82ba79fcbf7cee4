"""Time to build one worker's display surface (``segment_meshes``), run when the worker changes.

Prints median and p95 after warm-up of :func:`human_model.meshes.segment_meshes` for a
5th-percentile woman and a 95th-percentile man, the triangle count per segment and in total,
and, timed in the same run as a baseline, building the model itself
(``HumanModel.from_anthropometry``), which the app also does when the worker changes.

Run: ``.venv/bin/python benchmarks/bench_body_surface.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import sys
from functools import partial
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks._stats import machine_line, summary, time_calls  # noqa: E402
from human_model import Anthropometry, HumanModel  # noqa: E402
from human_model.meshes import segment_meshes  # noqa: E402


def main() -> None:
    """Run the benchmark and print the results."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args()
    print(machine_line())
    for label, anth in (
        ("5th-percentile woman", Anthropometry.from_percentiles("female", 5.0)),
        ("95th-percentile man", Anthropometry.from_percentiles("male", 95.0)),
    ):
        human = HumanModel.from_anthropometry(anth)
        meshes = segment_meshes(human)
        counts = {name: len(m.faces) for name, m in meshes.items()}
        build = time_calls(partial(segment_meshes, human), args.repeats)
        model = time_calls(partial(HumanModel.from_anthropometry, anth), args.repeats)
        print(f"{label}: {sum(counts.values()):,} triangles: {counts}")
        print(f"  segment_meshes:   {summary(build)}")
        print(f"  model (baseline): {summary(model)}")
        print(f"  ratio surface / model build: {np.median(build) / np.median(model):.2f}")


if __name__ == "__main__":
    main()
