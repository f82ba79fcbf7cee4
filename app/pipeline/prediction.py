"""The ``predict`` posture mode: the least-effort posture with the task's targets kept.

``resolve_task_posture`` is what the assessment calls for every posture (the worker's and the
population grid's). In ``dls`` mode it is :func:`~app.pipeline.posture.resolve_posture`. In
``predict`` mode it makes the same DLS solve (same start, IK options and balance point) and then
:func:`human_model.ik.predict_posture` from it, which minimises
``w_E E + w_D D + w_B B`` (effort, discomfort, balance: ``docs/posture-prediction.md``) over the
postures that keep the targets and the feet. A stored posture or a task without targets has
nothing to predict: it is used as in ``dls`` mode.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
import pinocchio as pin

from app.scenario.schema import PostureSpec, TaskSpec
from fatigue import max_endurance_time_min
from human_model import HumanModel
from human_model.ik import IKOptions, IKTarget, PredictionWeights, TaskResidual, predict_posture
from human_model.kinematics import KinematicSnapshot, KinematicState, kinematics_of
from human_model.loads import HandLoad
from human_model.strength import JointStrengthModel

from .posture import (
    IK_OPTIONS,
    ResolvedPosture,
    balance_target_xy,
    ik_targets,
    resolve_posture,
    snapshot_of,
    solve_start,
)

SECONDS_PER_MINUTE = 60.0


def prediction_weights(task: TaskSpec) -> PredictionWeights:
    """The task's cost weights as :class:`human_model.ik.PredictionWeights`."""
    w = task.prediction_weights
    return PredictionWeights(effort=w.effort, discomfort=w.discomfort, balance=w.balance)


def predicts(task: TaskSpec, stored: PostureSpec | None) -> bool:
    """Whether the task's posture is predicted: ``predict`` mode, targets, and a posture to solve.

    A stored posture is solved only with ``solve_targets`` (its locks kept); else it is used.
    """
    solvable = stored is None or stored.solve_targets
    return task.posture_mode == "predict" and solvable and bool(task.targets)


def resolve_task_posture(
    human: HumanModel,
    task: TaskSpec,
    stored: PostureSpec | None,
    *,
    strength: JointStrengthModel,
    strength_z: float,
    q_start: np.ndarray | None = None,
    loads: Sequence[HandLoad] = (),
    ik_options: IKOptions = IK_OPTIONS,
) -> ResolvedPosture:
    """The posture of the task in its ``posture_mode``.

    Args:
        human: The worker's model.
        task: The task (targets, mode, weights).
        stored: A stored posture (used as is, in either mode, unless it is to be solved from:
            ``solve_targets``, its locks held).
        strength: The worker's strength model (the effort divides each torque by it).
        strength_z: The worker's strength z-score.
        q_start: Start of the DLS solve (default: neutral).
        loads: Tool weight and hand loads.
        ik_options: The DLS settings; their tolerances are the ones the prediction keeps.

    Returns:
        ``dls``: :func:`resolve_posture`'s posture. ``predict``: source ``"predicted"``, ``q``
        the predicted posture, ``ik`` the DLS solve it started from and ``prediction`` the
        :class:`~human_model.ik.PredictionResult`.
    """
    if not predicts(task, stored):
        return resolve_posture(human, task, stored, q_start, loads, ik_options)
    targets = ik_targets(task)
    start, ik_options = solve_start(human, stored, q_start, ik_options)
    result = predict_posture(
        human,
        start,
        targets,
        loads=loads,
        strength=strength,
        strength_z=strength_z,
        weights=prediction_weights(task),
        ik_options=ik_options,
        com_target_xy=balance_target_xy(human, targets, start, loads),
    )
    return ResolvedPosture(
        result.q,
        "predicted",
        result.ik,
        result,
        locked_dofs=ik_options.locked_dofs,
        snapshot=snapshot_of(human, result.q),
    )


def _rotation_angle_rad(a: np.ndarray, b: np.ndarray) -> float:
    """Angle of the rotation ``a^T b``: ``|log3(a^T b)|``, radians."""
    return float(np.linalg.norm(pin.log3(a.T @ b)))


