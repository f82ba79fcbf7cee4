"""Reproduce the case studies of Ma et al. 2010 (Tables 1 and 2) and render them.

The paper does not state the relative load of its drilling posture, nor R. What this module
assumes (every value is also in the JSON output under ``"assumptions"``):

* Table 1: a continuous 180 s hold; strength levels ``S + zσ`` (z = -2..2), fatigue resistance
  ``m̄ + zσ_m`` (z = 0, 1, 2) with m̄ = 0.7562, σ_m = 0.4347 min. The relative load at mean
  strength ``f_S = 0.3043`` and the strength CV ``σ/S = 0.2307`` are derived from Table 1 itself
  (:func:`fatigue.calibration.derive_table1_load_and_cv`); a subgroup's load is
  ``f_S / (1 + z CV)``. R plays no role (no rest).
* Table 2: 5 x (60 s work + 30 s rest), horizon 450 s; m at m̄ ± σ_m; strength, height and
  weight at mean ± 2 SD; R and the load model ``f_HW = f0 (1 + a_H z_H/2 + a_W z_W/2)`` fitted
  to Table 2 (:mod:`fatigue.calibration`).

JSON keys are documented in docs/fatigue.md.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

from .errors import FatigueInputError
from .ma_model import MaFatigueModel
from .paper_tables import (
    PAPER_TABLE1_PCT,
    PAPER_TABLE2_S,
    TABLE1_DURATION_S,
    TABLE1_M_LEVELS,
    TABLE1_M_Z,
    TABLE1_STRENGTH_LEVELS,
    TABLE1_STRENGTH_Z,
    TABLE2_HORIZON_S,
    table2_loss,
)
from .parameters import (
    DEFAULT_R_PER_MIN,
    RECOVERY_RATE_DEFAULT,
    SHOULDER_M_THEORETICAL,
    SHOULDER_STRENGTH_CV,
    get_anthropometry,
)
from .population import Population, TruncatedNormal
from .schedule import Schedule
from .subgroups import LinearLoadModel, SubgroupTable, factorial_subgroups
from .three_compartment import ThreeCompartmentModel

TABLE1_RELATIVE_LOAD_AT_MEAN = 0.3043
"""f = Gload/Gmax at mean strength in Case 1, derived from Table 1 (assumption: not in the paper)."""

PAPER_DASH_THRESHOLD_PCT = 71.1
"""A reading of the paper's "-" rule: reduction above the largest measured reduction (71.1 %).

