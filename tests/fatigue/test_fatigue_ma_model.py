import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from fatigue import MaFatigueModel, Schedule, fatigue_index, max_endurance_time_min
from fatigue.schedule import RestSegment, WorkSegment


def _reference_capacity(schedule, k, R, t_eval):
    """Tight numerical integration of the ODEs (times in minutes inside)."""
    c = [1.0]
    t0 = 0.0
    out = {}
    for seg in schedule.segments:
        dur = seg.duration_s / 60.0
        if isinstance(seg, WorkSegment):
            f = seg.relative_load

            def rhs(t, y, f=f):
                return [-k * f * y[0]]
        else:

            def rhs(t, y):
                return [R * (1.0 - y[0])]

        sol = solve_ivp(
            rhs, (t0, t0 + dur), c, method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True
        )
        for ts in t_eval:
            if t0 * 60.0 - 1e-9 <= ts <= (t0 + dur) * 60.0 + 1e-9:
                out[ts] = float(sol.sol(min(max(ts / 60.0, t0), t0 + dur))[0])
        c = [float(sol.y[0, -1])]
        t0 += dur
    return np.array([out[ts] for ts in t_eval])


@st.composite
def random_schedules(draw):
    n = draw(st.integers(1, 8))
    segs = []
    for i in range(n):
        dur = draw(st.floats(1.0, 300.0))
        if i % 2 == 0 or draw(st.booleans()):
            segs.append(WorkSegment(duration_s=dur, relative_load=draw(st.floats(0.02, 0.95))))
        else:
            segs.append(RestSegment(duration_s=dur))
    return Schedule(segments=tuple(segs))


@settings(max_examples=40, deadline=None)
@given(random_schedules(), st.floats(0.2, 5.0), st.floats(0.0, 5.0))
def test_closed_form_matches_solve_ivp(schedule, k, R):
    model = MaFatigueModel(k_per_min=k, R_per_min=R)
    t = np.linspace(0.0, schedule.total_duration_s, 37)
    closed = model.simulate(schedule, t)
    ref = _reference_capacity(schedule, k, R, t)
    assert np.max(np.abs(closed - ref)) < 1e-6


def test_endurance_matches_numerical_event_detection():
    rng = np.random.default_rng(3)
    for _ in range(20):
        f = rng.uniform(0.1, 0.6)
        k = rng.uniform(0.5, 3.0)
        R = rng.uniform(0.0, 2.0)
        s = Schedule.cycles(5, work_s=60.0, rest_s=30.0, relative_load=f)
        e = MaFatigueModel(k_per_min=k, R_per_min=R).endurance_s(s)
        # numerical: integrate and find first time C - f <= 0 within a work segment
        t_fail = math.inf
        c, t0 = 1.0, 0.0
        for seg in s.segments:
            dur = seg.duration_s / 60.0
            if isinstance(seg, WorkSegment):
                ev = lambda t, y, f=f: y[0] - f  # noqa: E731
                ev.terminal = True
                sol = solve_ivp(
                    lambda t, y, k=k, f=f: [-k * f * y[0]],
                    (t0, t0 + dur),
                    [c],
                    rtol=1e-10,
                    atol=1e-12,
                    events=ev,
                )
                if sol.t_events[0].size:
                    t_fail = sol.t_events[0][0] * 60.0
                    break
            else:
                sol = solve_ivp(
                    lambda t, y, R=R: [R * (1 - y[0])], (t0, t0 + dur), [c], rtol=1e-10, atol=1e-12
                )
            c, t0 = float(sol.y[0, -1]), t0 + dur
        if math.isinf(t_fail):
            assert math.isinf(e)
        else:
            assert e == pytest.approx(t_fail, abs=1e-5)


@pytest.mark.parametrize("f", [0.1, 0.3, 0.5, 0.8])
@pytest.mark.parametrize("m", [0.5, 0.7562, 1.32])
def test_met_formula_is_the_time_capacity_reaches_load(f, m):
    k = 1.0 / m
    met_min = float(max_endurance_time_min(f, k))
    model = MaFatigueModel(k_per_min=k)
    # the capacity equals the load exactly at MET
    assert model.simulate(Schedule.continuous(2 * met_min * 60, f), met_min * 60) == pytest.approx(
        f, rel=1e-12
    )
    # endurance of a long continuous hold is MET; a hold shorter than MET completes
    assert model.endurance_s(Schedule.continuous(2 * met_min * 60, f)) == pytest.approx(
        met_min * 60, rel=1e-12
    )
    assert math.isinf(model.endurance_s(Schedule.continuous(0.99 * met_min * 60, f)))
    # MET = -ln f / (k f) scales with m
    assert float(max_endurance_time_min(f, k / 2)) == pytest.approx(2 * met_min)


