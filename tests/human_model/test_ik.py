import math

import numpy as np
import pinocchio as pin
import pytest

from human_model import InvalidPostureError, InvalidTargetError, Posture
from human_model.ik import FrameTask, IKOptions, IKTarget, solve_ik
from human_model.transforms import rotation_to_wxyz

LEGS = ("hip", "knee", "ankle")


def upper_body(human):
    return [n for n in human.dof_names if not any(k in n for k in LEGS)]


def test_the_documented_entry_point(human):
    res = solve_ik(human, human.q_neutral(), {"right_hand": IKTarget(position=(0.5, -0.2, 1.3))})
    assert res.converged
    assert res.residuals["right_hand"].position_m < 1e-3
    assert res.iterations >= 1
    assert human.effector_placement(res.q, "right_hand").translation == pytest.approx(
        [0.5, -0.2, 1.3], abs=1e-3
    )


def test_500_random_reachable_targets(human, random_posture):
    """Targets at the forward kinematics of random in-limit postures: >= 98 % within 2 mm."""
    rng = np.random.default_rng(2026)
    q0 = human.q_neutral()
    dofs = upper_body(human)
    within, n = 0, 500
    for k in range(n):
        q_goal = random_posture(human, rng, dofs)
        targets = {"right_hand": human.effector_placement(q_goal, "right_hand").translation}
        if k % 2:  # half of the cases move both hands
            targets["left_hand"] = human.effector_placement(q_goal, "left_hand").translation
        res = solve_ik(human, q0, targets)
        assert np.all(np.isfinite(res.q))
        assert human.within_limits(res.q), human.dof_names
        within += res.position_error_m <= 2e-3
        assert res.residuals["right_foot"].position_m < 1e-3  # feet stay put
    assert within / n >= 0.98


def test_full_body_targets_including_the_feet(human, random_posture):
    rng = np.random.default_rng(5)
    q0 = human.q_neutral()
    legs = [n for n in human.dof_names if any(k in n for k in ("knee", "ankle", "hip_flexion"))]
    ok = 0
    for _ in range(40):
        q_goal = random_posture(human, rng, upper_body(human) + legs)
        q_goal[:3] += rng.normal(scale=0.05, size=3)
        targets = {}
        for e in human.effector_names:
            goal = human.effector_placement(q_goal, e)
            quat = rotation_to_wxyz(goal.rotation) if e.endswith("foot") else None
            targets[e] = IKTarget(position=goal.translation, orientation_wxyz=quat)
        res = solve_ik(human, q0, targets, IKOptions(max_iterations=300))
        assert human.within_limits(res.q) and np.all(np.isfinite(res.q))
        ok += res.position_error_m <= 2e-3
    # random whole-body postures with the pelvis moved are far from the start; a few end in
    # local minima against the joint limits (the hand-target acceptance test is above)
    assert ok / 40 >= 0.85


def test_unreachable_target_returns_the_closest_posture(human):
    q0 = human.q_neutral()
    shoulder = human.effector_placement(q0, "right_hand").translation
    target = np.array([3.0, -0.2, 1.3])
    res = solve_ik(human, q0, {"right_hand": target})
    assert not res.converged
    assert np.all(np.isfinite(res.q)) and human.within_limits(res.q)
    hand = human.effector_placement(res.q, "right_hand").translation
    assert res.residuals["right_hand"].position_m == pytest.approx(np.linalg.norm(hand - target))
    assert res.position_error_m > 1.5  # the body does not float off toward it
    assert (
        res.residuals["right_foot"].position_m < 2e-3
        and res.residuals["left_foot"].position_m < 2e-3
    )
    assert hand[0] > shoulder[0] + 0.3  # but it does reach toward it


