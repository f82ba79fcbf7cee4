"""Timing helpers shared by the benchmark scripts: median and p95 after warm-up."""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable

import numpy as np


def machine_line() -> str:
    """One line naming the CPU count, Python and platform, printed with every benchmark."""
    return f"{platform.python_implementation()} {platform.python_version()}, {os.cpu_count()} cores, {platform.machine()}"


def time_calls(fn: Callable[[], object], repeats: int, warmup: int = 3) -> np.ndarray:
    """Wall times (s) of ``repeats`` calls of ``fn`` after ``warmup`` untimed calls."""
    for _ in range(warmup):
        fn()
    out = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        fn()
        out[i] = time.perf_counter() - t0
    return out


def summary(samples_s: np.ndarray, unit: float = 1e-3, label: str = "ms") -> str:
    """``median X, p95 Y <label>`` of timing samples."""
    return (
        f"median {np.median(samples_s) / unit:.3f} {label}, "
        f"p95 {np.percentile(samples_s, 95) / unit:.3f} {label}"
    )
