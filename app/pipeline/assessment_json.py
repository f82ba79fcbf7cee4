"""The stable JSON document of an assessment: the one place its records are turned into JSON.

``assessment_document(assessment)`` writes ``schema: workstation-designer/assessment/v1``
(``docs/assessment.md``). The records hold full precision; the document rounds each number
for people (the digits are part of the schema) and writes an infinite endurance (the task
is completed) or any other non-finite number as ``null``. Equal inputs give equal documents:
timings are left out.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict
from typing import Any

import numpy as np

from .prediction import PostureComparison, PostureSummary
from .records import (
    AssessmentWarning,
    BalanceResult,
    DofResult,
    JointFatigue,
    LowBackResult,
    ModelOutcome,
    PopulationResult,
    PostureResult,
    SubgroupResult,
    WorkerSummary,
)
from .results import ASSESSMENT_SCHEMA, Assessment
from .scores import AssessmentScores, NioshOutcome, RebaOutcome, RulaOutcome, SideScores
from .sensitivity import StrengthSensitivity

JsonObject = dict[str, Any]


def json_number(x: float | None, digits: int = 6) -> float | None:
    """``x`` rounded to ``digits`` decimals; ``None`` for ``None`` and non-finite numbers."""
    if x is None:
        return None
    x = float(x)
    if not math.isfinite(x):
        return None
    return round(x, digits)


def json_vector(v: Any, digits: int = 6) -> list[float] | None:
    """The flattened array ``v`` with each element rounded to ``digits``; ``None`` for ``None``."""
    if v is None:
        return None
    return [round(float(c), digits) for c in np.asarray(v).ravel()]


def _floats(values: Mapping[str, Any], digits: int = 6) -> JsonObject:
    """A mapping with its floats rounded (other values as they are)."""
    return {k: (json_number(v, digits) if isinstance(v, float) else v) for k, v in values.items()}


# ------------------------------------------------------------------------------ the sections


def worker_json(w: WorkerSummary) -> JsonObject:
    """The ``worker`` key."""
    return {
        "sex": w.sex,
        "stature_m": round(w.stature_m, 5),
        "mass_kg": round(w.mass_kg, 4),
        "age_years": w.age_years,
        "strength_z": round(w.strength_z, 6),
        "strength_table": w.strength_table,
        "fatigue_resistance_min": round(w.fatigue_resistance_min, 6),
        "fatigue_resistance_source": w.fatigue_resistance_source,
        "recovery_R_per_min": w.recovery_R_per_min,
        "recovery_is_assumption": w.recovery_is_assumption,
    }


def posture_json(p: PostureResult) -> JsonObject:
    """The ``posture`` key (``converged``, ``iterations`` and ``residuals`` only after IK)."""
    doc: JsonObject = {
        "source": p.source,
        "mode": p.mode,
        "angles_deg": {n: round(a, 4) for n, a in p.angles_deg.items()},
        "pelvis_position_m": [round(c, 6) for c in p.pelvis_position_m],
    }
    if p.residuals is not None:
        doc.update(
            converged=p.converged,
            iterations=p.iterations,
            residuals={
                n: {
                    "position_m": round(r.position_m, 6),
                    "rotation_rad": round(r.rotation_rad, 6),
                    "role": r.role,
                }
                for n, r in p.residuals.items()
            },
        )
    if p.locked_dofs:
        doc["locked_dofs"] = list(p.locked_dofs)
    return doc


def low_back_json(b: LowBackResult) -> JsonObject:
    """The ``low_back`` key."""
    return {
        "moment_Nm": [round(c, 4) for c in b.moment_Nm],
        "flexion_moment_Nm": round(b.flexion_moment_Nm, 4),
        "lateral_moment_Nm": round(b.lateral_moment_Nm, 4),
        "twist_moment_Nm": round(b.twist_moment_Nm, 4),
        "compression_N": round(b.compression_N, 2),
        "shear_N": round(b.shear_N, 2),
        "model": b.model,
        "niosh_action_limit_N": b.niosh_action_limit_N,
        "above_action_limit": b.above_action_limit,
    }


def balance_json(b: BalanceResult) -> JsonObject:
    """The ``balance`` key."""
    return {
        "com_m": [round(c, 6) for c in b.com_m],
        "inside_support": b.inside_support,
        "cop_m": None if b.cop_m is None else [round(c, 6) for c in b.cop_m],
        "cop_inside_support": b.cop_inside_support,
        "support_polygon_m": [[round(c, 6) for c in p] for p in b.support_polygon_m],
    }


def warning_json(w: AssessmentWarning) -> JsonObject:
    """One entry of the ``warnings`` key."""
    return {"code": w.code, "message": w.message}


def dof_json(d: DofResult) -> JsonObject:
    """One row of the ``dofs`` key."""
    return {
        "name": d.name,
        "group": d.group,
        "torque_Nm": json_number(d.torque_Nm, 4),
        "direction": d.direction,
        "strength_mean_Nm": json_number(d.strength_mean_Nm, 4),
        "strength_sd_Nm": json_number(d.strength_sd_Nm, 4),
        "worker_strength_Nm": json_number(d.worker_strength_Nm, 4),
        "relative_load": json_number(d.relative_load, 6),
        "percent_capable": json_number(d.percent_capable, 4),
        "strength_confidence": d.strength_confidence,
        "strength_source": d.strength_source,
        "strength_uncertainty_fraction": json_number(d.strength_uncertainty_fraction, 6),
    }


def model_outcome_json(m: ModelOutcome) -> JsonObject:
    """One fatigue model's outcome (``ma`` or ``three_compartment`` of a joint)."""
    return {
        "model": m.model,
        "endurance_s": json_number(m.endurance_s, 3),
        "completes": m.completes,
        "fatigue_index_end": json_number(m.fatigue_index_end, 6),
        "parameters": _floats(m.parameters),
    }


