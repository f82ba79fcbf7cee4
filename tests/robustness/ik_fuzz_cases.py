"""Case generator shared by the fast IK fuzz test and the full run in benchmarks/fuzz_ik.py."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from human_model import HumanModel

KINDS = (
    "reachable",
    "random",
    "unreachable",
    "on_shoulder",
    "at_limits",
    "non_finite",
    "both_hands",
)


def make_case(
    human: HumanModel, rng: np.random.Generator, kind: str
) -> tuple[np.ndarray, dict, bool]:
    """(start posture, targets, expect_error) for one fuzz case of ``kind``."""
    q0 = human.q_neutral()
    lo, hi = human.lower_limits_rad, human.upper_limits_rad
    if kind == "at_limits":  # start with every angle on one of its limits
        q0 = q0.copy()
        q0[7:] = np.where(rng.random(lo.size) < 0.5, lo, hi)
    if kind in ("reachable", "both_hands"):
        q = q0.copy()
        upper = [
            i
            for i, n in enumerate(human.dof_names)
            if not any(k in n for k in ("hip", "knee", "ankle"))
        ]
        q[7 + np.array(upper)] = rng.uniform(lo[upper], hi[upper])
        targets = {"right_hand": human.effector_placement(q, "right_hand").translation}
        if kind == "both_hands":
            targets["left_hand"] = human.effector_placement(q, "left_hand").translation
        return q0, targets, False
    if kind == "random":
        return q0, {"right_hand": rng.uniform([-1.0, -1.0, -0.2], [1.5, 1.0, 2.5])}, False
    if kind == "unreachable":
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        return (
            q0,
            {"left_hand": np.array([0.0, 0.0, 1.0]) + rng.uniform(2.0, 50.0) * direction},
            False,
        )
    if kind == "on_shoulder":
        data = human.create_data()
        pin.forwardKinematics(human.model, data, q0)
        shoulder = data.oMi[human.joint_id("r_shoulder_flexion")].translation
        return q0, {"right_hand": shoulder + rng.normal(scale=1e-6, size=3)}, False
    if kind == "at_limits":
        return q0, {"right_hand": rng.uniform([0.0, -0.8, 0.5], [0.8, 0.4, 2.0])}, False
    bad = rng.uniform(-1.0, 1.0, size=3)
    bad[rng.integers(0, 3)] = rng.choice([math.nan, math.inf, -math.inf])
    return q0, {"right_hand": bad}, True