def test_target_inside_the_body_or_on_the_shoulder_is_handled(human):
    q0 = human.q_neutral()
    shoulder = q0.copy()
    data = human.create_data()
    pin.forwardKinematics(human.model, data, q0)
    centre = data.oMi[human.joint_id("r_shoulder_flexion")].translation
    for target in (centre, centre + [0.0, 0.0, 1e-9], np.zeros(3), [0.0, 0.0, 5.0]):
        res = solve_ik(human, shoulder, {"right_hand": np.asarray(target)})
        assert np.all(np.isfinite(res.q)) and human.within_limits(res.q)


@pytest.mark.parametrize("bad", [(math.nan, 0.0, 1.0), (0.0, math.inf, 1.0), (1.0, 2.0), "abc"])
def test_non_finite_or_malformed_targets_are_clear_errors(human, bad):
    with pytest.raises(InvalidTargetError):
        solve_ik(human, human.q_neutral(), {"right_hand": IKTarget(position=bad)})


def test_unknown_effector_and_bad_start_posture(human):
    with pytest.raises(InvalidTargetError, match="valid effectors"):
        solve_ik(human, human.q_neutral(), {"right_elbow": (0.3, 0.0, 1.0)})
    with pytest.raises(InvalidPostureError, match="shape"):
        solve_ik(human, np.zeros(3), {"right_hand": (0.3, 0.0, 1.0)})
    q = human.q_neutral()
    q[10] = math.nan
    with pytest.raises(InvalidPostureError, match="non-finite"):
        solve_ik(human, q, {"right_hand": (0.3, 0.0, 1.0)})


def test_limits_hold_even_when_the_target_needs_more(human):
    q0 = human.q_neutral()
    # straight behind the back: needs more shoulder extension than the 60 deg allowed
    res = solve_ik(human, q0, {"right_hand": (-0.6, -0.2, 1.0)})
    assert human.within_limits(res.q)
    assert res.dofs_at_limit


def test_orientation_target(human):
    q0 = human.q_neutral()
    q_goal = human.with_angles(
        q0, {"r_shoulder_flexion": 1.2, "r_elbow_flexion": 0.8, "r_elbow_pronation": 0.5}
    )
    goal = human.effector_placement(q_goal, "right_hand")
    target = IKTarget(position=goal.translation, orientation_wxyz=rotation_to_wxyz(goal.rotation))
    res = solve_ik(human, q0, {"right_hand": target})
    assert res.converged
    assert res.rotation_error_rad < 1e-3


def test_warm_start_makes_a_small_move_cheap(human):
    q0 = human.q_neutral()
    first = solve_ik(human, q0, {"right_hand": (0.45, -0.25, 1.2)})
    again = solve_ik(human, first.q, {"right_hand": (0.46, -0.25, 1.2)})
    assert again.converged and again.iterations <= first.iterations


def test_untargeted_effectors_keep_their_place(human):
    q0 = human.q_neutral()
    res = solve_ik(human, q0, {"right_hand": (0.45, -0.3, 1.25)})
    for name in ("left_hand", "head", "right_foot", "left_foot"):
        assert res.residuals[name].position_m < 2e-3, name
    free = solve_ik(human, q0, {"right_hand": (0.45, -0.3, 1.25)}, IKOptions(hold_untargeted=False))
    assert free.converged


@pytest.mark.parametrize("with_orientation", [False, True])
def test_task_jacobians_match_finite_differences(human, random_posture, with_orientation):
    rng = np.random.default_rng(11)
    fid = human.frame_id("right_hand")
    for _ in range(10):
        q = random_posture(human, rng)
        posture = Posture(human, q)
        goal_rot = pin.exp3(rng.normal(size=3)) if with_orientation else None
        task = FrameTask(fid, rng.normal(size=3), goal_rot)
        e0, jac = task.compute_error(posture), task.compute_jacobian(posture)
        eps = 1e-6
        for _ in range(5):
            v = rng.normal(size=human.model.nv)
            v /= np.linalg.norm(v)
            q_eps = pin.integrate(human.model, q, eps * v)
            fd = (task.compute_error(Posture(human, q_eps)) - e0) / eps
            np.testing.assert_allclose(jac @ v, fd, atol=2e-5)