def joint_fatigue_json(j: JointFatigue) -> JsonObject:
    """One entry of the ``joints`` key, with its curves."""
    return {
        "joint": j.joint,
        "dof": j.dof,
        "relative_load": json_number(j.relative_load),
        "endurance_s": json_number(j.ma.endurance_s, 3),
        "fatigue_index_end": json_number(j.ma.fatigue_index_end),
        "ma": model_outcome_json(j.ma),
        "three_compartment": model_outcome_json(j.three_compartment),
        "curve": {
            "t_s": json_vector(j.t_s, 4),
            "capacity": json_vector(j.capacity),
            "capacity_3cc": json_vector(j.capacity_3cc),
            "load": json_vector(j.load),
        },
    }


def subgroup_json(s: SubgroupResult) -> JsonObject:
    """One of the 81 entries of ``population.subgroups``."""
    return {
        "height": s.height,
        "weight": s.weight,
        "strength": s.strength,
        "fatigue_resistance": s.fatigue_resistance,
        "stature_m": json_number(s.stature_m, 4),
        "mass_kg": json_number(s.mass_kg, 3),
        "torque_Nm": json_number(s.torque_Nm, 4),
        "strength_Nm": json_number(s.strength_Nm, 4),
        "m_min": json_number(s.m_min, 5),
        "relative_load": json_number(s.relative_load),
        "endurance_s": json_number(s.endurance_s, 3),
        "completes": s.completes,
    }


def _distribution_json(x: np.ndarray) -> dict[str, float | None]:
    finite = x[np.isfinite(x)]
    q = np.quantile(x, [0.05, 0.5, 0.95], method="inverted_cdf") if x.size else [math.nan] * 3
    return {
        "mean_finite": json_number(float(np.mean(finite))) if finite.size else None,
        "p5": json_number(float(q[0]), 3),
        "p50": json_number(float(q[1]), 3),
        "p95": json_number(float(q[2]), 3),
    }


def population_json(p: PopulationResult) -> JsonObject:
    """The ``population`` key."""
    counts, edges = p.endurance_histogram()
    return {
        "joint": p.joint,
        "dof": p.dof,
        "n_workers": p.n_workers,
        "seed": p.seed,
        "age_years": p.age_years,
        "percent_complete": json_number(p.percent_complete, 4),
        "endurance_s": _distribution_json(p.endurance_s),
        "endurance_histogram": {
            "edges_s": json_vector(edges, 3),
            "counts": [int(c) for c in counts],
        },
        "reduction_end": _distribution_json(p.reduction_end),
        "torque_grid_Nm": [json_vector(row, 4) for row in p.torque_grid_Nm],
        "grid_stature_m": json_vector(p.grid_stature_m, 4),
        "grid_mass_kg": json_vector(p.grid_mass_kg, 3),
        "subgroups": [subgroup_json(s) for s in p.subgroups],
    }


