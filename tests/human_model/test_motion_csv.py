import math

import numpy as np
import pytest

from human_model.motion import (
    InvalidTrajectoryError,
    JointLimitError,
    JointTrajectory,
    MotionFileError,
    read_joint_csv,
    write_joint_csv,
)
from human_model.skeleton import dof_specs

DOFS = [s.name for s in dof_specs()]


def _random_trajectory(human, random_posture, rng, n=40, with_pelvis=True):
    t = np.cumsum(rng.uniform(0.01, 0.05, n))
    q = np.array([random_posture(human, rng) for _ in range(n)])
    if with_pelvis:
        q[:, :3] += rng.normal(0.0, 0.1, (n, 3))
        quat = rng.normal(size=(n, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    return JointTrajectory.from_configurations(t, q, with_pelvis=with_pelvis)


def _csv(columns, rows):
    return ",".join(columns) + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n"


@pytest.mark.parametrize("with_pelvis", [True, False])
def test_export_then_import_is_bit_exact(human, random_posture, with_pelvis):
    traj = _random_trajectory(
        human, random_posture, np.random.default_rng(1), with_pelvis=with_pelvis
    )
    back, warnings = read_joint_csv(write_joint_csv(traj), limits="refuse")
    assert warnings == []
    assert np.array_equal(back.t_s, traj.t_s)
    assert np.array_equal(back.angles_rad, traj.angles_rad)
    if with_pelvis:
        assert np.array_equal(back.pelvis_position_m, traj.pelvis_position_m)
        assert np.array_equal(back.pelvis_orientation_wxyz, traj.pelvis_orientation_wxyz)
        assert np.array_equal(back.configurations(human), traj.configurations(human))
    else:
        assert back.pelvis_position_m is None and back.pelvis_orientation_wxyz is None
    assert write_joint_csv(back) == write_joint_csv(traj)


def test_round_trip_through_a_file_and_degrees(human, random_posture, tmp_path):
    traj = _random_trajectory(human, random_posture, np.random.default_rng(2))
    path = tmp_path / "motion.csv"
    path.write_text(write_joint_csv(traj, units="deg"))
    back, _ = read_joint_csv(path)
    assert np.allclose(back.angles_rad, traj.angles_rad, rtol=1e-15, atol=1e-15)
    assert np.array_equal(back.t_s, traj.t_s)


def test_configurations_layout(human, random_posture):
    traj = _random_trajectory(human, random_posture, np.random.default_rng(3), n=5)
    q = traj.configurations(human)
    assert q.shape == (5, human.model.nq)
    for i in range(5):
        human.check_q(q[i])
        assert (
            human.joint_angles(q[i])["r_knee_flexion"]
            == traj.angles_rad[i, DOFS.index("r_knee_flexion")]
        )
    assert traj.n_frames == 5
    assert traj.duration_s == pytest.approx(traj.t_s[-1] - traj.t_s[0])
    assert traj.sample_rate_hz == pytest.approx(4 / traj.duration_s)


def test_plain_columns_need_units_and_units_option_converts():
    text = _csv(["t_s", "r_elbow_flexion"], [[0.0, 30.0], [0.1, 45.0]])
    with pytest.raises(MotionFileError, match="has no unit.*units='deg'"):
        read_joint_csv(text)
    traj, warnings = read_joint_csv(text, units="deg")
    j = DOFS.index("r_elbow_flexion")
    assert np.allclose(traj.angles_rad[:, j], np.radians([30.0, 45.0]))
    assert any("keep their neutral angle" in w for w in warnings)
    other = DOFS.index("l_knee_flexion")
    assert traj.angles_rad[0, other] == dof_specs()[other].neutral_rad


def test_suffix_that_contradicts_the_option_is_refused():
    text = _csv(["t_s", "r_elbow_flexion_deg"], [[0.0, 30.0]])
    with pytest.raises(MotionFileError, match="says deg but units='rad'"):
        read_joint_csv(text, units="rad")


def test_unknown_and_duplicate_columns_are_named():
    with pytest.raises(MotionFileError, match=r"line 1, column 2: unknown column 'r_wrist_deg'"):
        read_joint_csv(_csv(["t_s", "r_wrist_deg"], [[0.0, 1.0]]))
    with pytest.raises(MotionFileError, match="appears twice"):
        read_joint_csv(_csv(["t_s", "t_s"], [[0.0, 1.0]]))
    with pytest.raises(MotionFileError, match="two columns"):
        read_joint_csv(_csv(["t_s", "r_knee_flexion_deg", "r_knee_flexion_rad"], [[0, 1, 1]]))
    with pytest.raises(MotionFileError, match="no time column"):
        read_joint_csv(_csv(["r_knee_flexion_deg"], [[1.0]]))
    with pytest.raises(MotionFileError, match="missing pelvis_z_m"):
        read_joint_csv(_csv(["t_s", "pelvis_x_m", "pelvis_y_m"], [[0, 1, 1]]))


def test_time_must_increase_with_the_row_named():
    text = _csv(["t_s", "r_knee_flexion_deg"], [[0.0, 10], [0.1, 10], [0.1, 10]])
    with pytest.raises(
        MotionFileError, match=r"line 4, column t_s: time must be strictly increasing"
    ):
        read_joint_csv(text)


@pytest.mark.parametrize("cell", ["nan", "inf", "-inf", "NaN"])
def test_non_finite_cells_are_refused_with_row_and_column(cell):
    text = _csv(["t_s", "r_knee_flexion_deg"], [[0.0, 10], [0.1, cell]])
    with pytest.raises(MotionFileError, match=r"line 3, column r_knee_flexion_deg: .* not finite"):
        read_joint_csv(text)


def test_bad_cells_and_row_lengths():
    with pytest.raises(
        MotionFileError, match=r"line 2, column r_knee_flexion_deg: 'abc' is not a number"
    ):
        read_joint_csv(_csv(["t_s", "r_knee_flexion_deg"], [[0.0, "abc"]]))
    with pytest.raises(MotionFileError, match=r"line 2: 3 cells but the header has 2"):
        read_joint_csv(_csv(["t_s", "r_knee_flexion_deg"], [[0.0, 1, 2]]))
    with pytest.raises(MotionFileError, match="no data rows"):
        read_joint_csv("t_s,r_knee_flexion_deg\n")
    with pytest.raises(MotionFileError, match="pelvis quaternion is zero"):
        read_joint_csv(
            _csv(["t_s", "pelvis_qw", "pelvis_qx", "pelvis_qy", "pelvis_qz"], [[0, 0, 0, 0, 0]])
        )


def test_comments_and_blank_lines_are_ignored():
    text = "# recorded by hand\n\nt_s,r_knee_flexion_deg\n0,10\n\n# pause\n0.5,20\n"
    traj, _ = read_joint_csv(text)
    assert traj.n_frames == 2


def test_out_of_limit_angles_are_clamped_with_a_warning_or_refused(human):
    j = DOFS.index("r_knee_flexion")
    upper = math.degrees(dof_specs()[j].upper_rad)
    text = _csv(["t_s", "r_knee_flexion_deg"], [[0.0, 10.0], [0.1, upper + 5.0], [0.2, -3.0]])
    traj, warnings = read_joint_csv(text)
    assert np.array_equal(read_joint_csv(text, human=human)[0].angles_rad, traj.angles_rad)
    assert traj.angles_rad[1, j] == dof_specs()[j].upper_rad
    assert traj.angles_rad[2, j] == dof_specs()[j].lower_rad
    message = next(w for w in warnings if "r_knee_flexion outside" in w)
    assert "2 frames" in message and "first at line 3" in message and "clamped" in message
    with pytest.raises(
        JointLimitError, match=r"line 3, column r_knee_flexion_deg: .*outside its limits"
    ):
        read_joint_csv(text, limits="refuse")


def test_size_and_row_limits(tmp_path):
    text = _csv(["t_s", "r_knee_flexion_deg"], [[i * 0.1, 10] for i in range(5)])
    with pytest.raises(MotionFileError, match="5 data rows; the limit is 4"):
        read_joint_csv(text, max_rows=4)
    path = tmp_path / "big.csv"
    path.write_text(text)
    with pytest.raises(MotionFileError, match="the limit is 10 bytes"):
        read_joint_csv(path, max_bytes=10)
    with pytest.raises(MotionFileError, match="cannot read the file"):
        read_joint_csv(tmp_path / "missing.csv")


def test_trajectory_validation():
    with pytest.raises(InvalidTrajectoryError, match="strictly increasing"):
        JointTrajectory(np.array([0.0, 0.0]), np.zeros((2, 28)))
    with pytest.raises(InvalidTrajectoryError, match=r"shape \(N, 28\)"):
        JointTrajectory(np.array([0.0]), np.zeros((1, 27)))
    with pytest.raises(InvalidTrajectoryError, match="non-finite value in frame 1"):
        JointTrajectory(np.array([0.0, 1.0]), np.array([np.zeros(28), np.full(28, np.nan)]))
    with pytest.raises(InvalidTrajectoryError, match="zero quaternion in frame 0"):
        JointTrajectory(np.array([0.0]), np.zeros((1, 28)), None, np.zeros((1, 4)))
    traj = JointTrajectory(np.array([0.0]), np.zeros((1, 28)))
    with pytest.raises(ValueError):
        traj.angles_rad[0, 0] = 1.0


def test_export_options_and_configuration_shape_are_checked(human, random_posture):
    traj = _random_trajectory(human, random_posture, np.random.default_rng(4), n=3)
    with pytest.raises(MotionFileError, match="units must be 'deg' or 'rad'"):
        write_joint_csv(traj, units="grad")
    with pytest.raises(MotionFileError, match="limits must be 'clamp' or 'refuse'"):
        read_joint_csv(write_joint_csv(traj), limits="ignore")
    with pytest.raises(InvalidTrajectoryError, match=r"shape \(N, 35\)"):
        JointTrajectory.from_configurations(traj.t_s, np.zeros((3, 34)))
    header = write_joint_csv(traj, with_pelvis=False).splitlines()[0].split(",")
    assert header == ["t_s"] + [f"{d}_rad" for d in DOFS]
