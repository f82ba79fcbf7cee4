"""Analysis of a 10-minute recording at 30 Hz (18,000 frames): torques, quasi-static check, fatigue.

The recording is the synthetic reach-and-squat of ``human_model.motion.bvh_synth`` (3 s)
repeated 200 times, with a 2 kg tool in the right hand. One analysis is:

1. ``torque_series``: static torques of all 28 DOF in every frame;
2. ``quasi_static_check``: finite-difference velocities, RNEA inertial torques, criterion;
3. relative loads ``|tau| / strength`` (a nominal 100 N*m for every DOF), the Ma model for all
   28 DOF exactly per sample interval (``ma_capacity_series``) and the three-compartment model
   for the most loaded DOF (``tcc_capacity_series``), over 3 cycles with 60 s rests.

Prints median and p95 after warm-up for the whole analysis (aim: median < 2 s), each stage,
and the cost per frame.

Run: ``.venv/bin/python benchmarks/bench_motion.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._stats import machine_line, summary, time_calls  # noqa: E402
from fatigue import ThreeCompartmentModel  # noqa: E402
from fatigue.series import (  # noqa: E402
    ma_capacity_series,
    relative_load_series,
    tcc_capacity_series,
)
from human_model import Anthropometry, HumanModel  # noqa: E402
from human_model.dynamics import HandLoad  # noqa: E402
from human_model.motion import (  # noqa: E402
    JointTrajectory,
    quasi_static_check,
    torque_series,
)
from human_model.motion.bvh_synth import synthetic_motion  # noqa: E402

RATE_HZ = 30.0
DURATION_S = 600.0
STRENGTH_NM = 100.0
LOADS = (HandLoad("right_hand", mass_kg=2.0),)


def recording(human: HumanModel) -> JointTrajectory:
    """18,000 frames: the 3 s synthetic motion (90 intervals) repeated back to back."""
    cycle = synthetic_motion(human, duration_s=3.0, rate_hz=RATE_HZ)
    q = cycle.configurations(human)[:-1]  # the last frame equals the first
    n = int(DURATION_S * RATE_HZ)
    reps = -(-n // q.shape[0])
    qs = np.tile(q, (reps, 1))[:n]
    return JointTrajectory.from_configurations(np.arange(n) / RATE_HZ, qs)


def analyse(human: HumanModel, traj: JointTrajectory) -> dict[str, object]:
    """The whole analysis of one recording."""
    tau = torque_series(human, traj, LOADS)
    check = quasi_static_check(human, traj, tau)
    f, _ = relative_load_series(tau, STRENGTH_NM)
    times, ma_cap, ma_end = ma_capacity_series(traj.t_s, f, 1.0 / 0.7562, 0.1, 3, 60.0)
    worst = int(np.argmax(f.mean(axis=0)))
    tcc = ThreeCompartmentModel.for_joint("shoulder")
    _, tcc_cap, tcc_end = tcc_capacity_series(traj.t_s, f[:, worst], tcc, 3, 60.0)
    return {"tau": tau, "check": check, "ma": ma_cap, "tcc": tcc_cap, "worst": worst}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    human = HumanModel.from_anthropometry(Anthropometry(sex="male", stature_m=1.75, mass_kg=75.0))
    traj = recording(human)
    n = traj.n_frames
    print(
        f"motion analysis benchmark: {n} frames ({traj.duration_s:.0f} s at {RATE_HZ:g} Hz); {machine_line()}"
    )
    total = time_calls(lambda: analyse(human, traj), args.repeats, warmup=1)
    print(f"whole analysis:        {summary(total, 1.0, 's')}  (aim: median < 2 s)")
    print(f"per frame:             {np.median(total) / n * 1e6:.1f} us (median)")
    tau = torque_series(human, traj, LOADS)
    f, _ = relative_load_series(tau, STRENGTH_NM)
    stages = {
        "torque_series": lambda: torque_series(human, traj, LOADS),
        "quasi_static_check": lambda: quasi_static_check(human, traj, tau),
        "Ma, 28 DOF, 3 cycles": lambda: ma_capacity_series(traj.t_s, f, 1.3, 0.1, 3, 60.0),
        "3CC, 1 DOF, 3 cycles": lambda: tcc_capacity_series(
            traj.t_s, f[:, 0], ThreeCompartmentModel.for_joint("shoulder"), 3, 60.0
        ),
    }
    for name, fn in stages.items():
        samples = time_calls(fn, args.repeats, warmup=1)
        print(f"  {name:<22} {summary(samples)}  ({np.median(samples) / n * 1e6:.1f} us/frame)")


if __name__ == "__main__":
    main()