def sensitivity_json(s: StrengthSensitivity) -> JsonObject:
    """One entry of the ``sensitivity`` key (``null`` endurance: the schedule is completed)."""
    return {
        "joint": s.joint,
        "dof": s.dof,
        "strength_confidence": s.confidence,
        "band_fraction": json_number(s.band_fraction),
        "relative_load": [json_number(x) for x in s.relative_load],
        "percent_capable": [json_number(x, 4) for x in s.percent_capable],
        "ma_endurance_s": [json_number(x, 3) for x in s.ma_endurance_s],
        "three_compartment_endurance_s": [
            json_number(x, 3) for x in s.three_compartment_endurance_s
        ],
    }


def rula_json(r: RulaOutcome) -> JsonObject:
    """``grand_score``, ``action_level``, ``action``, ``worksheet`` and ``inputs``."""
    sheet = asdict(r.worksheet)
    return {
        "side": r.worksheet.side,
        "grand_score": r.grand_score,
        "action_level": r.action_level,
        "action": r.worksheet.action,
        "worksheet": {k: v for k, v in sheet.items() if k not in ("side", "action")},
        "inputs": _floats(asdict(r.inputs)),
    }


def reba_json(r: RebaOutcome) -> JsonObject:
    """``final_score``, ``action_level``, ``risk_level``, ``action``, ``worksheet``, ``inputs``."""
    sheet = asdict(r.worksheet)
    drop = ("side", "action", "risk_level", "action_level")
    return {
        "side": r.worksheet.side,
        "final_score": r.final_score,
        "action_level": r.worksheet.action_level,
        "risk_level": r.risk_level,
        "action": r.worksheet.action,
        "worksheet": {k: v for k, v in sheet.items() if k not in drop},
        "inputs": _floats(asdict(r.inputs)),
    }


def side_scores_json(s: SideScores) -> JsonObject:
    """``side``, ``rula``, ``reba`` and ``angles`` (degrees and flags)."""
    angles = {k: v for k, v in _floats(asdict(s.angles), 3).items() if k != "side"}
    return {"side": s.side, "rula": rula_json(s.rula), "reba": reba_json(s.reba), "angles": angles}


def niosh_json(n: NioshOutcome) -> JsonObject:
    """Multipliers, ``RWL_kg``, ``LI`` (``null`` when infinite), ``acceptable`` and inputs."""
    r = n.result
    return {
        "RWL_kg": json_number(r.RWL_kg, 4),
        "LI": json_number(r.LI, 4),
        "LI_infinite": math.isinf(r.LI),
        "acceptable": r.acceptable,
        "multipliers": {
            k: json_number(getattr(r, k), 4) for k in ("HM", "VM", "DM", "AM", "FM", "CM")
        },
        "LC_kg": json_number(r.LC_kg, 6),
        "constants": r.constants,
        "inputs": _floats(asdict(n.inputs)),
        "horizontal_from_posture": n.horizontal_from_posture,
        "vertical_from_posture": n.vertical_from_posture,
        "load_from_tool": n.load_from_tool,
        "hands": list(n.hands),
    }


def scores_json(s: AssessmentScores) -> JsonObject:
    """The ``scores`` key (``docs/assessment.md``)."""
    scored = side_scores_json(s.scored)
    return {
        "side": s.side,
        "side_reason": s.side_reason,
        "rula": scored["rula"],
        "reba": scored["reba"],
        "angles": scored["angles"],
        "other_side": side_scores_json(s.other_side),
        "niosh": None if s.niosh is None else niosh_json(s.niosh),
        "load_kg": json_number(s.load_kg, 4),
        "load_source": s.load_source,
        "static_posture": s.static_posture,
        "static_source": s.static_source,
    }


