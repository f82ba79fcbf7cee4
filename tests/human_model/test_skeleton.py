import csv
import math

import numpy as np
import pinocchio as pin
import pytest

from human_model import linexpr
from human_model._mdh_derivation import render_table
from human_model._tables import DATA_DIR
from human_model.skeleton import dof_specs

EXPECTED_COUNTS = {
    "shoulder": 6,  # 3 per side
    "elbow": 4,  # 2 per side
    "hip": 6,  # 3 per side
    "knee": 2,
    "ankle": 2,
    "waist": 2,
    "spine": 4,
    "neck": 2,
}


def test_exactly_the_papers_28_revolute_dof(human):
    assert len(human.dof_names) == 28
    assert human.model.nq == 35 and human.model.nv == 34
    for key, count in EXPECTED_COUNTS.items():
        assert sum(key in n for n in human.dof_names) == count, key
    assert all(
        isinstance(human.model.joints[human.joint_id(n)].shortname(), str) for n in human.dof_names
    )
    assert {human.model.joints[human.joint_id(n)].shortname() for n in human.dof_names} == {
        "JointModelRZ"
    }
    for name in (
        "r_shoulder_flexion",
        "r_elbow_pronation",
        "spine_lateral_bend_2",
        "l_knee_flexion",
    ):
        assert name in human.dof_names


def test_effectors(human):
    assert {"right_hand", "left_hand", "right_foot", "left_foot", "head"} <= set(
        human.effector_names
    )


def test_committed_mdh_table_is_the_derivation_of_the_anatomy():
    assert (DATA_DIR / "skeleton_mdh.csv").read_text() == render_table()


def test_built_model_matches_the_anatomy_table(human):
    """The model built from the MDH table puts every joint centre and axis where the anatomy says."""
    lengths = human.dimensions.lengths_m
    q = np.zeros(human.model.nq)
    q[6] = 1.0
    data = human.create_data()
    pin.forwardKinematics(human.model, data, q)
    for spec in dof_specs():
        placement = data.oMi[human.joint_id(spec.name)]
        origin = np.array([linexpr.evaluate(e, lengths) for e in spec.origin])
        np.testing.assert_allclose(placement.translation, origin, atol=1e-12, err_msg=spec.name)
        np.testing.assert_allclose(
            placement.rotation[:, 2], spec.axis, atol=1e-12, err_msg=spec.name
        )


def test_joint_limits_come_from_the_sourced_table(human):
    with (DATA_DIR / "joint_limits.csv").open() as fh:
        rows = {r["dof"]: r for r in csv.DictReader(fh)}
    assert set(rows) == set(human.dof_names)
    for name in human.dof_names:
        row = rows[name]
        assert row["source"].strip() and row["confidence"] in {"P", "S", "C", "D", "U"}
        i = human.dof_q_index(name)
        assert human.model.lowerPositionLimit[i] == pytest.approx(
            math.radians(float(row["lower_deg"]))
        )
        assert human.model.upperPositionLimit[i] == pytest.approx(
            math.radians(float(row["upper_deg"]))
        )


def test_every_data_table_names_its_source():
    for path in sorted(DATA_DIR.glob("*.csv")):
        with path.open() as fh:
            rows = list(csv.DictReader(fh))
        assert rows, path
        assert "source" in rows[0], path
        assert all(r["source"].strip() for r in rows), path


def test_neutral_posture_stands_on_the_floor_inside_the_limits(human):
    q = human.q_neutral()
    assert human.within_limits(q)
    for foot in ("right_foot", "left_foot"):
        placement = human.effector_placement(q, foot)
        assert placement.translation[2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(placement.rotation, np.eye(3), atol=1e-9)  # flat
    for i, name in enumerate(human.dof_names):  # strictly inside: elbows and knees slightly bent
        assert human.lower_limits_rad[i] < q[7 + i] < human.upper_limits_rad[i], name


def _move(human, q, effector, dof, angle=0.3):
    before = human.effector_placement(q, effector).translation
    after = human.effector_placement(
        human.with_angles(q, {dof: q[human.dof_q_index(dof)] + angle}), effector
    )
    return after.translation - before


@pytest.mark.parametrize(
    ("dof", "effector", "axis", "sign"),
    [
        ("r_shoulder_flexion", "right_hand", 0, +1),  # raises forward
        ("l_shoulder_flexion", "left_hand", 0, +1),
        ("r_shoulder_abduction", "right_hand", 1, -1),  # right arm away from the body: -y
        ("l_shoulder_abduction", "left_hand", 1, +1),
        ("r_elbow_flexion", "right_hand", 0, +1),  # forearm up and forward
        ("waist_flexion", "head", 0, +1),  # trunk bends forward
        ("spine_flexion_2", "head", 0, +1),
        ("neck_flexion", "head", 0, +1),
        ("waist_lateral_bend", "head", 1, -1),  # bends to the right
        ("spine_lateral_bend_2", "head", 1, -1),
        ("spine_rotation_2", "right_hand", 0, +1),  # turning left brings the right hand forward
        ("r_hip_flexion", "right_foot", 0, +1),  # thigh forward (pelvis fixed)
        ("r_hip_abduction", "right_foot", 1, -1),
        ("l_hip_abduction", "left_foot", 1, +1),
        ("r_knee_flexion", "right_foot", 0, -1),  # shank back
    ],
)
def test_sign_conventions(human, dof, effector, axis, sign):
    delta = _move(human, human.q_neutral(), effector, dof)
    assert sign * delta[axis] > 0.01, (dof, delta)


@pytest.mark.parametrize(
    ("dof", "sign"), [("r_shoulder_rotation", +1), ("l_shoulder_rotation", -1)]
)
def test_internal_rotation_swings_a_bent_forearm_toward_the_body(human, dof, sign):
    side = dof[0]
    q = human.with_angles(human.q_neutral(), {f"{side}_elbow_flexion": math.pi / 2})
    delta = _move(human, q, "right_hand" if side == "r" else "left_hand", dof)
    assert sign * delta[1] > 0.01


@pytest.mark.parametrize(
    ("dof", "sign"), [("r_ankle_dorsiflexion", 1), ("l_ankle_dorsiflexion", 1)]
)
def test_dorsiflexion_raises_the_toes(human, dof, sign):
    foot = "right_foot" if dof.startswith("r") else "left_foot"
    q = human.q_neutral()
    r0 = human.effector_placement(q, foot).rotation[:, 0]
    r1 = human.effector_placement(
        human.with_angles(q, {dof: q[human.dof_q_index(dof)] + 0.3}), foot
    ).rotation[:, 0]
    assert sign * (r1[2] - r0[2]) > 0.1  # the toe direction tilts up
