"""The EADS workstation's built-in meshes: hole numbers, the drilled hole, the drill, the platform."""

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from app.drill_mesh import (
    DRILL_BIT_AXIS_OFFSET_M,
    DRILL_GRIP_DIAMETER_M,
    DRILL_GRIP_LENGTH_M,
    DRILL_TIP_FROM_GRIP_M,
    drill_parts,
    drill_tip_local_m,
    drill_tip_world_m,
)
from app.floor_plate import PLATFORM_TOP_Z_M, foot_marking_parts, platform_mesh
from app.junction_holes import (
    DRILLED_HOLE_MAX_DISTANCE_M,
    FUSELAGE_RADIUS_M,
    HOLE_SPACING_DEG,
    SKIN_THICKNESS_M,
    drilled_hole,
    hole_angles_deg,
    hole_numbers,
    hole_positions_local,
    to_world,
)
from app.pipeline import AssessOptions, assess
from app.pipeline.worker_profile import human_for, resolve_worker
from app.scenario import load_scenario
from app.workstation import BUILTIN_MESHES, builtin_mesh
from human_model.grip import GRIP_DIAMETER_M, grip_axis_local
from human_model.model import BASE_NQ
from human_model.transforms import wxyz_to_rotation

ROOT = Path(__file__).resolve().parents[2]


def test_holes_are_numbered_one_to_n_from_the_lowest_upward():
    numbers = hole_numbers()
    z = hole_positions_local()[:, 2]
    assert sorted(numbers) == list(range(1, len(z) + 1))
    by_number = [z[numbers.index(n)] for n in range(1, len(z) + 1)]
    assert all(b > a for a, b in zip(by_number, by_number[1:], strict=False))


def test_to_world_is_rotate_scale_translate():
    wxyz = np.array([math.cos(0.3), 0.0, 0.0, math.sin(0.3)])  # 0.6 rad about z
    r = wxyz_to_rotation(wxyz)
    p = np.array([[1.0, 2.0, 3.0]])
    out = to_world(p, r, (0.5, -1.0, 2.0), scale=2.0)
    c, s = math.cos(0.6), math.sin(0.6)
    expected = [2 * (c * 1 - s * 2) + 0.5, 2 * (s * 1 + c * 2) - 1.0, 6.0 + 2.0]
    assert out[0] == pytest.approx(expected)


def test_the_drilled_hole_is_the_nearest_to_the_tip_within_reach():
    holes = to_world(hole_positions_local(), np.eye(3), (2.66, -0.2, 1.25))
    for k in (0, 7, len(holes) - 1):
        nudge = np.array([-0.02, 0.01, 0.005])
        assert drilled_hole(holes, holes[k] + nudge) == k
    # half-way between two holes (slightly nearer the upper one) picks the upper
    mid = 0.49 * holes[3] + 0.51 * holes[4]
    assert drilled_hole(holes, mid) == 4
    # a tip far from the skin drills nothing
    far = holes[10] + np.array([-(DRILLED_HOLE_MAX_DISTANCE_M + 0.01), 0.0, 0.0])
    assert drilled_hole(holes, far) is None
    assert drilled_hole(np.zeros((0, 3)), holes[0]) is None


def test_hole_discs_stand_out_of_both_faces_of_the_skin():
    discs = builtin_mesh("fuselage_junction_holes")
    angles = np.radians(hole_angles_deg())
    assert len(angles) * HOLE_SPACING_DEG >= 120
    radii = np.linalg.norm(np.asarray(discs.vertices)[:, [0, 2]], axis=1)
    assert radii.min() < FUSELAGE_RADIUS_M - 0.001
    assert radii.max() > FUSELAGE_RADIUS_M + SKIN_THICKNESS_M + 0.001
    parts = discs.split(only_watertight=False)
    assert len(parts) == len(angles)
    assert all(p.is_watertight for p in parts)


