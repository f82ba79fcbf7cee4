import json
import math

import numpy as np
import pytest

from fatigue import (
    DEFAULT_R_PER_MIN,
    RECOVERY_RATE_DEFAULT,
    MaFatigueModel,
    Schedule,
    render_cases,
    table1,
    table2,
)
from fatigue.calibration import derive_table1_load_and_cv, fit_table2_load_model, table2_model_loss
from fatigue.cases import CASE2_LOAD_MODEL, PAPER_DASH_THRESHOLD_PCT, TABLE1_RELATIVE_LOAD_AT_MEAN
from fatigue.parameters import SHOULDER_STRENGTH_CV

# The paper's Table 1, typed here independently of the package.
PAPER = [
    [None, None, 69.9, 62.5, 56.3],
    [None, 63.2, 53.2, 46.4, 40.8],
    [64.9, 51.9, 43.0, 36.7, 31.9],
]
M_BAR, SD_M = 0.7562, 0.4347
M = [M_BAR, M_BAR + SD_M, M_BAR + 2 * SD_M]
Z = [-2, -1, 0, 1, 2]


def _load_in_cell(pct, m):
    """Invert 1 - exp(-k f T): f = -ln(1 - x) m / T with T = 3 min."""
    return -math.log(1 - pct / 100) * m / 3.0


def test_table1_derivation_from_S_and_stronger_columns_predicts_weaker_columns():
    # f at S: mean over the three m rows of the S column
    f_S = np.mean([_load_in_cell(PAPER[i][2], M[i]) for i in range(3)])
    # CV from S+σ, S+2σ: f_z = f_S / (1 + z CV)
    cv = np.mean(
        [(f_S / _load_in_cell(PAPER[i][j], M[i]) - 1) / Z[j] for i in range(3) for j in (3, 4)]
    )
    assert f_S == pytest.approx(0.303, abs=0.002)
    assert cv == pytest.approx(0.225, abs=0.003)
    res = table1(relative_load_at_mean=f_S, strength_cv=cv)
    # held-out S-σ column cells: within 1 pp
    for i, name in ((1, "m+σm"), (2, "m+2σm")):
        assert res.cell(name, "S-σ").reduction_pct == pytest.approx(PAPER[i][1], abs=1.0)
    # the S-2σ cell is the most sensitive (1 - 2 CV): within 1.1 pp with this hold-out derivation
    assert res.cell("m+2σm", "S-2σ").reduction_pct == pytest.approx(PAPER[2][0], abs=1.1)


def test_table1_all_numeric_cells_within_1pp_from_linear_fit():
    # 1/f is linear in z: 1/f = 1/f_S + (CV/f_S) z; fit over the 12 numeric cells
    zs, inv = [], []
    for i in range(3):
        for j in range(5):
            if PAPER[i][j] is not None:
                zs.append(Z[j])
                inv.append(1 / _load_in_cell(PAPER[i][j], M[i]))
    slope, intercept = np.polyfit(zs, inv, 1)
    f_S, cv = 1 / intercept, slope / intercept
    # the package's constants are this derivation, rounded
    assert TABLE1_RELATIVE_LOAD_AT_MEAN == pytest.approx(f_S, abs=5e-5)
    assert SHOULDER_STRENGTH_CV == pytest.approx(cv, abs=5e-5)
    assert derive_table1_load_and_cv(tuple(M)) == pytest.approx((f_S, cv))
    res = table1()
    for i, name in enumerate(("m", "m+σm", "m+2σm")):
        for j, s in enumerate(("S-2σ", "S-σ", "S", "S+σ", "S+2σ")):
            cell = res.cell(name, s)
            # each cell is the closed form 1 - exp(-T f / m) at f = f_S / (1 + z CV)
            f = TABLE1_RELATIVE_LOAD_AT_MEAN / (1 + Z[j] * SHOULDER_STRENGTH_CV)
            assert cell.reduction_pct == pytest.approx(100 * (1 - math.exp(-3 * f / M[i])))
            if PAPER[i][j] is not None:
                assert abs(cell.reduction_pct - PAPER[i][j]) < 1.0