Any threshold between 70.1 % and 75.9 % reproduces the paper's three dashes; the paper does not
state its rule.
"""

CASE2_LOAD_MODEL = LinearLoadModel(f0=0.1514, per_2sd_height=0.0089, per_2sd_weight=0.0118)
"""Relative load at mean strength per height/weight level for Case 2, fitted to Table 2 at R."""

CASE2_SCHEDULE = Schedule.cycles(5, work_s=60.0, rest_s=30.0, relative_load=0.5, final_rest=True)
"""5 x (60 s work + 30 s rest) = 450 s. The load here is a placeholder; subgroups set their own."""


def case_population() -> Population:
    """Population of the case studies: strength normalised to mean 1 with CV from Table 1."""
    h = get_anthropometry("ansur2_male", "stature")
    w = get_anthropometry("ansur2_male", "mass")
    m = SHOULDER_M_THEORETICAL
    return Population(
        name="Ma et al. 2010 case population (normalised strength)",
        strength_Nm=TruncatedNormal(1.0, SHOULDER_STRENGTH_CV),
        fatigue_resistance_min=TruncatedNormal(m.value, m.sd or 0.0),
        stature_mm=TruncatedNormal(h.mean, h.sd),
        mass_kg=TruncatedNormal(w.mean, w.sd),
        recovery_rate_per_min=DEFAULT_R_PER_MIN,
    )


def case2_subgroups(
    load_model: LinearLoadModel = CASE2_LOAD_MODEL, R_per_min: float = DEFAULT_R_PER_MIN
) -> SubgroupTable:
    """The 81 Case 2 subgroups with the Ma model."""
    return factorial_subgroups(
        CASE2_SCHEDULE,
        case_population(),
        relative_load_at_mean_strength=load_model,
        R_per_min=R_per_min,
    )


# ---------------------------------------------------------------------------- Table 1
class Table1Cell(NamedTuple):
    """One cell of Table 1 (model and paper)."""

    m_level: str
    strength_level: str
    m_min: float
    relative_load: float
    reduction_pct: float
    endurance_s: float
    fails_before_180s: bool
    paper_pct: float | None
    paper_dash: bool
    diff_pp: float | None
    dash_by_threshold_rule: bool


class Table1ThreeCompartment(NamedTuple):
    """3CC (shoulder) result for one strength level of Table 1 (3CC has no m)."""

    strength_level: str
    relative_load: float
    reduction_pct: float
    endurance_s: float


@dataclass(frozen=True)
class Table1Result:
    """Table 1 reproduction."""

    cells: tuple[Table1Cell, ...]
    three_compartment: tuple[Table1ThreeCompartment, ...]
    assumptions: dict[str, Any]

    def cell(self, m_level: str, strength_level: str) -> Table1Cell:
        """The cell at the given m level and strength level names."""
        for c in self.cells:
            if (c.m_level, c.strength_level) == (m_level, strength_level):
                return c
        raise FatigueInputError(f"no Table 1 cell ({m_level!r}, {strength_level!r})")


def table1(
    relative_load_at_mean: float = TABLE1_RELATIVE_LOAD_AT_MEAN,
    strength_cv: float = SHOULDER_STRENGTH_CV,
) -> Table1Result:
    """Strength reduction after 180 s for 5 strength x 3 fatigue-resistance levels."""
    m_bar, sd_m = SHOULDER_M_THEORETICAL.value, SHOULDER_M_THEORETICAL.sd or 0.0
    cells = []
    for i, zm in enumerate(TABLE1_M_Z):
        m = m_bar + zm * sd_m
        for j, zs in enumerate(TABLE1_STRENGTH_Z):
            f = relative_load_at_mean / (1.0 + zs * strength_cv)
            model = MaFatigueModel.from_fatigue_resistance(m, R_per_min=DEFAULT_R_PER_MIN)
            s = Schedule.continuous(TABLE1_DURATION_S, relative_load=f)
            red = 100.0 * float(model.strength_reduction_end(s))
            end = float(model.endurance_s(s))
            paper = PAPER_TABLE1_PCT[i][j]
            cells.append(
                Table1Cell(
                    m_level=TABLE1_M_LEVELS[i],
                    strength_level=TABLE1_STRENGTH_LEVELS[j],
                    m_min=m,
                    relative_load=f,
                    reduction_pct=red,
                    endurance_s=end,
                    fails_before_180s=end < TABLE1_DURATION_S,
                    paper_pct=paper,
                    paper_dash=paper is None,
                    diff_pp=None if paper is None else red - paper,
                    dash_by_threshold_rule=red > PAPER_DASH_THRESHOLD_PCT,
                )
            )
    ccc = ThreeCompartmentModel.for_joint("shoulder")
    three = []
    for j, zs in enumerate(TABLE1_STRENGTH_Z):
        f = relative_load_at_mean / (1.0 + zs * strength_cv)
        s = Schedule.continuous(TABLE1_DURATION_S, relative_load=f)
        three.append(
            Table1ThreeCompartment(
                TABLE1_STRENGTH_LEVELS[j],
                f,
                100.0 * float(ccc.strength_reduction_end(s)),
                float(ccc.endurance_s(s)),
            )
        )
    assumptions = {
        "duration_s": TABLE1_DURATION_S,
        "relative_load_at_mean_strength": relative_load_at_mean,
        "relative_load_source": "derived from Table 1 (linear fit of 1/f over its 12 numeric cells); not stated in the paper",
        "strength_cv": strength_cv,
        "strength_cv_source": "derived from Table 1",
        "m_mean_min": m_bar,
        "m_sd_min": sd_m,
        "m_source": SHOULDER_M_THEORETICAL.source,
        "dash_threshold_pct": PAPER_DASH_THRESHOLD_PCT,
        "dash_rule": "the model marks '-' where capacity reaches the load before 180 s; the paper's dashes "
        "match 'reduction > 71.1 %' (the largest measured reduction) instead",
        "three_compartment": "shoulder F, R of Frey-Law 2012; r = 15 (General, Looft 2018) is an extrapolation",
    }
    return Table1Result(tuple(cells), tuple(three), assumptions)


# ---------------------------------------------------------------------------- Table 2
class Table2Row(NamedTuple):
    """One of the 81 subgroups of Table 2 (model and paper)."""

    height_level: str
    weight_level: str
    strength_level: str
    m_level: str
    m_min: float
    relative_load: float
    endurance_s: float
    paper_endurance_s: float
    diff_s: float | None
    endurance_3cc_s: float


@dataclass(frozen=True)
class Table2Result:
    """Table 2 reproduction."""

    rows: tuple[Table2Row, ...]
    loss_s: float
    assumptions: dict[str, Any]

    def row(self, height: str, weight: str, strength: str, m: str) -> Table2Row:
        """The row of the named subgroup."""
        for r in self.rows:
            if (r.height_level, r.weight_level, r.strength_level, r.m_level) == (
                height,
                weight,
                strength,
                m,
            ):
                return r
        raise FatigueInputError(f"no Table 2 subgroup ({height}, {weight}, {strength}, {m})")


def table2(
    load_model: LinearLoadModel = CASE2_LOAD_MODEL, R_per_min: float = DEFAULT_R_PER_MIN
) -> Table2Result:
    """Endurance of the 81 subgroups for 5 x (60 s work + 30 s rest)."""
    sub = case2_subgroups(load_model, R_per_min)
    ccc = ThreeCompartmentModel.for_joint("shoulder")
    cache: dict[float, float] = {}
    rows = []
    for r in sub.rows:
        s_idx = ("Weak", "Average", "Strong").index(r.strength_level)
        m_idx = ("Large", "Average", "Small").index(r.m_level)
        paper = float(PAPER_TABLE2_S[(r.height_level, r.weight_level)][s_idx][m_idx])
        if r.relative_load not in cache:
            if r.relative_load >= 1.0:
                cache[r.relative_load] = 0.0
            else:
                cache[r.relative_load] = float(
                    ccc.endurance_s(CASE2_SCHEDULE.with_load(r.relative_load))
                )
        e = r.endurance_s
        diff = None
        if math.isfinite(paper) or math.isfinite(e):
            diff = min(e, TABLE2_HORIZON_S) - min(paper, TABLE2_HORIZON_S)
        rows.append(
            Table2Row(
                r.height_level,
                r.weight_level,
                r.strength_level,
                r.m_level,
                r.m_min,
                r.relative_load,
                e,
                paper,
                diff,
                cache[r.relative_load],
            )
        )
    assumptions = {
        "schedule": "5 x (60 s work + 30 s rest), horizon 450 s",
        "R_per_min": R_per_min,
        "R_source": RECOVERY_RATE_DEFAULT.source if R_per_min == DEFAULT_R_PER_MIN else "user",
        "R_is_assumption": R_per_min == DEFAULT_R_PER_MIN,
        "m_levels_min": {
            "Large": sub.rows[0].m_min,
            "Average": sub.rows[1].m_min,
            "Small": sub.rows[2].m_min,
        },
        "strength_cv": SHOULDER_STRENGTH_CV,
        "strength_levels_z": [-2, 0, 2],
        "load_model": "f = f0 (1 + a_H z_H/2 + a_W z_W/2) / (1 + z_S CV)",
        "f0": load_model.f0,
        "a_H_per_2sd": load_model.per_2sd_height,
        "a_W_per_2sd": load_model.per_2sd_weight,
        "load_source": "fitted to Table 2 with R (fatigue/calibration.py); the paper gives no load",
        "three_compartment": "shoulder F, R of Frey-Law 2012; r = 15 (General, Looft 2018) is an extrapolation",
    }
    return Table2Result(tuple(rows), table2_loss(sub.endurance_grid()), assumptions)


# ---------------------------------------------------------------------------- rendering
def _fmt_end(e: float) -> str:
    return f">{TABLE2_HORIZON_S:.0f}" if math.isinf(e) else f"{e:.0f}"


def _table1_text(res: Table1Result) -> str:
    a = res.assumptions
    out = [
        "Table 1: strength reduction (Gmax - G180)/Gmax after 180 s, shoulder (Ma model)",
        f"  assumed: f = {a['relative_load_at_mean_strength']:.4f} at S (derived from the paper's table), "
        f"sigma/S = {a['strength_cv']:.4f}, m = {a['m_mean_min']} + z*{a['m_sd_min']} min",
        "  '-' = the model predicts failure before 180 s (capacity reaches the load); value in () is the",
        "  reduction the equation gives at 180 s anyway. Paper row below each model row.",
        "",
    ]
    header = f"{'':10}" + "".join(f"{lvl:>14}" for lvl in TABLE1_STRENGTH_LEVELS)
    out.append(header)
    for m_level in TABLE1_M_LEVELS:
        cells = [c for c in res.cells if c.m_level == m_level]
        model_row = "".join(
            f"{('- (' + format(c.reduction_pct, '.1f') + ')') if c.fails_before_180s else format(c.reduction_pct, '.1f') + '%':>14}"
            for c in cells
        )
        paper_row = "".join(
            f"{'-' if c.paper_pct is None else format(c.paper_pct, '.1f') + '%':>14}" for c in cells
        )
        out.append(f"{m_level:10}{model_row}")
        out.append(f"{'  paper':10}{paper_row}")
    diffs = [abs(c.diff_pp) for c in res.cells if c.diff_pp is not None]
    dash_ok = all(c.paper_dash == c.dash_by_threshold_rule for c in res.cells)
    out += [
        "",
        f"  numeric cells: max |model - paper| = {max(diffs):.2f} pp over {len(diffs)} cells",
        f"  paper's dashes reproduced by 'reduction > {PAPER_DASH_THRESHOLD_PCT} %': {'yes' if dash_ok else 'no'}",
        "  3CC (shoulder, Frey-Law 2012 + r=15 assumed), reduction M_F after 180 s / endurance:",
        "    "
        + "  ".join(
            f"{t.strength_level}: {t.reduction_pct:.1f}% / {_fmt_end(t.endurance_s) if math.isfinite(t.endurance_s) else '>180'}"
            for t in res.three_compartment
        ),
    ]
    return "\n".join(out)


def _table2_text(res: Table2Result) -> str:
    a = res.assumptions
    out = [
        "Table 2: endurance time of the shoulder [s], 5 x (60 s work + 30 s rest) (Ma model)",
        f"  assumed: R = {a['R_per_min']} /min (ASSUMPTION: {a['R_source']}); m levels "
        f"{', '.join(f'{k} {v:.4f}' for k, v in a['m_levels_min'].items())} min;",
        f"  load f = {a['f0']:.4f} (1 + {a['a_H_per_2sd']:.4f} zH/2 + {a['a_W_per_2sd']:.4f} zW/2) / (1 + zS {a['strength_cv']:.4f})",
        "",
        f"{'H':8}{'W':8}{'S':8}{'f':>7} | {'Large':>6}{'Avg':>6}{'Small':>6} | {'paper:':>7}{'L':>5}{'A':>5}{'S':>5} | {'3CC':>5}",
    ]
    rows = list(res.rows)
    for i in range(0, len(rows), 3):
        g = rows[i : i + 3]
        r0 = g[0]
        model = "".join(f"{_fmt_end(r.endurance_s):>6}" for r in g)
        paper = "".join(f"{_fmt_end(r.paper_endurance_s):>5}" for r in g)
        out.append(
            f"{r0.height_level:8}{r0.weight_level:8}{r0.strength_level:8}{r0.relative_load:7.3f} | {model} | "
            f"{'':7}{paper} | {_fmt_end(r0.endurance_3cc_s):>5}"
        )
    n_match = sum(
        1
        for r in res.rows
        if (math.isinf(r.endurance_s) and math.isinf(r.paper_endurance_s))
        or (r.diff_s is not None and abs(r.diff_s) <= 10)
    )
    out += [
        "",
        f"  mean |error| over 81 cells = {res.loss_s:.1f} s; cells within 10 s (or both >450): {n_match}/81",
    ]
    return "\n".join(out)


def _table1_json(res: Table1Result) -> dict[str, Any]:
    return {
        "assumptions": res.assumptions,
        "strength_levels": list(TABLE1_STRENGTH_LEVELS),
        "m_levels": list(TABLE1_M_LEVELS),
        "cells": [
            {**c._asdict(), "endurance_s": None if math.isinf(c.endurance_s) else c.endurance_s}
            for c in res.cells
        ],
        "three_compartment": [
            {**t._asdict(), "endurance_s": None if math.isinf(t.endurance_s) else t.endurance_s}
            for t in res.three_compartment
        ],
    }


def _table2_json(res: Table2Result) -> dict[str, Any]:
    def fin(x: float) -> float | None:
        return None if math.isinf(x) else x

    return {
        "assumptions": res.assumptions,
        "horizon_s": TABLE2_HORIZON_S,
        "loss_s": res.loss_s,
        "rows": [
            {
                **r._asdict(),
                "endurance_s": fin(r.endurance_s),
                "paper_endurance_s": fin(r.paper_endurance_s),
                "endurance_3cc_s": fin(r.endurance_3cc_s),
                "display": _fmt_end(r.endurance_s),
                "paper_display": _fmt_end(r.paper_endurance_s),
            }
            for r in res.rows
        ],
    }


CASES = ("table1", "table2", "all")
FORMATS = ("text", "json")


def render_cases(which: str = "all", fmt: str = "text") -> str:
    """Render Table 1 and/or Table 2 as text or JSON (the ``workstation-designer cases`` output).

    Args:
        which: ``"table1"``, ``"table2"`` or ``"all"``.
        fmt: ``"text"`` or ``"json"`` (keys documented in docs/fatigue.md).

    Raises:
        FatigueInputError: For any other ``which`` or ``fmt``.
    """
    if which not in CASES:
        raise FatigueInputError(f"unknown case {which!r}; choose one of {', '.join(CASES)}")
    if fmt not in FORMATS:
        raise FatigueInputError(f"unknown format {fmt!r}; choose one of {', '.join(FORMATS)}")
    t1 = table1() if which in ("table1", "all") else None
    t2 = table2() if which in ("table2", "all") else None
    if fmt == "json":
        doc: dict[str, Any] = {"schema": "workstation-designer/cases/v1"}
        if t1 is not None:
            doc["table1"] = _table1_json(t1)
        if t2 is not None:
            doc["table2"] = _table2_json(t2)
        return json.dumps(doc, indent=2, sort_keys=False, allow_nan=False)
    parts = []
    if t1 is not None:
        parts.append(_table1_text(t1))
    if t2 is not None:
        parts.append(_table2_text(t2))
    return "\n\n".join(parts) + "\n"
