"""The named stages of :func:`app.pipeline.assess` that work on one posture.

``assess`` runs them in order: posture, statics, strength, scores, fatigue (then the
population, the predict-mode comparison and the warnings, in their own modules). Each takes
the body ``human`` and the configuration ``q`` (or what an earlier stage made of them) and
returns a frozen record, so each can be run and tested alone.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from types import MappingProxyType

import numpy as np

from app.scenario.schema import PostureSpec, ScheduleSpec, TaskSpec
from human_model import HumanModel
from human_model.dynamics import HandLoad, StaticAnalysis, static_analysis
from human_model.kinematics import KinematicSnapshot
from human_model.skeleton import DofSpec
from human_model.strength import (
    DofStrengths,
    JointStrengthModel,
    StrengthEstimate,
    percent_capable,
    worker_strength_Nm,
)

from .posture import ResolvedPosture, ik_targets
from .prediction import posture_residuals, resolve_task_posture
from .records import AssessmentWarning, DofResult, JointFatigue, PostureResult, WorkerSummary
from .scores import AssessmentScores, assessment_scores
from .sensitivity import StrengthSensitivity, critical_joint_fatigue
from .worker_profile import ResolvedWorker

N_CRITICAL_JOINTS = 3
"""How many of the most loaded anatomical joints get fatigue curves."""


def task_loads(task: TaskSpec) -> list[HandLoad]:
    """The tool's weight and the hand loads of a task, as hand loads for the dynamics."""
    loads = [
        HandLoad(h.effector, force_N=h.force_N, moment_Nm=h.moment_Nm) for h in task.hand_loads
    ]
    if task.tool is not None and task.tool.mass_kg > 0:
        loads.append(
            HandLoad(task.tool.hand, mass_kg=task.tool.mass_kg, com_offset_m=task.tool.com_offset_m)
        )
    return loads


def posture_stage(
    human: HumanModel,
    task: TaskSpec,
    stored: PostureSpec | None,
    worker: ResolvedWorker,
    strength_model: JointStrengthModel,
    loads: Sequence[HandLoad],
) -> ResolvedPosture:
    """The worker's posture of the task, in its ``posture_mode`` (DLS, predicted or stored)."""
    return resolve_task_posture(
        human,
        task,
        stored,
        strength=strength_model,
        strength_z=worker.strength_z,
        loads=loads,
    )


def statics_stage(
    human: HumanModel, q: KinematicSnapshot | np.ndarray, loads: Sequence[HandLoad]
) -> StaticAnalysis:
    """Static torques, balance and low-back load of posture ``q`` under ``loads``.

    :func:`human_model.dynamics.static_analysis` on the calling thread's model data; ``q`` is
    the posture's kinematic snapshot (read, not recomputed) or its configuration.
    """
    return static_analysis(human, q, list(loads), data=human.thread_data())


def dof_groups(human: HumanModel) -> Mapping[str, str]:
    """DOF name to anatomical joint group (``r_elbow_flexion`` -> ``r_elbow``), built once."""
    dofs = human.dofs
    known = _DOF_GROUPS.get(id(dofs))
    if known is None or known[0] is not dofs:
        known = (dofs, MappingProxyType({s.name: s.group for s in dofs}))
        if len(_DOF_GROUPS) >= 64:  # bounded (every model shares one DOF table in practice)
            _DOF_GROUPS.clear()
        _DOF_GROUPS[id(dofs)] = known
    return known[1]


_DOF_GROUPS: dict[int, tuple[tuple[DofSpec, ...], Mapping[str, str]]] = {}
"""``id(human.dofs)`` to (the tuple, kept alive so the id stays its own; its groups)."""


def dof_rows(
    human: HumanModel,
    static: StaticAnalysis,
    strengths: DofStrengths,
    worker: ResolvedWorker,
) -> tuple[DofResult, ...]:
    """One results row per DOF: torque against the worker's strength, all DOF at once.

    ``S_worker = mu + z sigma`` (clipped, :func:`human_model.strength.worker_strength_from`),
    ``relative_load = |tau| / S_worker`` and the population's % capable ``Phi((mu - |tau|) /
    sigma)`` (:func:`human_model.strength.percent_capable`), each one numpy expression over
    the ``strengths`` of every DOF (:meth:`JointStrengthModel.estimate_many`). The same
    numbers as :func:`dof_rows_reference`, DOF by DOF.
    """
    names = strengths.dof_names
    torque = np.array([static.torques[name] for name in names])
    s_worker = strengths.worker_strength_Nm(worker.strength_z)
    relative = (np.abs(torque) / s_worker).tolist()
    capable = strengths.percent_capable(torque).tolist()
    groups = dof_groups(human)
    return tuple(
        DofResult(
            name=name,
            group=groups[name],
            torque_Nm=tau,
            direction=t.direction_label,
            strength_mean_Nm=mean,
            strength_sd_Nm=sd,
            worker_strength_Nm=s,
            relative_load=rel,
            percent_capable=cap,
            strength_confidence=t.confidence,
            strength_source=t.source,
            strength_uncertainty_fraction=t.mean_uncertainty_fraction,
        )
        for name, tau, t, mean, sd, s, rel, cap in zip(
            names,
            torque.tolist(),
            strengths.templates,
            strengths.mean_Nm.tolist(),
            strengths.sd_Nm.tolist(),
            s_worker.tolist(),
            relative,
            capable,
            strict=True,
        )
    )


