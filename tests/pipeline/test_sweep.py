import math
import threading
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from app.floor_plate import FLOOR_BUILTINS
from app.pipeline import AssessOptions, assess
from app.pipeline.sweep import (
    MAX_SWEEP_VALUES,
    SWEEP_VARIABLES,
    VARIABLE_LIMITS,
    SweepPoint,
    SweepScenarioError,
    SweepValueError,
    UnknownSweepVariableError,
    best_index,
    current_value,
    feet_midpoint_xy,
    scenario_at,
    sweep,
    sweep_metrics,
    sweep_range,
)
from app.pipeline.worker_profile import resolve_worker
from app.scenario import load_scenario
from app.scenario.schema import PostureSpec, TargetSpec
from human_model import Anthropometry
from human_model.transforms import xyzw_to_wxyz

SCENARIOS = Path(__file__).resolve().parents[2] / "assets" / "scenarios"
LIVE = AssessOptions(population=False)


@pytest.fixture(scope="module")
def drilling():
    return load_scenario(SCENARIOS / "drilling.json").scenario


@pytest.fixture(scope="module")
def fixed_posture(drilling):
    """The drilling study with its own IK posture stored (a posture that cannot change)."""
    a = assess(drilling, LIVE)
    posture = PostureSpec(
        angles_deg=a.posture.angles_deg,
        pelvis_position_m=tuple(float(c) for c in a.q[:3]),
        pelvis_orientation_wxyz=tuple(float(c) for c in xyzw_to_wxyz(a.q[3:7])),
    )
    return drilling.model_copy(update={"posture": posture})


def _non_increasing(x):
    return all(b <= a for a, b in zip(x[:-1], x[1:]))


def _non_decreasing(x):
    return all(b >= a for a, b in zip(x[:-1], x[1:]))


def test_heavier_tools_never_lengthen_endurance_while_the_arm_carries_them(drilling):
    # 3 to 10 kg: the tool arm's shoulder is the critical DOF throughout, so its torque, the
    # tool weight's moment added to the arm's own, can only grow with the mass
    result = sweep(drilling, "tool_mass_kg", np.linspace(3.0, 10.0, 15))
    assert all(p.reached and p.critical_dof == "r_shoulder_flexion" for p in result.points)
    assert _non_increasing([p.endurance_s for p in result.points])
    assert _non_decreasing([p.peak_relative_load for p in result.points])
    assert result.points[-1].peak_relative_load > result.points[0].peak_relative_load + 0.2
    assert math.isfinite(result.points[-1].endurance_s)


def test_in_a_stored_posture_more_mass_and_more_thrust_never_help(fixed_posture):
    # with the posture fixed the arm torques are affine in the tool mass and the thrust, and
    # both push the right shoulder the same way (forward flexion demand)
    mass = sweep(fixed_posture, "tool_mass_kg", np.linspace(3.0, 10.0, 8))
    thrust = sweep(fixed_posture, "thrust_N", np.linspace(20.0, 100.0, 9))
    for result in (mass, thrust):
        assert _non_increasing([p.endurance_s for p in result.points])
        assert _non_decreasing([p.peak_relative_load for p in result.points])
        assert result.points[-1].peak_relative_load > result.points[0].peak_relative_load
    # the stored posture is kept by the load variables (as the Task edits keep it)
    assert scenario_at(fixed_posture, "thrust_N", 80.0).posture == fixed_posture.posture
    assert scenario_at(fixed_posture, "work_height_m", 1.2).posture is None


@pytest.mark.parametrize(
    ("variable", "values"),
    [
        ("work_height_m", (1.0, 1.45)),
        ("work_distance_m", (0.3, 0.55)),
        ("tool_mass_kg", (0.0, 7.5)),
        ("thrust_N", (10.0, 120.0)),
        ("stature_percentile", (5.0, 95.0)),
    ],
)
def test_a_sweep_point_is_the_assessment_of_its_scenario(drilling, variable, values):
    result = sweep(drilling, variable, values)
    assert result.variable == variable and not result.cancelled
    for value, point in zip(values, result.points, strict=True):
        expected = SweepPoint(
            value, *sweep_metrics(assess(scenario_at(drilling, variable, value), LIVE))
        )
        assert point == expected
    assert [p.value for p in result.points] == list(values)


@pytest.mark.parametrize("variable", SWEEP_VARIABLES)
def test_setting_a_value_then_reading_it_back_round_trips(drilling, variable):
    lo, hi = sweep_range(drilling, variable)
    for value in (lo, 0.5 * (lo + hi), hi):
        assert current_value(scenario_at(drilling, variable, value), variable) == pytest.approx(
            value, abs=1e-9
        )


