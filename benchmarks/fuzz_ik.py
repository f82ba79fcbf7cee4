"""Full IK fuzz run: 100,000 cases (random, unreachable, degenerate, at the limits, non-finite).

Prints, per case kind: cases, NaN results, limit violations, unexpected exceptions, share
within 2 mm (reachable kinds) and the median and maximum solve time. The fast version of the
same cases runs in ``make test`` (tests/robustness/test_fuzz_ik.py).

Run: ``.venv/bin/python benchmarks/fuzz_ik.py [--cases N]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks._stats import machine_line  # noqa: E402
from human_model import Anthropometry, HumanModel, InvalidTargetError  # noqa: E402
from human_model.ik import solve_ik  # noqa: E402
from tests.robustness.ik_fuzz_cases import KINDS, make_case  # noqa: E402


@dataclass
class KindStats:
    """Counters of one case kind."""

    n: int = 0
    nan: int = 0
    limits: int = 0
    exceptions: int = 0
    met: int = 0
    times: list[float] = field(default_factory=list)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    humans = [
        HumanModel.from_anthropometry(Anthropometry.from_percentiles(sex, p))
        for sex in ("male", "female")
        for p in (5, 50, 95)
    ]
    print(f"IK fuzz: {args.cases} cases over {len(humans)} bodies; {machine_line()}")
    stats = {k: KindStats() for k in KINDS}
    for i in range(args.cases):
        kind = KINDS[i % len(KINDS)]
        human = humans[i % len(humans)]
        q0, targets, expect_error = make_case(human, rng, kind)
        st = stats[kind]
        st.n += 1
        t0 = time.perf_counter()
        try:
            res = solve_ik(human, q0, targets)
        except InvalidTargetError:
            if not expect_error:
                st.exceptions += 1
            continue
        except Exception:  # noqa: BLE001 - counted
            st.exceptions += 1
            continue
        st.times.append(time.perf_counter() - t0)
        if expect_error:
            st.exceptions += 1  # a non-finite target must be refused
        st.nan += int(not np.all(np.isfinite(res.q)))
        st.limits += int(not human.within_limits(res.q))
        st.met += int(res.position_error_m < 2e-3)
    print(
        f"{'kind':12s} {'cases':>7s} {'NaN':>5s} {'limits':>6s} {'errors':>6s} {'<2 mm':>7s} {'median ms':>9s} {'max ms':>8s}"
    )
    for kind, st in stats.items():
        times = np.array(st.times) * 1e3 if st.times else np.array([0.0])
        share = f"{100 * st.met / max(len(st.times), 1):.1f}%" if st.times else "-"
        print(
            f"{kind:12s} {st.n:7d} {st.nan:5d} {st.limits:6d} {st.exceptions:6d} {share:>7s} "
            f"{np.median(times):9.2f} {times.max():8.1f}"
        )
    total = {
        k: sum(getattr(st, k) for st in stats.values())
        for k in ("n", "nan", "limits", "exceptions")
    }
    print(
        f"total: {total['n']} cases, {total['nan']} NaN, {total['limits']} limit violations, {total['exceptions']} unexpected exceptions"
    )


if __name__ == "__main__":
    main()
