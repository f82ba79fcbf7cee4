import numpy as np
import pinocchio as pin
import pytest

from human_model import Posture
from human_model.balance import balanced_com_xy, support_centre_xy
from human_model.dynamics import HandLoad, static_analysis
from human_model.ik import IKOptions, solve_ik
from human_model.ik.tasks import ComTask


@pytest.mark.parametrize(
    "loads",
    [
        [HandLoad("right_hand", mass_kg=5.0), HandLoad("right_hand", force_N=(49.0, 0.0, 0.0))],
        [HandLoad("left_hand", force_N=(0.0, 30.0, -20.0), moment_Nm=(1.0, 2.0, 0.0))],
        [HandLoad("right_hand", mass_kg=10.0)],
    ],
)
def test_the_balanced_com_puts_the_centre_of_pressure_at_the_chosen_point(human, loads):
    """Solve with the COM target, then check with the full static analysis (independent)."""
    q0 = human.q_neutral()
    targets = {"right_hand": np.array([0.45, -0.22, 1.2]), "left_hand": np.array([0.35, 0.25, 1.0])}
    centre = support_centre_xy(human, q0)
    res = solve_ik(
        human,
        q0,
        targets,
        IKOptions(hold_hands_and_head=False),
        com_target_xy=balanced_com_xy(human, loads, targets, centre),
    )
    assert res.converged
    static = static_analysis(human, res.q, loads)
    np.testing.assert_allclose(static.cop_m, centre, atol=2e-3)
    assert static.cop_inside_support


def test_com_task_jacobian_matches_finite_differences(human, random_posture):
    rng = np.random.default_rng(8)
    task = ComTask(np.array([0.1, -0.05]))
    for _ in range(5):
        q = random_posture(human, rng)
        posture = Posture(human, q)
        e0, jac = task.compute_error(posture), task.compute_jacobian(posture)
        v = rng.normal(size=human.model.nv)
        eps = 1e-6
        fd = (task.compute_error(Posture(human, pin.integrate(human.model, q, eps * v))) - e0) / eps
        np.testing.assert_allclose(jac @ v, fd, atol=1e-5)


def test_pushing_forward_makes_the_body_lean_forward(human):
    q0 = human.q_neutral()
    centre = support_centre_xy(human, q0)
    hand = {"right_hand": np.array([0.45, -0.2, 1.25])}
    quiet = balanced_com_xy(human, [], hand, centre)
    push = balanced_com_xy(human, [HandLoad("right_hand", force_N=(60.0, 0.0, 0.0))], hand, centre)
    np.testing.assert_allclose(quiet, centre)
    assert push[0] - centre[0] == pytest.approx(1.25 * 60.0 / (human.total_mass_kg * 9.81))
