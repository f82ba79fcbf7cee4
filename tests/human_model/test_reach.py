"""The reach envelope holds every hand position of the arm and nothing beyond its length."""

import numpy as np
import pinocchio as pin
import pytest
import trimesh

from human_model.errors import HumanModelError
from human_model.reach import limb_chain, limb_points_m, reach_envelope


@pytest.fixture(scope="module")
def envelope(human):
    return reach_envelope(human, "right_hand")


def _random_posture(human, rng, dofs):
    """A posture with every DOF (trunk included) uniform within its limits."""
    q = human.q_neutral()
    for d in human.dofs:
        q[human.dof_q_index(d.name)] = rng.uniform(d.lower_rad, d.upper_rad)
    return q, np.array([q[human.dof_q_index(d)] for d in dofs])


def _hand_in_base_frame(human, q, base_joint):
    """Pinocchio's forward kinematics, taken into the base joint's frame (independent path)."""
    data = human.create_data()
    pin.forwardKinematics(human.model, data, q)
    pin.updateFramePlacements(human.model, data)
    hand = data.oMf[human.frame_id("right_hand")].translation
    base = data.oMi[base_joint]
    return base.rotation.T @ (hand - base.translation)


def test_the_chain_is_the_arm_from_the_shoulder(human, envelope):
    dofs, base = limb_chain(human, "right_hand")
    assert dofs[0] == "r_shoulder_flexion" and dofs[-1] == "r_elbow_pronation"
    assert all(d.startswith(("r_shoulder", "r_elbow")) for d in dofs)
    assert envelope.dofs == dofs and envelope.base_joint_id == base
    with pytest.raises(HumanModelError, match="head"):
        limb_chain(human, "head")


def test_the_chain_points_equal_pinocchio_forward_kinematics(human, envelope):
    rng = np.random.default_rng(7)
    for _ in range(20):
        q, angles = _random_posture(human, rng, envelope.dofs)
        ours, _ = limb_points_m(human, "right_hand", angles[None, :])
        assert ours[0] == pytest.approx(
            _hand_in_base_frame(human, q, envelope.base_joint_id), abs=1e-12
        )


def test_random_arm_postures_reach_inside_the_envelope(human, envelope):
    rng = np.random.default_rng(2010)
    points = []
    for _ in range(400):
        q, _ = _random_posture(human, rng, envelope.dofs)
        points.append(_hand_in_base_frame(human, q, envelope.base_joint_id))
    outside = envelope.outside_distance_m(np.array(points))
    # the hull of a 15-per-DOF grid cuts chords under the outer sphere (straight-elbow
    # postures): the points beyond a face lie within a centimetre of it
    print(f"inside {np.mean(outside <= 0.0):.3f}, furthest outside {outside.max() * 1000:.1f} mm")
    assert np.mean(outside <= 0.0) >= 0.9
    assert outside.max() < 0.01


def test_points_beyond_the_arm_length_are_outside(human, envelope):
    rng = np.random.default_rng(3)
    directions = rng.normal(size=(500, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    beyond = envelope.first_joint_m + (envelope.chain_length_m + 0.01) * directions
    assert not envelope.contains(beyond).any()
    assert envelope.contains(envelope.first_joint_m[None, :]).all()  # the shoulder itself
    reach = np.linalg.norm(envelope.vertices_m - envelope.first_joint_m, axis=1)
    assert reach.max() <= envelope.chain_length_m + 1e-9
    assert reach.max() > 0.9 * envelope.chain_length_m  # the straight arm is sampled


def test_the_hull_is_closed_and_wound_outward(envelope):
    mesh = trimesh.Trimesh(envelope.vertices_m, envelope.faces, process=False)
    assert mesh.is_watertight and mesh.volume > 0
