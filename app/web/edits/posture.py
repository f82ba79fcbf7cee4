"""Edits of the posture the designer sets by hand: joint angles, locks, hand orientation.

The Posture panel's model, in the scenario's terms (:class:`~app.scenario.schema.PostureSpec`):

* a slider sets one DOF's angle and **locks** it there: the posture becomes a stored posture
  solved from (``solve_targets``), the DOF listed in ``locked_dofs`` with its angle in
  ``angles_deg``; the IK then meets the targets with the other DOF. With no targets the locked
  angles (others neutral) are the posture;
* a lock box holds a DOF (or a joint, a limb, the trunk) at the angle it has now, or frees it;
* a reset frees one joint or every joint, back to the solved posture (no lock left: no stored
  posture);
* a plain stored posture (``solve_targets`` false, e.g. from a file) is edited in place: a
  slider sets its angle, nothing is solved.

Only locked DOF are stored, so a saved study is re-assessed to the same posture.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from app.scenario import Scenario
from app.scenario.schema import PostureSpec
from human_model.skeleton import dof_specs

from .placement import with_target_pose
from .values import InvalidEditError, bounded_float, choice

HANDS = ("right_hand", "left_hand")
"""Effectors whose target orientation the designer can set with a rotate gizmo."""

BODY_PARTS: dict[str, tuple[str, ...]] = {
    "trunk": ("lumbar", "thoracic"),
    "head and neck": ("neck",),
    "right arm": ("r_shoulder", "r_elbow"),
    "left arm": ("l_shoulder", "l_elbow"),
    "right leg": ("r_hip", "r_knee", "r_ankle"),
    "left leg": ("l_hip", "l_knee", "l_ankle"),
}
"""Body part to its joints (the DOF groups of ``assets/data/skeleton_anatomy.csv``)."""


def limits_deg() -> dict[str, tuple[float, float]]:
    """DOF name to its (lower, upper) limit in degrees."""
    return {s.name: (math.degrees(s.lower_rad), math.degrees(s.upper_rad)) for s in dof_specs()}


def joint_dofs() -> dict[str, tuple[str, ...]]:
    """Joint (DOF group) to its DOF names, in the model's order."""
    out: dict[str, list[str]] = {}
    for spec in dof_specs():
        out.setdefault(spec.group, []).append(spec.name)
    return {joint: tuple(names) for joint, names in out.items()}


def part_dofs(part: str) -> tuple[str, ...]:
    """The DOF of a body part (:data:`BODY_PARTS`).

    Raises:
        InvalidEditError: Unknown part.
    """
    part = choice(part, tuple(BODY_PARTS), "body part")
    joints = joint_dofs()
    return tuple(d for joint in BODY_PARTS[part] for d in joints[joint])


def locked_dofs(scenario: Scenario) -> tuple[str, ...]:
    """The DOF the study holds at a set angle (empty without a solved stored posture)."""
    posture = scenario.posture
    if posture is None or not posture.solve_targets:
        return ()
    return tuple(posture.locked_dofs)


def _solved_posture(
    scenario: Scenario, angles_deg: Mapping[str, float], locked: Sequence[str]
) -> Scenario:
    """The study with ``locked`` held at ``angles_deg`` (no lock left: no stored posture)."""
    old = scenario.posture
    names = [d for d in limits_deg() if d in set(locked)]  # the model's order, no repeats
    if not names:
        return scenario.model_copy(update={"posture": None})
    posture = PostureSpec(
        angles_deg={d: float(angles_deg[d]) for d in names},
        pelvis_position_m=None if old is None else old.pelvis_position_m,
        pelvis_orientation_wxyz=None if old is None else old.pelvis_orientation_wxyz,
        solve_targets=True,
        locked_dofs=names,
    )
    return scenario.model_copy(update={"posture": posture})


