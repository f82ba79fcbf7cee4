"""The posture of an assessment: stored angles, or IK from the task's targets."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from app.scenario.schema import PostureSpec, TaskSpec
from human_model import HumanModel
from human_model.balance import balanced_com_xy
from human_model.ik import (
    IKOptions,
    IKResult,
    IKTarget,
    PredictionResult,
    solve_ik,
)
from human_model.kinematics import (
    STATICS_JACOBIAN_FRAMES,
    KinematicSnapshot,
    frame_origins_m,
)
from human_model.loads import HandLoad
from human_model.model import BASE_NQ, FOOT_EFFECTORS
from human_model.transforms import wxyz_to_xyzw


@dataclass(frozen=True)
class ResolvedPosture:
    """Where the posture came from and how well the targets were met."""

    q: np.ndarray
    """Configuration, size ``nq``."""
    source: str
    """``"stored"``, ``"ik"``, ``"predicted"`` or ``"neutral"`` (no targets and no stored
    posture)."""
    ik: IKResult | None
    """The IK (DLS) result when the posture was solved; in ``predict`` mode the DLS posture
    the prediction started from."""
    prediction: PredictionResult | None = None
    """The posture prediction, in ``predict`` mode (``q`` is then its posture)."""
    locked_dofs: tuple[str, ...] = ()
    """DOF the IK held at their stored angle (a stored posture solved with locks)."""
    snapshot: KinematicSnapshot = field(kw_only=True, repr=False, compare=False)
    """Kinematics of ``q``, computed once (the IK's final state when solved): the statics,
    scores and scene read it."""


def snapshot_of(human: HumanModel, q: np.ndarray) -> KinematicSnapshot:
    """The kinematic snapshot of ``q``, with the Jacobians the statics read.

    For the postures the IK did not leave a snapshot of: stored, neutral, predicted.
    """
    return KinematicSnapshot.from_q(human, q, jacobian_frames=STATICS_JACOBIAN_FRAMES)


def ik_targets(task: TaskSpec) -> dict[str, IKTarget]:
    """The task's targets as IK targets."""
    return {
        name: IKTarget(
            position=t.position_m,
            orientation_wxyz=t.orientation_wxyz,
            position_weight=t.position_weight,
            orientation_weight=t.orientation_weight,
        )
        for name, t in task.targets.items()
    }


def stored_q(human: HumanModel, posture: PostureSpec) -> np.ndarray:
    """Configuration of a stored posture (unlisted DOF at neutral; angles clamped to limits)."""
    q = human.q_neutral()
    for name, deg in posture.angles_deg.items():
        q[human.dof_q_index(name)] = math.radians(deg)
    if posture.pelvis_position_m is not None:
        q[:3] = posture.pelvis_position_m
    if posture.pelvis_orientation_wxyz is not None:
        quat = wxyz_to_xyzw(np.array(posture.pelvis_orientation_wxyz))
        q[3:BASE_NQ] = quat / np.linalg.norm(quat)
    return human.clamp_to_limits(q)


IK_OPTIONS = IKOptions(hold_hands_and_head=False)
"""The pipeline's IK: feet held, targets met, the centre of mass balanced against the loads,
and untargeted limbs kept near their posture by the null-space pull (not frozen in space,
which would contort the trunk and legs)."""


def balance_target_xy(
    human: HumanModel,
    targets: dict[str, IKTarget],
    start: np.ndarray,
    loads: Sequence[HandLoad] = (),
) -> np.ndarray:
    """The centre-of-mass floor point the IK aims at, metres (x, y).

    The support centre of the feet in ``start`` (moved half-way with a targeted foot), shifted
    so that the loads at the target positions (effectors without a target: where ``start``
    has them) put the centre of pressure on it: :func:`human_model.balance.balanced_com_xy`.

    One forward kinematics of ``start`` and the placements of the frames read (the feet, the
    loaded effectors without a target), not a whole kinematic snapshot.
    """
    frames = list(FOOT_EFFECTORS)
    frames += [
        ld.effector for ld in loads if ld.effector not in targets and ld.effector not in frames
    ]
    where = frame_origins_m(human, start, frames)
    right, left = (where[foot] for foot in FOOT_EFFECTORS)
    centre = 0.5 * (right[:2] + left[:2])  # human_model.support.support_centre_xy
    for foot in FOOT_EFFECTORS:
        if foot in targets:
            centre = centre + 0.5 * (targets[foot].position_m[:2] - where[foot][:2])
    positions = {name: t.position_m for name, t in targets.items()}
    for load in loads:
        if load.effector not in positions:
            positions[load.effector] = where[load.effector]
    return balanced_com_xy(human, loads, positions, centre)


def resolve_posture(
    human: HumanModel,
    task: TaskSpec,
    stored: PostureSpec | None,
    q_start: np.ndarray | None = None,
    loads: Sequence[HandLoad] = (),
    ik_options: IKOptions = IK_OPTIONS,
) -> ResolvedPosture:
    """The stored posture when given, else IK on the targets from ``q_start`` (neutral).

    A stored posture with ``solve_targets`` (and targets to solve) is the start of the IK
    instead, its ``locked_dofs`` held (:func:`solve_start`).

    The IK balances the body: the centre of mass is aimed (third priority) at the point that
    puts the centre of pressure between the feet given the loads at the target positions
    (:func:`balance_target_xy`). This is the ``dls`` posture mode; ``predict`` starts from it
    (:func:`app.pipeline.prediction.resolve_task_posture`).
    """
    targets = ik_targets(task)
    if stored is not None and not (stored.solve_targets and targets):
        q = stored_q(human, stored)
        return ResolvedPosture(q, "stored", None, snapshot=snapshot_of(human, q))
    if not targets:
        q = human.q_neutral()
        return ResolvedPosture(q, "neutral", None, snapshot=snapshot_of(human, q))
    start, ik_options = solve_start(human, stored, q_start, ik_options)
    com_xy = balance_target_xy(human, targets, start, loads)
    result = solve_ik(human, start, targets, ik_options, com_target_xy=com_xy)
    return ResolvedPosture(
        result.q, "ik", result, locked_dofs=ik_options.locked_dofs, snapshot=result.snapshot
    )


def solve_start(
    human: HumanModel,
    stored: PostureSpec | None,
    q_start: np.ndarray | None,
    ik_options: IKOptions,
) -> tuple[np.ndarray, IKOptions]:
    """Where a target solve starts, and its settings, given a stored posture to solve from.

    Without a stored posture: ``q_start`` (neutral by default) and ``ik_options``. With one
    (``solve_targets``): the stored posture, or ``q_start`` with the locked angles set to the
    stored ones when a warm start is given; the options hold ``stored.locked_dofs``.
    """
    if stored is None:
        return (human.q_neutral() if q_start is None else q_start), ik_options
    held = stored_q(human, stored)
    if q_start is None:
        start = held
    else:
        start = np.array(q_start, dtype=float)
        for name in stored.locked_dofs:
            i = human.dof_q_index(name)
            start[i] = held[i]
    return start, replace(ik_options, locked_dofs=tuple(stored.locked_dofs))


UNREACHED_M = 0.005
"""A target missed by more than this (metres) is reported as unreachable."""