def test_table1_failures_and_dash_rule():
    res = table1()
    for c in res.cells:
        # the model's failure flag is MET < 180 s with MET = -ln f / (k f)
        met_s = -math.log(c.relative_load) / c.relative_load * c.m_min * 60
        assert c.fails_before_180s == (met_s < 180)
        assert c.dash_by_threshold_rule == (c.reduction_pct > PAPER_DASH_THRESHOLD_PCT)
        # the paper's dashes are exactly the threshold rule
        assert c.paper_dash == c.dash_by_threshold_rule
    # the failure criterion predicts failure in 6 cells: the 3 dashes plus 3 the paper prints
    fails = {(c.m_level, c.strength_level) for c in res.cells if c.fails_before_180s}
    assert fails == {
        ("m", "S-2σ"),
        ("m", "S-σ"),
        ("m", "S"),
        ("m+σm", "S-2σ"),
        ("m+σm", "S-σ"),
        ("m+2σm", "S-2σ"),
    }


def test_table2_structure_and_agreement():
    res = table2()
    assert len(res.rows) == 81
    grid = np.array([r.endurance_s for r in res.rows]).reshape(3, 3, 3, 3)
    # monotone: stronger and more fatigue resistant workers last at least as long
    assert np.all(np.diff(np.minimum(grid, 1e9), axis=2) >= 0)
    assert np.all(np.diff(np.minimum(grid, 1e9), axis=3) <= 0)  # m levels Large, Average, Small
    # failures happen inside work periods of the 5-cycle schedule
    work = Schedule.cycles(5, work_s=60.0, rest_s=30.0, relative_load=0.5).work_intervals_s()
    for e in grid[np.isfinite(grid)]:
        assert any(a <= e <= b for a, b in work)
    # completion pattern: strong always completes; average strength fails only at small m
    for r in res.rows:
        if r.strength_level == "Strong" or (r.strength_level == "Average" and r.m_level != "Small"):
            assert math.isinf(r.endurance_s) and math.isinf(r.paper_endurance_s)
    # average strength, small m: paper 408-417 s; model within 10 s except Low/Light (paper >450)
    for r in res.rows:
        if (
            r.strength_level == "Average"
            and r.m_level == "Small"
            and math.isfinite(r.paper_endurance_s)
        ):
            assert abs(r.endurance_s - r.paper_endurance_s) <= 10
        if r.strength_level == "Weak" and r.m_level == "Average":
            assert abs(r.endurance_s - r.paper_endurance_s) <= 10
    # each subgroup's endurance is the scalar Ma model's
    r = res.row("Average", "Average", "Weak", "Average")
    s = Schedule.cycles(5, work_s=60.0, rest_s=30.0, relative_load=r.relative_load)
    assert r.endurance_s == MaFatigueModel.from_fatigue_resistance(
        r.m_min, DEFAULT_R_PER_MIN
    ).endurance_s(s)


def test_R_default_is_a_documented_fitted_assumption():
    assert DEFAULT_R_PER_MIN == 0.10
    assert RECOVERY_RATE_DEFAULT.is_assumption
    assert "Table 2" in RECOVERY_RATE_DEFAULT.source
    # R = 0.1/min fits Table 2 better than clearly different recovery rates
    base = fit_table2_load_model(DEFAULT_R_PER_MIN).loss_s
    for R in (0.02, 0.3, 1.0, 3.0):
        assert fit_table2_load_model(R).loss_s > base
    # the stored load model is (close to) the optimum at the default R
    L = CASE2_LOAD_MODEL
    stored = table2_model_loss(DEFAULT_R_PER_MIN, L.f0, L.per_2sd_height, L.per_2sd_weight)
    assert stored <= base + 0.05
    for df in (-0.01, 0.01):
        assert (
            table2_model_loss(DEFAULT_R_PER_MIN, L.f0 + df, L.per_2sd_height, L.per_2sd_weight)
            > stored
        )


def test_render_text_and_json():
    text = render_cases("all", "text")
    assert "Table 1" in text and "Table 2" in text and ">450" in text and "ASSUMPTION" in text
    doc = json.loads(render_cases("all", "json"))
    assert doc["schema"] == "workstation-designer/cases/v1"
    assert len(doc["table1"]["cells"]) == 15 and len(doc["table2"]["rows"]) == 81
    cell = doc["table1"]["cells"][2]
    assert set(cell) >= {
        "m_level",
        "strength_level",
        "reduction_pct",
        "fails_before_180s",
        "paper_pct",
        "diff_pp",
    }
    row = doc["table2"]["rows"][0]
    assert row["paper_display"] == "414" and row["display"] in (
        ">450",
        str(round(row["endurance_s"] or 0)),
    )
    assert doc["table2"]["assumptions"]["R_is_assumption"] is True
    only1 = json.loads(render_cases("table1", "json"))
    assert "table2" not in only1
