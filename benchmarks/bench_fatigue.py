"""Benchmark: closed-form Ma model for 10^6 worker-schedules against solve_ivp on a sample.

Run: ``.venv/bin/python benchmarks/bench_fatigue.py`` (about 10-20 s).

Each worker has its own fatigue rate k (from m ~ N(0.7562, 0.4347) truncated > 0), recovery
rate R ~ U(0.05, 1) /min and relative load f ~ U(0.1, 0.6), on 5 x (60 s work + 30 s rest).
The closed form computes endurance and end-of-schedule capacity for all workers at once
(numpy broadcasting, a loop over the 9 segments only). The reference integrates the same ODEs
per worker with scipy ``solve_ivp`` (DOP853, rtol 1e-10, atol 1e-12, terminal failure event).

Measured on the development machine (AMD EPYC, 2 cores, Python 3.11, numpy 2.4.6, scipy 1.17.1):
see the closing report of issue 3 / docs/fatigue.md for the figures.
"""

from __future__ import annotations

import math
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from fatigue import MaFatigueModel, Schedule  # noqa: E402
from fatigue.population import TruncatedNormal  # noqa: E402

N_WORKERS = 1_000_000
N_REFERENCE = 200
REPEATS = 7


def _workers(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    m = TruncatedNormal(0.7562, 0.4347).sample(rng, n)
    return 1.0 / m, rng.uniform(0.05, 1.0, n), rng.uniform(0.1, 0.6, n)


def closed_form(k: np.ndarray, R: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    s = Schedule.cycles(5, work_s=60.0, rest_s=30.0, relative_load=f)
    model = MaFatigueModel(k_per_min=k, R_per_min=R)
    return np.asarray(model.endurance_s(s)), model.segment_start_capacity(s)[..., -1]


def reference(k: float, R: float, f: float) -> tuple[float, float]:
    """Endurance (s) and final capacity by numerical integration (minutes inside)."""
    c, t0, fail = 1.0, 0.0, math.inf
    for i in range(5):

        def event(t: float, y: np.ndarray) -> float:
            return float(y[0] - f)

        sol = solve_ivp(
            lambda t, y: -k * f * y,
            (t0, t0 + 1.0),
            [c],
            method="DOP853",
            rtol=1e-10,
            atol=1e-12,
            events=event,
        )
        ev = sol
        if math.isinf(fail) and ev.t_events[0].size:
            fail = float(ev.t_events[0][0]) * 60.0
        c, t0 = float(sol.y[0, -1]), t0 + 1.0
        if i < 4:
            sol = solve_ivp(
                lambda t, y: R * (1.0 - y),
                (t0, t0 + 0.5),
                [c],
                method="DOP853",
                rtol=1e-10,
                atol=1e-12,
            )
            c, t0 = float(sol.y[0, -1]), t0 + 0.5
    return fail, c


def main() -> None:
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"{platform.processor() or platform.machine()}"
    )
    k, R, f = _workers(N_WORKERS, seed=0)
    closed_form(k[:1000], R[:1000], f[:1000])  # warm-up
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        end_s, cap = closed_form(k, R, f)
        times.append(time.perf_counter() - t0)
    med, p95 = float(np.median(times)), float(np.percentile(times, 95))
    print(
        f"closed form, {N_WORKERS:,} workers x 5 cycles: median {med * 1e3:.1f} ms, p95 {p95 * 1e3:.1f} ms "
        f"({'<' if p95 < 1.0 else '>='} 1 s)"
    )

    idx = np.linspace(0, N_WORKERS - 1, N_REFERENCE).astype(int)
    t0 = time.perf_counter()
    ref = [reference(float(k[i]), float(R[i]), float(f[i])) for i in idx]
    t_ref = time.perf_counter() - t0
    ref_end = np.array([r[0] for r in ref])
    ref_cap = np.array([r[1] for r in ref])
    both_inf = np.isinf(ref_end) & np.isinf(end_s[idx])
    assert np.array_equal(np.isinf(ref_end), np.isinf(end_s[idx])), "completion status differs"
    diff_end = np.subtract(ref_end, end_s[idx], out=np.zeros(N_REFERENCE), where=~both_inf)
    err_end = float(np.max(np.abs(diff_end)))
    err_cap = float(np.max(np.abs(ref_cap - cap[idx])))
    per_closed = med / N_WORKERS
    per_ref = t_ref / N_REFERENCE
    print(f"solve_ivp, {N_REFERENCE} workers: {per_ref * 1e3:.2f} ms per worker")
    print(f"closed form: {per_closed * 1e9:.1f} ns per worker; ratio {per_ref / per_closed:,.0f}x")
    print(
        f"max abs error: capacity {err_cap:.2e}, endurance {err_end:.2e} s "
        f"({int(np.sum(~np.isinf(ref_end)))} of {N_REFERENCE} sampled workers fail)"
    )


if __name__ == "__main__":
    main()
