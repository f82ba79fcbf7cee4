import numpy as np
import pinocchio as pin
import pytest

from human_model.urdf import export_urdf, joint_name_map, map_configuration


@pytest.mark.parametrize("fixture", ["human", "woman"])
def test_urdf_round_trip_gives_the_same_masses_and_kinematics(
    fixture, request, tmp_path, random_posture
):
    human = request.getfixturevalue(fixture)
    path = tmp_path / "human.urdf"
    path.write_text(export_urdf(human))
    other = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    assert other.nq == human.model.nq and other.nv == human.model.nv
    assert pin.computeTotalMass(other) == pytest.approx(
        pin.computeTotalMass(human.model), rel=1e-10
    )
    for src, dst in joint_name_map(human, other).items():
        a, b = human.model.inertias[src], other.inertias[dst]
        assert b.mass == pytest.approx(a.mass, rel=1e-10, abs=1e-12)
        np.testing.assert_allclose(b.lever, a.lever, atol=1e-10)
        np.testing.assert_allclose(b.inertia, a.inertia, atol=1e-10)
        if src > 1:
            i_src, i_dst = human.model.idx_qs[src], other.idx_qs[dst]
            assert other.lowerPositionLimit[i_dst] == pytest.approx(
                human.model.lowerPositionLimit[i_src]
            )
            assert other.upperPositionLimit[i_dst] == pytest.approx(
                human.model.upperPositionLimit[i_src]
            )
    rng = np.random.default_rng(3)
    d1, d2 = human.create_data(), other.createData()
    for _ in range(20):
        q = random_posture(human, rng)
        q[:3] = rng.normal(size=3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        pin.framesForwardKinematics(human.model, d1, q)
        pin.framesForwardKinematics(other, d2, map_configuration(human, other, q))
        for name in (*human.effector_names, *(s.name for s in human.segments)):
            m1 = d1.oMf[human.model.getFrameId(name)]
            m2 = d2.oMf[other.getFrameId(name)]
            np.testing.assert_allclose(m2.homogeneous, m1.homogeneous, atol=1e-9, err_msg=name)
        c1 = pin.centerOfMass(human.model, d1, q)
        c2 = pin.centerOfMass(other, d2, map_configuration(human, other, q))
        np.testing.assert_allclose(c2, c1, atol=1e-9)