def test_fatigue_index_is_relative_strength_loss():
    model = MaFatigueModel(k_per_min=1.3, R_per_min=0.4)
    s = Schedule.cycles(3, work_s=40.0, rest_s=20.0, relative_load=0.25)
    t = np.linspace(0, 160, 17)
    cap = model.simulate(s, t)
    assert np.allclose(model.fatigue_index(s, t), 1 - cap)
    assert fatigue_index(0.7) == pytest.approx(0.3)
    # Gmax = 80 N·m, Gcem = 80 C: index = (Gmax - Gcem)/Gmax
    g_max = 80.0
    assert np.allclose((g_max - g_max * cap) / g_max, fatigue_index(cap))
    assert model.strength_reduction_end(s) == pytest.approx(
        float(1 - model.simulate(s, s.total_duration_s))
    )


def test_recovery_tends_to_full_capacity_and_is_monotone():
    model = MaFatigueModel(k_per_min=2.0, R_per_min=0.5)
    s = Schedule(
        segments=(WorkSegment(duration_s=60, relative_load=0.4), RestSegment(duration_s=3600))
    )
    t = np.linspace(60, 3660, 200)
    cap = model.simulate(s, t)
    assert np.all(np.diff(cap) > 0)
    assert cap[-1] == pytest.approx(1.0, abs=1e-9)
    # 1 - C decays as exp(-R t) during rest
    assert (1 - cap[10]) / (1 - cap[0]) == pytest.approx(math.exp(-0.5 * (t[10] - t[0]) / 60))
    # after the schedule ends the worker keeps resting
    s2 = Schedule.continuous(60, 0.4)
    assert model.simulate(s2, 1e6) == pytest.approx(1.0)


def test_no_recovery_when_R_is_zero():
    model = MaFatigueModel(k_per_min=1.0, R_per_min=0.0)
    s = Schedule.cycles(2, work_s=60, rest_s=60, relative_load=0.2)
    c = model.simulate(s, np.array([60.0, 120.0, 180.0]))
    assert c[0] == pytest.approx(c[1])
    assert c[2] == pytest.approx(math.exp(-2 * 0.2))


def test_broadcasting_over_workers_and_loads_matches_scalar_runs():
    k = np.array([[0.8], [1.3], [2.0]])  # 3 workers
    loads = np.array([0.15, 0.3, 0.45, 0.6])  # 4 joints
    R = np.array([[0.1], [0.5], [1.0]])
    s = Schedule.cycles(5, work_s=60.0, rest_s=30.0, relative_load=loads)
    model = MaFatigueModel(k_per_min=k, R_per_min=R)
    t = np.array([0.0, 75.0, 200.0, 420.0])
    cap = model.simulate(s, t)
    end = model.endurance_s(s)
    assert cap.shape == (3, 4, 4)
    assert end.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            sj = Schedule.cycles(5, work_s=60.0, rest_s=30.0, relative_load=float(loads[j]))
            mij = MaFatigueModel(k_per_min=float(k[i, 0]), R_per_min=float(R[i, 0]))
            assert np.allclose(cap[i, j], mij.simulate(sj, t))
            assert end[i, j] == mij.endurance_s(sj)


def test_endurance_failure_lies_in_a_work_period_and_capacity_equals_load_there():
    s = Schedule.cycles(5, work_s=60.0, rest_s=30.0, relative_load=0.4)
    model = MaFatigueModel(k_per_min=1 / 0.7562, R_per_min=0.5)
    e = model.endurance_s(s)
    assert isinstance(e, float)
    assert math.isfinite(e)
    assert any(a <= e <= b for a, b in s.work_intervals_s())
    assert model.simulate(s, e) == pytest.approx(0.4, rel=1e-9)


def test_torque_segments_are_divided_by_strength():
    s_torque = Schedule.continuous(120.0, torque_Nm=20.0)
    s_rel = Schedule.continuous(120.0, relative_load=0.25)
    a = MaFatigueModel(k_per_min=1.0, strength_Nm=80.0)
    b = MaFatigueModel(k_per_min=1.0)
    assert a.simulate(s_torque, 90.0) == pytest.approx(b.simulate(s_rel, 90.0))
    # a torque above strength fails at once
    assert MaFatigueModel(k_per_min=1.0, strength_Nm=10.0).endurance_s(s_torque) == 0.0


def test_sampled_loads_zero_order_hold_is_exact_for_piecewise_constant():
    t = np.array([0.0, 10.0, 25.0, 40.0, 70.0])
    f = np.array([0.2, 0.5, 0.0, 0.3, 0.3])
    s = Schedule.from_samples(t, f)
    model = MaFatigueModel(k_per_min=1.5, R_per_min=0.3)
    c_end = model.simulate(s, 70.0)
    expected = math.exp(-1.5 * (0.2 * 10 + 0.5 * 15) / 60)
    expected = 1 - (1 - expected) * math.exp(-0.3 * 15 / 60)
    expected *= math.exp(-1.5 * 0.3 * 30 / 60)
    assert c_end == pytest.approx(expected, rel=1e-12)