def with_dof_angle(scenario: Scenario, dof: Any, value_deg: Any) -> Scenario:
    """Set one DOF's angle (degrees, inside its limits) and hold it there.

    A plain stored posture gets the angle and stays as it is (nothing solved).

    Raises:
        InvalidEditError: Unknown DOF, not a number, or outside the DOF's limits.
    """
    limits = limits_deg()
    name = choice(dof, tuple(limits), "DOF")
    lo, hi = limits[name]
    angle = bounded_float(value_deg, lo - 1e-6, hi + 1e-6, f"{name} angle (deg)")
    angle = min(max(angle, lo), hi)
    posture = scenario.posture
    if posture is not None and not posture.solve_targets:
        stored = posture.model_copy(update={"angles_deg": {**posture.angles_deg, name: angle}})
        return scenario.model_copy(update={"posture": stored})
    held = dict(posture.angles_deg) if posture is not None else {}
    held[name] = angle
    return _solved_posture(scenario, held, [*locked_dofs(scenario), name])


def with_locks(
    scenario: Scenario, dofs: Sequence[str], lock: Any, angles_now_deg: Mapping[str, float]
) -> Scenario:
    """Hold ``dofs`` at the angles they have now (``lock`` true) or free them (false).

    Args:
        scenario: The study.
        dofs: DOF names (a joint's, a body part's).
        lock: True to hold, False to free.
        angles_now_deg: The assessed posture's angles, degrees (where a new lock holds).

    Raises:
        InvalidEditError: Not a bool, an unknown DOF, or no angle known for a DOF to lock.
    """
    if not isinstance(lock, bool):
        raise InvalidEditError(f"lock: {lock!r} is not true or false")
    limits = limits_deg()
    for name in dofs:
        choice(name, tuple(limits), "DOF")
    posture = scenario.posture
    if posture is not None and not posture.solve_targets:
        if not lock:
            return scenario  # nothing is locked in a posture taken as it is
        raise InvalidEditError(
            "the study's posture is stored as it is (nothing is solved); locks hold joints "
            "while the targets are solved: reset the posture first"
        )
    held = dict(posture.angles_deg) if posture is not None else {}
    locked = list(locked_dofs(scenario))
    if not lock:
        return _solved_posture(scenario, held, [d for d in locked if d not in set(dofs)])
    for name in dofs:
        if name in locked:
            continue
        if name not in angles_now_deg:
            raise InvalidEditError(f"{name}: no assessed angle to hold it at yet")
        lo, hi = limits[name]
        held[name] = min(max(float(angles_now_deg[name]), lo), hi)
        locked.append(name)
    return _solved_posture(scenario, held, locked)


def with_joint_reset(scenario: Scenario, joint: Any) -> Scenario:
    """Free one joint's DOF: back to the solved posture there.

    Raises:
        InvalidEditError: Unknown joint.
    """
    joints = joint_dofs()
    name = choice(joint, tuple(joints), "joint")
    return with_locks(scenario, joints[name], False, {})


def with_posture_reset(scenario: Scenario) -> Scenario:
    """Every joint back to the solved posture: no lock and no stored posture."""
    return scenario.model_copy(update={"posture": None})


def with_hand_orientation(
    scenario: Scenario,
    hand: Any,
    oriented: Any,
    hand_position_m: Sequence[float],
    hand_wxyz: Sequence[float],
) -> Scenario:
    """Solve a hand's target with an orientation (the rotate gizmo's), or position only.

    Turning it on keeps the target's position (a hand without a target gets one where the
    hand is now) and aims the orientation where the hand points now, so nothing jumps; the
    rotate gizmo then turns it. Turning it off drops the orientation.

    Args:
        scenario: The study.
        hand: ``right_hand`` or ``left_hand``.
        oriented: True to solve the orientation too.
        hand_position_m: Where the hand is now (world, m).
        hand_wxyz: How the hand is turned now (world, w x y z).

    Raises:
        InvalidEditError: Not a hand, not a bool, or a bad quaternion.
    """
    name = choice(hand, HANDS, "hand")
    if not isinstance(oriented, bool):
        raise InvalidEditError(f"{name} orientation: {oriented!r} is not true or false")
    target = scenario.task.targets.get(name)  # type: ignore[call-overload]
    if oriented:
        position = target.position_m if target is not None else tuple(hand_position_m)
        return with_target_pose(scenario, name, position, hand_wxyz)
    if target is None or target.orientation_wxyz is None:
        return scenario
    targets = dict(scenario.task.targets)
    targets[name] = target.model_copy(update={"orientation_wxyz": None})  # type: ignore[index]
    task = scenario.task.model_copy(update={"targets": targets})
    return scenario.model_copy(update={"task": task})