def test_work_height_moves_both_hands_and_the_workstation_together(drilling):
    targets = {
        **drilling.task.targets,
        "left_hand": TargetSpec(position_m=(0.30, 0.15, 1.10)),
        "right_foot": TargetSpec(position_m=(0.0, -0.12, 0.0)),
    }
    two_handed = drilling.model_copy(
        update={"task": drilling.task.model_copy(update={"targets": targets})}
    )
    moved = scenario_at(two_handed, "work_height_m", 1.05)
    dz = 1.05 - 1.25
    new = moved.task.targets
    assert new["right_hand"].position_m == pytest.approx((0.38, -0.2, 1.05))
    assert new["left_hand"].position_m == pytest.approx((0.30, 0.15, 1.10 + dz))
    assert new["right_foot"].position_m == (0.0, -0.12, 0.0)
    for before, after in zip(two_handed.workstation.objects, moved.workstation.objects):
        on_floor = before.builtin in FLOOR_BUILTINS  # the platform and its markings stay
        expected = (0.0, 0.0, 0.0 if on_floor else dz)
        assert np.allclose(np.subtract(after.position_m, before.position_m), expected)
    assert any(o.builtin in FLOOR_BUILTINS for o in two_handed.workstation.objects)


def test_work_distance_moves_along_the_line_from_the_feet_to_the_work_point(drilling):
    feet = feet_midpoint_xy(drilling)
    before = np.array(drilling.task.targets["right_hand"].position_m)
    moved = scenario_at(drilling, "work_distance_m", 0.6)
    after = np.array(moved.task.targets["right_hand"].position_m)
    assert np.linalg.norm(after[:2] - feet) == pytest.approx(0.6)
    assert after[2] == before[2]
    u0 = (before[:2] - feet) / np.linalg.norm(before[:2] - feet)
    u1 = (after[:2] - feet) / np.linalg.norm(after[:2] - feet)
    assert np.allclose(u0, u1)
    delta = after - before
    for b, a in zip(drilling.workstation.objects, moved.workstation.objects):
        expected = np.zeros(3) if b.builtin in FLOOR_BUILTINS else delta
        assert np.allclose(np.subtract(a.position_m, b.position_m), expected)


def test_stature_percentile_keeps_the_mass(drilling):
    worker = drilling.worker.model_copy(update={"mass_percentile": None, "mass_kg": 70.0})
    fixed_mass = drilling.model_copy(update={"worker": worker})
    for base in (drilling, fixed_mass):
        mass = resolve_worker(base.worker).anthropometry.mass_kg
        tall = resolve_worker(scenario_at(base, "stature_percentile", 95.0).worker).anthropometry
        assert tall.mass_kg == mass
        assert tall.stature_m == Anthropometry.from_percentiles("male", 95.0, 50.0).stature_m


def test_tool_and_thrust_are_added_when_missing(drilling):
    bare_task = drilling.task.model_copy(update={"tool": None, "hand_loads": []})
    bare = drilling.model_copy(update={"task": bare_task})
    with_tool = scenario_at(bare, "tool_mass_kg", 2.0)
    assert with_tool.task.tool.mass_kg == 2.0 and with_tool.task.tool.hand == "right_hand"
    pushed = scenario_at(bare, "thrust_N", 30.0)
    assert [(h.effector, h.force_N) for h in pushed.task.hand_loads] == [
        ("right_hand", (30.0, 0.0, 0.0))
    ]
    # an existing thrust keeps its direction
    tilted_load = drilling.task.hand_loads[0].model_copy(update={"force_N": (30.0, 0.0, -40.0)})
    tilted = drilling.model_copy(
        update={"task": drilling.task.model_copy(update={"hand_loads": [tilted_load]})}
    )
    assert scenario_at(tilted, "thrust_N", 100.0).task.hand_loads[0].force_N == pytest.approx(
        (60.0, 0.0, -80.0)
    )


@pytest.mark.parametrize("variable", SWEEP_VARIABLES)
def test_default_ranges_contain_the_current_value_and_stay_in_the_limits(drilling, variable):
    lo, hi = sweep_range(drilling, variable)
    limit_lo, limit_hi = VARIABLE_LIMITS[variable]
    assert limit_lo <= lo < hi <= limit_hi
    assert lo <= current_value(drilling, variable) <= hi


def test_default_ranges_follow_the_scenario(drilling):
    heavy_tool = drilling.task.tool.model_copy(update={"mass_kg": 40.0})
    heavy = drilling.model_copy(
        update={"task": drilling.task.model_copy(update={"tool": heavy_tool})}
    )
    assert sweep_range(heavy, "tool_mass_kg") == (0.0, 50.0)  # 2 x 40 kg, clipped
    small = drilling.model_copy(
        update={"worker": drilling.worker.model_copy(update={"sex": "female"})}
    )
    stature = resolve_worker(small.worker).anthropometry.stature_m
    assert sweep_range(small, "work_height_m") == (
        round(0.4 * stature, 3),
        round(1.05 * stature, 3),
    )


