import numpy as np
import pinocchio as pin
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from human_model import Anthropometry, HumanModel
from human_model.meshes import mesh_bounds_ok, segment_meshes
from human_model.transforms import rotation_to_wxyz, wxyz_to_rotation, wxyz_to_xyzw, xyzw_to_wxyz


def _assembled(human: HumanModel) -> trimesh.Trimesh:
    data = human.create_data()
    pin.framesForwardKinematics(human.model, data, human.q_neutral())
    parts = []
    for name, mesh in segment_meshes(human).items():
        m = mesh.copy()
        m.apply_transform(data.oMf[human.frame_id(name)].homogeneous)
        parts.append(m)
    return trimesh.util.concatenate(parts)


def test_one_display_mesh_per_segment(human):
    meshes = segment_meshes(human)
    assert set(meshes) == {s.name for s in human.segments}
    assert all(mesh_bounds_ok(m) for m in meshes.values())


@pytest.mark.parametrize("stature", [1.5, 1.75, 2.0])
def test_the_standing_body_spans_floor_to_stature(stature):
    human = HumanModel.from_anthropometry(
        Anthropometry(sex="female", stature_m=stature, mass_kg=65.0)
    )
    lo, hi = _assembled(human).bounds
    assert lo[2] == pytest.approx(0.0, abs=0.01)
    assert hi[2] == pytest.approx(stature, abs=0.02)  # the knees are slightly bent


def test_heavier_workers_look_wider():
    slim = HumanModel.from_anthropometry(Anthropometry(sex="male", stature_m=1.75, mass_kg=60.0))
    broad = HumanModel.from_anthropometry(Anthropometry(sex="male", stature_m=1.75, mass_kg=110.0))
    assert np.ptp(_assembled(broad).vertices[:, 0]) > np.ptp(_assembled(slim).vertices[:, 0])


unit = st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4).filter(
    lambda v: np.linalg.norm(v) > 1e-3
)


@settings(max_examples=200, deadline=None)
@given(unit)
def test_quaternion_order_round_trips(v):
    q = np.array(v) / np.linalg.norm(v)
    np.testing.assert_allclose(wxyz_to_xyzw(xyzw_to_wxyz(q)), q)
    rot = wxyz_to_rotation(q)
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(wxyz_to_rotation(rotation_to_wxyz(rot)), rot, atol=1e-9)
    # viser's (w, x, y, z) against Pinocchio's configuration (x, y, z, w)
    np.testing.assert_allclose(pin.Quaternion(wxyz_to_xyzw(q)).toRotationMatrix(), rot, atol=1e-12)