def posture_summary_json(s: PostureSummary) -> JsonObject:
    """One posture of the comparison (an endurance of ``null`` completes the schedule)."""
    return {
        "effort": json_number(s.effort),
        "discomfort": json_number(s.discomfort),
        "balance": json_number(s.balance),
        "total_cost": json_number(s.total_cost),
        "peak_relative_load": json_number(s.peak_relative_load),
        "peak_dof": s.peak_dof,
        "critical_joint": s.critical_joint,
        "critical_dof": s.critical_dof,
        "endurance_s": json_number(s.endurance_s, 3),
        "completes": s.completes,
        "hold_endurance_s": json_number(s.hold_endurance_s, 3),
        "target_error_m": json_number(s.target_error_m, 7),
        "rula_grand_score": s.rula_grand_score,
        "reba_final_score": s.reba_final_score,
    }


def posture_comparison_json(c: PostureComparison) -> JsonObject:
    """The ``posture_comparison`` key (``docs/assessment.md``)."""
    gained = c.endurance_gained_s
    return {
        "dls": posture_summary_json(c.dls),
        "predicted": posture_summary_json(c.predicted),
        "effort_reduction": json_number(c.effort_reduction),
        "peak_relative_load_change": json_number(
            c.predicted.peak_relative_load - c.dls.peak_relative_load
        ),
        "endurance_gained_s": json_number(gained, 3),
        "only_predicted_completes": math.isinf(gained) and gained > 0,
        "hold_endurance_gained_s": json_number(c.hold_endurance_gained_s, 3),
        "weights": {
            "effort": c.weights.effort,
            "discomfort": c.weights.discomfort,
            "balance": c.weights.balance,
        },
        "iterations": c.iterations,
        "converged": c.converged,
    }


# ------------------------------------------------------------------------------ the document


def assessment_document(a: Assessment) -> JsonObject:
    """The stable JSON document of an assessment (no timings, so equal inputs are equal)."""
    return {
        "schema": ASSESSMENT_SCHEMA,
        "scenario": a.scenario_name,
        "worker": worker_json(a.worker),
        "posture": posture_json(a.posture),
        "dofs": [dof_json(d) for d in a.dofs],
        "joints": [joint_fatigue_json(j) for j in a.joints],
        "population": None if a.population is None else population_json(a.population),
        "low_back": low_back_json(a.low_back),
        "balance": balance_json(a.balance),
        "warnings": [warning_json(w) for w in a.warnings],
        "scores": None if a.scores is None else scores_json(a.scores),
        "posture_comparison": (
            None if a.posture_comparison is None else posture_comparison_json(a.posture_comparison)
        ),
        "sensitivity": [sensitivity_json(s) for s in a.sensitivity],
    }


RECORD_WRITERS: Mapping[type, Callable[[Any], Any]] = {
    Assessment: assessment_document,
    WorkerSummary: worker_json,
    PostureResult: posture_json,
    LowBackResult: low_back_json,
    BalanceResult: balance_json,
    AssessmentWarning: warning_json,
    DofResult: dof_json,
    ModelOutcome: model_outcome_json,
    JointFatigue: joint_fatigue_json,
    SubgroupResult: subgroup_json,
    PopulationResult: population_json,
    StrengthSensitivity: sensitivity_json,
    RulaOutcome: rula_json,
    RebaOutcome: reba_json,
    SideScores: side_scores_json,
    NioshOutcome: niosh_json,
    AssessmentScores: scores_json,
    PostureSummary: posture_summary_json,
    PostureComparison: posture_comparison_json,
}
"""The JSON writer of each record type of an assessment."""


def record_writer(record: Any) -> Callable[[Any], Any] | None:
    """The JSON writer of ``record``'s type (or of its nearest base class that has one)."""
    for cls in type(record).__mro__:
        if cls in RECORD_WRITERS:
            return RECORD_WRITERS[cls]
    return None


def record_json(record: Any) -> Any:
    """The JSON form of any record of an assessment, as it appears in the document.

    Raises:
        TypeError: ``record`` is not one of :data:`RECORD_WRITERS`' types.
    """
    writer = record_writer(record)
    if writer is None:
        known = ", ".join(sorted(t.__name__ for t in RECORD_WRITERS))
        raise TypeError(f"no JSON writer for {type(record).__name__}; records are {known}")
    return writer(record)