def posture_residuals(
    human: HumanModel,
    q: KinematicSnapshot | np.ndarray,
    targets: Mapping[str, IKTarget],
    roles: Mapping[str, str],
    q_start: np.ndarray,
) -> Mapping[str, TaskResidual]:
    """Residuals of the DLS solve's tasks (``roles``: effector to role) at posture ``q``.

    ``q`` is the posture's kinematic snapshot (or its configuration).

    A target: distance of the effector from the target position and angle from the target
    orientation (0 without one). A held foot (``support``) or another held effector: distance
    and angle from where it stands in ``q_start``, which is where the prediction holds it when
    the DLS could keep it there. Tasks that are not effectors (the DLS's centre-of-mass aim,
    which the prediction replaces by its balance term) are left out.
    """
    out = {}
    kin = kinematics_of(human, q)
    start: KinematicState | None = None
    for name, role in roles.items():
        if name not in human.effector_names:
            continue
        now = kin.frame_placement(human.frame_id(name))
        target = targets.get(name)
        if role == "target" and target is not None:
            pos = float(np.linalg.norm(now.translation - target.position_m))
            rot = (
                0.0
                if target.rotation is None
                else _rotation_angle_rad(target.rotation, now.rotation)
            )
        else:
            start = start if start is not None else kinematics_of(human, q_start)
            ref = start.frame_placement(human.frame_id(name))
            pos = float(np.linalg.norm(now.translation - ref.translation))
            rot = _rotation_angle_rad(ref.rotation, now.rotation)
        out[name] = TaskResidual(pos, rot, role)
    return MappingProxyType(out)


def hold_endurance_s(relative_load: float, m_min: float) -> float:
    r"""Ma endurance of a load held without a break: ``MET = -ln(f) / (k f)``, ``k = 1/m``, s.

    Infinite for ``f <= 0`` (nothing to hold), 0 for ``f >= 1`` (the load exceeds the strength).
    """
    f = float(relative_load)
    if not f > 0.0:
        return math.inf
    if f >= 1.0:
        return 0.0
    return float(max_endurance_time_min(f, 1.0 / m_min)) * SECONDS_PER_MINUTE


def endurance_gain_s(before_s: float, after_s: float) -> float:
    """Endurance gained, ``after - before``, s.

    ``inf`` when only ``after`` completes, ``-inf`` when only ``before`` does, 0 when both do.
    """
    if math.isinf(before_s) and math.isinf(after_s):
        return 0.0
    return after_s - before_s


@dataclass(frozen=True)
class PostureSummary:
    """One posture of the comparison: its cost, peak load, critical joint and endurance."""

    effort: float
    """``E = sum (tau_i / S_i)^2`` over the 28 DOF (:class:`human_model.ik.PostureCost`)."""
    discomfort: float
    """``D`` of the prediction's cost."""
    balance: float
    """``B`` of the prediction's cost."""
    total_cost: float
    """``w_E E + w_D D + w_B B``."""
    peak_relative_load: float
    """Highest ``|tau| / S_worker`` over the DOF (the Results table's % of strength / 100)."""
    peak_dof: str
    """The DOF with that load."""
    critical_joint: str
    """The most loaded anatomical joint (``Assessment.joints[0]`` of this posture)."""
    critical_dof: str
    """Its most loaded DOF."""
    endurance_s: float
    """Ma endurance of the critical joint over the schedule, s; ``inf`` completes."""
    hold_endurance_s: float
    """Ma endurance of the critical joint's load held continuously, ``-ln f / (k f)``, s."""
    target_error_m: float
    """Largest distance of a targeted effector from its target, metres."""
    rula_grand_score: int
    """RULA grand score of this posture (the scored side)."""
    reba_final_score: int
    """REBA score of this posture (the scored side)."""

    @property
    def completes(self) -> bool:
        """Whether the critical joint lasts the schedule (Ma)."""
        return math.isinf(self.endurance_s)


@dataclass(frozen=True)
class PostureComparison:
    """The ``predict`` mode against plain DLS, for the same worker, task and targets."""

    dls: PostureSummary
    """The DLS posture (what ``dls`` mode assesses)."""
    predicted: PostureSummary
    """The predicted posture (what this assessment assesses)."""
    dls_q: np.ndarray = field(repr=False)
    """The DLS configuration, size ``nq``."""
    weights: PredictionWeights = PredictionWeights()  # noqa: RUF009 - frozen, immutable
    """The cost weights used."""
    iterations: int = 0
    """Levenberg-Marquardt trials of the prediction."""
    converged: bool = True
    """The DLS met its targets and the prediction's cost stopped decreasing."""

    @property
    def effort_reduction(self) -> float:
        """``1 - E_predicted / E_dls`` (0 when the DLS posture has no effort)."""
        if self.dls.effort <= 0.0:
            return 0.0
        return 1.0 - self.predicted.effort / self.dls.effort

    @property
    def endurance_gained_s(self) -> float:
        """Critical-joint Ma endurance over the schedule, predicted - DLS, s.

        ``inf``: only the predicted posture completes; 0: both complete.
        """
        return endurance_gain_s(self.dls.endurance_s, self.predicted.endurance_s)

    @property
    def hold_endurance_gained_s(self) -> float:
        """Continuous-hold endurance of the critical joint, predicted - DLS, s."""
        return endurance_gain_s(self.dls.hold_endurance_s, self.predicted.hold_endurance_s)
