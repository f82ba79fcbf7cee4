import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fatigue import Schedule, ThreeCompartmentModel
from fatigue.schedule import RestSegment, WorkSegment


def _rhs(t, x, TL, Re, F, L):
    MR, MA, MF = x
    if MA < TL and MR < TL - MA:  # Eq. 5
        C = L * MR
    else:  # Eqs. 4 and 6
        C = L * (TL - MA)
    return [-C + Re * MF, C - F * MA, F * MA - Re * MF]


def _reference(model, schedule, t_eval):
    """solve_ivp (Radau, rtol 1e-10) on the raw switching equations, restarted per segment."""
    x = np.array([1.0, 0.0, 0.0])
    t0 = 0.0
    out = {}
    fail = math.inf
    for seg in schedule.segments:
        work = isinstance(seg, WorkSegment)
        TL = seg.relative_load if work else 0.0
        Re = model.R_per_s if work else model.R_per_s * model.r

        def ev(t, y, TL, Re, F, L):
            return y[0] + y[1] - TL

        sol = solve_ivp(
            _rhs,
            (t0, t0 + seg.duration_s),
            x,
            method="Radau",
            rtol=1e-10,
            atol=1e-12,
            args=(TL, Re, model.F_per_s, model.L_per_s),
            dense_output=True,
            events=ev if work else None,
        )
        for ts in t_eval:
            if t0 <= ts <= t0 + seg.duration_s:
                out[ts] = sol.sol(ts)
        if work and math.isinf(fail) and sol.t_events[0].size:
            down = [
                te for te in sol.t_events[0] if sol.sol(te + 1e-6)[0] + sol.sol(te + 1e-6)[1] < TL
            ]
            if down:
                fail = down[0]
        x = sol.y[:, -1]
        t0 += seg.duration_s
    return np.array([out[t] for t in t_eval]), fail


@pytest.mark.parametrize("joint", ["shoulder", "elbow", "general"])
@pytest.mark.parametrize("load", [0.2, 0.45, 0.7])
def test_exact_piecewise_solution_matches_radau(joint, load):
    model = ThreeCompartmentModel.for_joint(joint)
    s = Schedule.cycles(3, work_s=60.0, rest_s=30.0, relative_load=load, final_rest=True)
    t = np.linspace(0.0, s.total_duration_s, 46)
    ref, fail = _reference(model, s, t)
    got = model.states(s, t)
    assert np.max(np.abs(got - ref)) < 1e-6
    e = model.endurance_s(s)
    if math.isinf(fail):
        assert math.isinf(e)
    else:
        assert e == pytest.approx(fail, abs=1e-4)


def test_compartments_conserve_and_outputs_are_consistent():
    model = ThreeCompartmentModel.for_joint("shoulder")
    s = Schedule(
        segments=(WorkSegment(duration_s=100, relative_load=0.5), RestSegment(duration_s=200))
    )
    t = np.linspace(0, 300, 31)
    x = model.states(s, t)
    assert np.allclose(x.sum(axis=-1), 1.0, atol=1e-12)
    assert np.all(x > -1e-12)
    assert np.allclose(model.simulate(s, t), x[..., 0] + x[..., 1])
    assert np.allclose(model.fatigue_index(s, t), x[..., 2])
    # at failure the available capacity M_R + M_A equals the target load
    e = model.endurance_s(s)
    assert 0 < e < 100
    assert model.simulate(s, e) == pytest.approx(0.5, abs=1e-9)


def test_sustained_load_below_asymptote_never_fails_and_above_fails():
    model = ThreeCompartmentModel.for_joint("shoulder")
    asym = model.intensity_asymptote
    assert asym == pytest.approx(1 / (0.0182 / 0.00168 + 1))
    assert math.isinf(model.endurance_s(Schedule.continuous(3600.0, 0.9 * asym)))
    assert math.isfinite(model.endurance_s(Schedule.continuous(3600.0, 1.2 * asym)))


def test_rest_multiplier_speeds_recovery():
    s = Schedule(
        segments=(WorkSegment(duration_s=60, relative_load=0.5), RestSegment(duration_s=60))
    )
    fast = ThreeCompartmentModel.for_joint("shoulder")
    slow = ThreeCompartmentModel.for_joint("shoulder", r=1.0)
    assert fast.simulate(s, 60.0) == pytest.approx(slow.simulate(s, 60.0))
    assert fast.simulate(s, 120.0) > slow.simulate(s, 120.0)


def test_endurance_decreases_with_load_and_arrays_broadcast():
    model = ThreeCompartmentModel.for_joint("elbow")
    loads = np.array([0.3, 0.5, 0.7, 0.9])
    e = model.endurance_s(Schedule.continuous(600.0, loads))
    assert e.shape == (4,)
    assert np.all(np.diff(e) < 0)
    cap = model.simulate(Schedule.continuous(600.0, loads), np.array([0.0, 10.0]))
    assert cap.shape == (4, 2)