def test_the_drill_parts_are_closed_and_the_grip_is_the_fists_cylinder():
    parts = drill_parts()
    assert set(parts) == {"grip", "battery", "motor", "chuck", "bit"}
    assert all(p.is_watertight and p.volume > 0 for p in parts.values())
    grip = np.asarray(parts["grip"].vertices)
    # the handle is the one the body surface's fist closes around: same axis, same diameter
    np.testing.assert_array_equal(grip_axis_local("right_hand"), [1.0, 0.0, 0.0])
    assert DRILL_GRIP_DIAMETER_M == GRIP_DIAMETER_M
    radial = np.linalg.norm(grip[:, 1:], axis=1)  # distance from the x axis
    assert radial.max() == pytest.approx(0.5 * DRILL_GRIP_DIAMETER_M, rel=1e-9)
    assert grip[:, 0].min() == pytest.approx(-0.5 * DRILL_GRIP_LENGTH_M)
    assert grip[:, 0].max() == pytest.approx(0.5 * DRILL_GRIP_LENGTH_M)
    assert parts["grip"].center_mass == pytest.approx([0.0, 0.0, 0.0], abs=1e-9)
    # the motor sits above the index finger (+x), clear of the grip and the forearm (x ~ 0)
    motor = np.asarray(parts["motor"].vertices)
    assert motor[:, 0].min() > 0.5 * DRILL_GRIP_DIAMETER_M
    # the bit's tip is its most distal point, at DRILL_TIP_FROM_GRIP_M along -z
    bit = np.asarray(parts["bit"].vertices)
    every = np.concatenate([np.asarray(p.vertices) for p in parts.values()])
    assert every[:, 2].min() == pytest.approx(-DRILL_TIP_FROM_GRIP_M)
    tip = bit[bit[:, 2] == bit[:, 2].min()].mean(axis=0)
    assert tip == pytest.approx(drill_tip_local_m(), abs=1e-9)
    assert drill_tip_local_m() == pytest.approx([DRILL_BIT_AXIS_OFFSET_M, 0.0, -0.30])


def test_the_drill_tip_follows_the_hand_placement():
    angle = 0.7
    r = np.array(
        [[math.cos(angle), 0, math.sin(angle)], [0, 1, 0], [-math.sin(angle), 0, math.cos(angle)]]
    )
    t = np.array([0.3, -0.2, 1.2])
    tip = drill_tip_world_m(r, t)
    assert np.linalg.norm(tip - t) == pytest.approx(np.linalg.norm(drill_tip_local_m()))
    assert tip == pytest.approx(r @ drill_tip_local_m() + t)


def test_the_platform_stays_under_the_floor_and_the_markings_on_it():
    plate = platform_mesh()
    assert plate.is_watertight
    assert plate.bounds[1][2] == pytest.approx(PLATFORM_TOP_Z_M) and PLATFORM_TOP_Z_M < 0
    marks = foot_marking_parts()
    assert all(m.is_watertight for m in marks)
    low = min(m.bounds[0][2] for m in marks)
    assert low == pytest.approx(0.0, abs=1e-12)
    for name in ("platform", "foot_markings", "drill"):
        assert isinstance(BUILTIN_MESHES[name](), trimesh.Trimesh)


def test_the_hand_frame_holds_a_pistol_grip_in_the_drilling_posture():
    """The assumption the drill is built on (app/drill_mesh.py): the hand frame is world-aligned
    in the zero posture (knuckle row along x), and in the default drilling posture its x axis
    (the grip) is near world up and its -z axis (the bit) near world forward."""
    scenario = load_scenario(ROOT / "assets" / "scenarios" / "drilling.json").scenario
    human = human_for(resolve_worker(scenario.worker).anthropometry)
    zero = human.q_neutral()
    zero[BASE_NQ:] = 0.0
    assert np.asarray(human.effector_placement(zero, "right_hand").rotation) == pytest.approx(
        np.eye(3), abs=1e-9
    )
    q = assess(scenario, AssessOptions(population=False)).q
    r = np.asarray(human.effector_placement(q, "right_hand").rotation)
    assert math.degrees(math.acos(r[:, 0] @ [0, 0, 1])) < 25
    assert math.degrees(math.acos(-r[:, 2] @ [1, 0, 0])) < 25