def dof_rows_reference(
    human: HumanModel,
    static: StaticAnalysis,
    strengths: Mapping[str, StrengthEstimate],
    worker: ResolvedWorker,
) -> tuple[DofResult, ...]:
    """:func:`dof_rows` DOF by DOF with scalar calls: the reference the tests compare against."""
    groups = {s.name: s.group for s in human.dofs}
    rows = []
    for name in human.dof_names:
        torque = static.torques[name]
        est = strengths[name]
        s_worker = float(worker_strength_Nm(est, worker.strength_z))
        rows.append(
            DofResult(
                name=name,
                group=groups[name],
                torque_Nm=torque,
                direction=est.direction_label,
                strength_mean_Nm=est.mean_Nm,
                strength_sd_Nm=est.sd_Nm,
                worker_strength_Nm=s_worker,
                relative_load=abs(torque) / s_worker,
                percent_capable=float(percent_capable(torque, est.mean_Nm, est.sd_Nm)),
                strength_confidence=est.confidence,
                strength_source=est.source,
                strength_uncertainty_fraction=est.mean_uncertainty_fraction,
            )
        )
    return tuple(rows)


def strength_stage(
    human: HumanModel,
    static: StaticAnalysis,
    angles: Mapping[str, float],
    strength_model: JointStrengthModel,
    worker: ResolvedWorker,
) -> tuple[DofResult, ...]:
    """The results rows: each DOF's torque against its strength at the posture's ``angles``.

    The strength of a DOF depends on the direction of its torque and on the joint angles
    (:meth:`human_model.strength.JointStrengthModel.estimate_many`, all DOF at once); see
    :func:`dof_rows`.
    """
    names = human.dof_names
    torque = np.array([static.torques[name] for name in names])
    return dof_rows(human, static, strength_model.estimate_many(names, torque, angles), worker)


def strength_stage_reference(
    human: HumanModel,
    static: StaticAnalysis,
    angles: Mapping[str, float],
    strength_model: JointStrengthModel,
    worker: ResolvedWorker,
) -> tuple[DofResult, ...]:
    """:func:`strength_stage` with the scalar :meth:`JointStrengthModel.estimate_all` path."""
    strengths = strength_model.estimate_all(dict(static.torques), dict(angles))
    return dof_rows_reference(human, static, strengths, worker)


def scores_stage(
    human: HumanModel, q: KinematicSnapshot | np.ndarray, task: TaskSpec, rows: Sequence[DofResult]
) -> tuple[AssessmentScores, list[AssessmentWarning]]:
    """RULA, REBA and NIOSH of posture ``q`` and their warnings (:func:`assessment_scores`)."""
    return assessment_scores(human, q, task, rows)


def critical_rows(rows: Sequence[DofResult]) -> list[DofResult]:
    """Most loaded DOF of each anatomical joint, the top :data:`N_CRITICAL_JOINTS` joints.

    Joints with no load (relative load <= 1e-6) are left out, but one row is always returned.
    """
    best: dict[str, DofResult] = {}
    for row in rows:
        if row.group not in best or row.relative_load > best[row.group].relative_load:
            best[row.group] = row
    ranked = sorted(best.values(), key=lambda r: r.relative_load, reverse=True)
    return [r for r in ranked[:N_CRITICAL_JOINTS] if r.relative_load > 1e-6] or ranked[:1]


def fatigue_stage(
    critical: Sequence[DofResult], schedule: ScheduleSpec, worker: ResolvedWorker
) -> tuple[tuple[JointFatigue, ...], tuple[StrengthSensitivity, ...]]:
    """Fatigue curves of the critical joints over the schedule, and their strength sensitivity.

    All joints and both strength ends in one call (the schedule flattened once, one Ma array,
    the 3CC in closed form): :func:`~app.pipeline.sensitivity.critical_joint_fatigue`.
    """
    joints, sensitivity = critical_joint_fatigue(critical, schedule, worker.m_min, worker.R_per_min)
    return tuple(joints), tuple(sensitivity)


def worker_summary(worker: ResolvedWorker, strength_model: JointStrengthModel) -> WorkerSummary:
    """The ``worker`` record of the assessment."""
    anthro = worker.anthropometry
    return WorkerSummary(
        sex=anthro.sex,
        stature_m=anthro.stature_m,
        mass_kg=anthro.mass_kg,
        age_years=worker.age_years,
        strength_z=worker.strength_z,
        strength_table=strength_model.tables.label,
        fatigue_resistance_min=worker.m_min,
        fatigue_resistance_source=worker.fatigue_resistance_source,
        recovery_R_per_min=worker.R_per_min,
        recovery_is_assumption=worker.R_is_assumption,
    )


def posture_result(
    human: HumanModel, task: TaskSpec, posture: ResolvedPosture, angles: Mapping[str, float]
) -> PostureResult:
    """The ``posture`` record: source, angles (degrees), pelvis and, after IK, the residuals.

    A predicted posture's residuals are measured again at the predicted configuration
    (:func:`app.pipeline.prediction.posture_residuals`); the DLS's are its own.
    """
    x, y, z = (float(c) for c in posture.q[:3])
    angles_deg = {n: math.degrees(a) for n, a in angles.items()}
    if posture.ik is None:
        return PostureResult(posture.source, task.posture_mode, angles_deg, (x, y, z))
    residuals = posture.ik.residuals
    if posture.prediction is not None:
        residuals = posture_residuals(
            human,
            posture.snapshot,
            ik_targets(task),
            {n: r.role for n, r in residuals.items()},
            human.q_neutral(),
        )
    return PostureResult(
        source=posture.source,
        mode=task.posture_mode,
        angles_deg=angles_deg,
        pelvis_position_m=(x, y, z),
        converged=posture.ik.converged,
        iterations=posture.ik.iterations,
        residuals=dict(residuals),
        locked_dofs=posture.locked_dofs,
    )
