"""Locked DOF (``IKOptions.locked_dofs``): held exactly at their start angle, the rest solved.

The Posture panel locks a joint at the angle the designer set; the IK must then meet the
targets with the other DOF only. Checked: a locked DOF ends bit-for-bit at its start angle
(compiled and numpy steps, single and batched solves, reused problems), a reachable target is
still met by the other DOF, the answer differs from the unlocked one (the lock acts), the held
angles are not reported as joint limits, and an unknown name is refused with the DOF listed.
"""

from dataclasses import replace

import numpy as np
import pytest

from human_model.errors import InvalidPostureError
from human_model.ik import IKOptions, predict_posture, solve_ik, solve_ik_batch
from human_model.loads import HandLoad
from human_model.model import BASE_NQ
from human_model.strength import JointStrengthModel

ARM = ("r_elbow_flexion", "r_shoulder_rotation")


def _locked_angles(human, q, names):
    return np.array([q[BASE_NQ + human.dof_names.index(n)] for n in names])


def _start_and_target(human, random_posture, rng):
    """A start posture with the elbow bent, and a hand target some other posture reaches."""
    upper = [d for d in human.dof_names if d.startswith(("r_shoulder", "r_elbow", "r_wrist"))]
    start = random_posture(human, rng, upper)
    goal = random_posture(human, rng, upper)
    goal[BASE_NQ + human.dof_names.index("r_elbow_flexion")] = start[
        BASE_NQ + human.dof_names.index("r_elbow_flexion")
    ]  # the locked elbow can reach it: the goal has the same elbow angle
    return start, human.effector_placement(goal, "right_hand").translation


@pytest.mark.parametrize("compiled", [True, False])
def test_a_locked_dof_stays_exactly_at_its_start_angle_and_the_target_is_met(
    human, random_posture, compiled
):
    rng = np.random.default_rng(3)
    opts = IKOptions(locked_dofs=("r_elbow_flexion",), compiled_step=compiled)
    met = 0
    for _ in range(12):
        start, target = _start_and_target(human, random_posture, rng)
        locked = solve_ik(human, start, {"right_hand": target}, opts)
        free = solve_ik(human, start, {"right_hand": target}, replace(opts, locked_dofs=()))
        assert np.array_equal(
            _locked_angles(human, locked.q, ["r_elbow_flexion"]),
            _locked_angles(human, start, ["r_elbow_flexion"]),
        )
        assert "r_elbow_flexion" not in locked.dofs_at_limit
        met += locked.converged
        elbow_free = _locked_angles(human, free.q, ["r_elbow_flexion"])[0]
        elbow_start = _locked_angles(human, start, ["r_elbow_flexion"])[0]
        assert free.converged and abs(elbow_free - elbow_start) > 1e-6  # the lock is what held it
    assert met >= 10  # the shoulder, wrist and trunk still meet reachable targets


def test_several_locks_hold_in_batched_and_reused_solves(human, random_posture):
    rng = np.random.default_rng(8)
    opts = IKOptions(locked_dofs=ARM)
    starts, targets = [], []
    for _ in range(6):
        start, target = _start_and_target(human, random_posture, rng)
        starts.append(start)
        targets.append({"right_hand": target})
    batch = solve_ik_batch([human] * 6, starts, targets, opts)
    for start, target, got in zip(starts, targets, batch, strict=True):
        assert np.array_equal(_locked_angles(human, got.q, ARM), _locked_angles(human, start, ARM))
        reused = solve_ik(human, start, target, opts)  # the thread's problem, aimed anew
        fresh = solve_ik(human, start, target, replace(opts, reuse_setup=False))
        assert np.array_equal(reused.q, fresh.q)
        assert np.array_equal(
            _locked_angles(human, reused.q, ARM), _locked_angles(human, start, ARM)
        )


def test_a_locked_angle_outside_the_limits_is_held_on_the_nearest_limit(human):
    q = human.q_neutral()
    i = human.dof_names.index("r_elbow_flexion")
    q[BASE_NQ + i] = human.upper_limits_rad[i] + 0.5
    target = human.effector_placement(human.q_neutral(), "right_hand").translation + 0.05
    got = solve_ik(human, q, {"right_hand": target}, IKOptions(locked_dofs=("r_elbow_flexion",)))
    assert got.q[BASE_NQ + i] == human.upper_limits_rad[i]


def test_an_unknown_locked_name_is_refused_with_the_dof_listed(human):
    with pytest.raises(InvalidPostureError, match=r"'r_elbo' is not a DOF.*r_elbow_flexion"):
        solve_ik(human, human.q_neutral(), {}, IKOptions(locked_dofs=("r_elbo",)))


def test_the_predicted_posture_keeps_the_locks(human, random_posture):
    rng = np.random.default_rng(4)
    start, target = _start_and_target(human, random_posture, rng)
    strength = JointStrengthModel.from_anthropometry(human.anthropometry)
    loads = (HandLoad("right_hand", mass_kg=5.0),)
    kw = {"loads": loads, "strength": strength, "max_iterations": 15}
    opts = IKOptions(locked_dofs=ARM)
    got = predict_posture(human, start, {"right_hand": target}, ik_options=opts, **kw)
    assert got.iterations > 0 and got.within_limits
    assert np.array_equal(_locked_angles(human, got.q, ARM), _locked_angles(human, start, ARM))
    free = predict_posture(human, start, {"right_hand": target}, **kw)
    assert (
        np.abs(_locked_angles(human, free.q, ARM) - _locked_angles(human, start, ARM)).max() > 1e-6
    )