def _point(endurance, peak, reached=True):
    return SweepPoint(1.0, endurance, peak, 90.0, None, "r_shoulder_flexion", reached)


def test_best_is_the_longest_endurance_ties_to_the_lowest_load_unreached_excluded():
    points = [
        _point(120.0, 0.5),
        _point(math.inf, 0.31),
        _point(math.inf, 0.12, reached=False),  # unreached never wins
        _point(math.inf, 0.30),
        _point(math.inf, 0.30),  # an exact tie goes to the first
        _point(300.0, 0.1),
    ]
    assert best_index(points) == 3
    assert best_index([_point(10.0, 0.9), _point(20.0, 0.95)]) == 1
    assert best_index([_point(math.inf, 0.1, reached=False)]) is None
    assert best_index([]) is None


def test_an_out_of_reach_height_is_flagged_and_never_best(drilling):
    result = sweep(drilling, "work_height_m", (1.3, 2.5))
    low, high = result.points
    assert low.reached and not high.reached
    assert result.best_index == 0


def test_rula_is_read_from_the_assessment_scores_when_there_are_some(drilling):
    a = assess(drilling, LIVE)
    assert sweep_metrics(a).rula_score is None or hasattr(a, "scores")
    scored = SimpleNamespace(
        joints=a.joints,
        dofs=a.dofs,
        posture=a.posture,
        scores=SimpleNamespace(rula=SimpleNamespace(grand_score=6)),
    )
    plain = SimpleNamespace(joints=a.joints, dofs=a.dofs, posture=a.posture)
    assert sweep_metrics(scored).rula_score == 6
    assert sweep_metrics(plain).rula_score is None
    assert sweep_metrics(scored)[:3] == sweep_metrics(plain)[:3]
    m = sweep_metrics(plain)
    assert m.endurance_s == a.joints[0].ma.endurance_s
    assert m.critical_dof == a.joints[0].dof
    assert m.peak_relative_load == max(r.relative_load for r in a.dofs)
    assert m.percent_capable == min(r.percent_capable for r in a.dofs)


def test_progress_is_reported_after_each_point_and_cancel_stops_within_one(drilling):
    calls = []
    cancel = threading.Event()

    def progress(done, total):
        calls.append((done, total))
        if done == 2:
            cancel.set()

    result = sweep(
        drilling, "tool_mass_kg", np.linspace(0, 10, 6), progress=progress, cancel=cancel
    )
    assert calls == [(1, 6), (2, 6)]
    assert result.cancelled and len(result.points) == 2
    assert result.best_index in (0, 1)
    seen = []
    full = sweep(drilling, "tool_mass_kg", (1.0, 2.0, 3.0), on_point=lambda i, p: seen.append(i))
    assert seen == [0, 1, 2] and not full.cancelled
    stopped = threading.Event()
    stopped.set()
    none = sweep(drilling, "tool_mass_kg", (1.0, 2.0), cancel=stopped)
    assert none.cancelled and none.points == () and none.best_index is None


def test_bad_sweeps_raise_specific_errors(drilling):
    with pytest.raises(UnknownSweepVariableError, match="'tool_mass' is not one of"):
        sweep(drilling, "tool_mass", (1.0,))  # type: ignore[arg-type]
    with pytest.raises(SweepValueError, match="at least one value"):
        sweep(drilling, "tool_mass_kg", [])
    with pytest.raises(SweepValueError, match="value 1 is nan"):
        sweep(drilling, "thrust_N", [1.0, math.nan])
    with pytest.raises(SweepValueError, match="outside the allowed 0 to 50"):
        sweep(drilling, "tool_mass_kg", [5.0, 60.0])
    with pytest.raises(SweepValueError, match="outside the allowed 0.1 to 99.9"):
        scenario_at(drilling, "stature_percentile", 0.0)
    with pytest.raises(SweepValueError, match="must be numbers"):
        sweep(drilling, "thrust_N", ["a lot"])
    with pytest.raises(SweepValueError, match=f"at most {MAX_SWEEP_VALUES}"):
        sweep(drilling, "thrust_N", np.zeros(MAX_SWEEP_VALUES + 1))
    no_hands = drilling.model_copy(
        update={"task": drilling.task.model_copy(update={"targets": {}})}
    )
    for variable in ("work_height_m", "work_distance_m"):
        with pytest.raises(SweepScenarioError, match="give right_hand or left_hand a target"):
            sweep(no_hands, variable, (1.0,))
        with pytest.raises(SweepScenarioError):
            sweep_range(no_hands, variable)
