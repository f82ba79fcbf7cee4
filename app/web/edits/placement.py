"""Edits of where things are: effector targets, workstation objects, the recorded motion."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from app.scenario import Scenario
from app.scenario.schema import (
    MeshObjectSpec,
    MotionSpec,
    TargetSpec,
)

from .revalidation import revalidated, study_data
from .values import (
    DRAGGABLE_EFFECTORS,
    WORKSPACE_MAX_M,
    WORKSPACE_MIN_M,
    InvalidEditError,
    bounded_int,
    choice,
    clamp_float,
    clamp_position,
    three_items,
    unit_quaternion,
)


def with_target(scenario: Scenario, effector: str, position: Any) -> Scenario:
    """Move (or add) one effector target, so the IK runs.

    A posture taken as it is (stored, not solved) is dropped; one solved from with locks
    (``solve_targets``, set in the Posture panel) is kept, so the locked joints stay put.
    """
    effector = choice(effector, DRAGGABLE_EFFECTORS, "effector")
    pos = clamp_position(position, f"{effector} target")
    targets: dict[str, TargetSpec] = {str(k): v for k, v in scenario.task.targets.items()}
    old = targets.get(effector)
    targets[effector] = (
        old.model_copy(update={"position_m": pos}) if old else TargetSpec(position_m=pos)
    )
    task = scenario.task.model_copy(update={"targets": targets})
    posture = scenario.posture
    kept = posture if posture is not None and posture.solve_targets else None
    return scenario.model_copy(update={"task": task, "posture": kept})


def with_target_pose(scenario: Scenario, effector: str, position: Any, wxyz: Any) -> Scenario:
    """Move (or add) one effector target with a world orientation (w, x, y, z)."""
    moved = with_target(scenario, effector, position)
    name = choice(effector, DRAGGABLE_EFFECTORS, "effector")
    q = unit_quaternion(wxyz, f"{name} target orientation")
    targets = dict(moved.task.targets)
    targets[name] = targets[name].model_copy(update={"orientation_wxyz": q})  # type: ignore[index]
    task = moved.task.model_copy(update={"targets": targets})
    return moved.model_copy(update={"task": task})


def with_gizmo_pose(scenario: Scenario, effector: str, position: Any, wxyz: Any) -> Scenario:
    """A target gizmo's drag: its position, and its orientation when the target has one.

    A position-only target ignores the gizmo's rotation (its rotate rings are hidden).
    """
    target = scenario.task.targets.get(effector)  # type: ignore[call-overload]
    if target is not None and target.orientation_wxyz is not None:
        return with_target_pose(scenario, effector, position, wxyz)
    return with_target(scenario, effector, position)


def with_object_pose(scenario: Scenario, index: Any, position: Any, wxyz: Any) -> Scenario:
    """Place workstation object ``index`` (clamped into the workspace)."""
    objects = list(scenario.workstation.objects)
    i = bounded_int(index, 0, max(len(objects) - 1, 0), "object index")
    if not objects:
        raise InvalidEditError("there is no workstation object to place")
    obj = objects[i].model_copy(
        update={
            "position_m": clamp_position(position, f"{objects[i].name} position"),
            "orientation_wxyz": unit_quaternion(wxyz, f"{objects[i].name} orientation"),
        }
    )
    objects[i] = obj
    ws = scenario.workstation.model_copy(update={"objects": objects})
    return scenario.model_copy(update={"workstation": ws})


def with_object(scenario: Scenario, obj: MeshObjectSpec) -> Scenario:
    """Add a workstation object (its name made unique)."""
    names = {o.name for o in scenario.workstation.objects}
    name, k = obj.name, 2
    while name in names:
        name = f"{obj.name[:70]} {k}"
        k += 1
    objects = [*scenario.workstation.objects, obj.model_copy(update={"name": name})]
    data = study_data(scenario)
    data["workstation"]["objects"] = [o.model_dump(mode="python") for o in objects]
    return revalidated(scenario, data)


def with_objects_moved(scenario: Scenario, indices: Sequence[int], delta_m: Any) -> Scenario:
    """Translate several workstation objects by the same offset (each clamped)."""
    dx = clamp_position_delta(delta_m)
    objects = list(scenario.workstation.objects)
    for i in indices:
        if not 0 <= i < len(objects):
            raise InvalidEditError(f"object index {i} out of range")
        p = objects[i].position_m
        moved = clamp_position((p[0] + dx[0], p[1] + dx[1], p[2] + dx[2]), objects[i].name)
        objects[i] = objects[i].model_copy(update={"position_m": moved})
    ws = scenario.workstation.model_copy(update={"objects": objects})
    return scenario.model_copy(update={"workstation": ws})


def clamp_position_delta(delta_m: Any) -> tuple[float, float, float]:
    """An offset, each coordinate clamped to the size of the workspace."""
    items = three_items(delta_m, "offset")
    spans = [hi - lo for lo, hi in zip(WORKSPACE_MIN_M, WORKSPACE_MAX_M, strict=True)]
    x, y, z = (clamp_float(c, -s, s, "offset") for c, s in zip(items, spans, strict=True))
    return (x, y, z)


def with_motion(scenario: Scenario, motion: MotionSpec | None) -> Scenario:
    """The study with ``task.motion`` replaced (None: no recorded motion)."""
    task = scenario.task.model_copy(update={"motion": motion})
    return revalidated(scenario, study_data(scenario.model_copy(update={"task": task})))


# --------------------------------------------------------------- posture mode and scores
