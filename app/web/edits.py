"""Validated, clamped edits of the study: a client value in, a new immutable Scenario out.

viser only type-casts client values, so every callback goes through these functions. Each
returns a new :class:`~app.scenario.Scenario` (re-validated by pydantic) and never mutates.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from pydantic import ValidationError

from app.scenario import Scenario
from app.scenario.schema import (
    ContinuousSchedule,
    CyclesSchedule,
    HandLoadSpec,
    MeshObjectSpec,
    MotionSpec,
    SegmentSchedule,
    SegmentSpec,
    TargetSpec,
)

WORKSPACE_MIN_M = (-1.5, -2.0, 0.0)
WORKSPACE_MAX_M = (3.0, 2.0, 2.5)
"""Box that effector targets and placed objects are clamped into, metres (world frame)."""
DRAGGABLE_EFFECTORS = ("right_hand", "left_hand", "right_foot", "left_foot")
STATURE_RANGE_M = (1.2, 2.3)
MASS_RANGE_KG = (30.0, 200.0)
PERCENTILE_RANGE = (0.1, 99.9)
TOOL_MASS_RANGE_KG = (0.0, 50.0)
THRUST_RANGE_N = (0.0, 500.0)
WORK_RANGE_S = (1.0, 86400.0)
REST_RANGE_S = (0.0, 86400.0)
CYCLES_RANGE = (1, 1000)
MAX_SEGMENTS = 200


class InvalidEditError(ValueError):
    """A client value that cannot be used (not a number, unknown option, bad text)."""


def clamp_float(value: Any, lo: float, hi: float, what: str) -> float:
    """``value`` as a finite float clamped to ``[lo, hi]``.

    Raises:
        InvalidEditError: Not a number or not finite.
    """
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidEditError(f"{what}: {value!r} is not a number") from exc
    if not math.isfinite(x):
        raise InvalidEditError(f"{what}: {value!r} is not a finite number")
    return min(max(x, lo), hi)


def clamp_int(value: Any, lo: int, hi: int, what: str) -> int:
    """``value`` rounded to an integer and clamped to ``[lo, hi]``."""
    return int(round(clamp_float(value, lo, hi, what)))


def choice(value: Any, options: Sequence[str], what: str) -> str:
    """``value`` if it is one of ``options``.

    Raises:
        InvalidEditError: Anything else.
    """
    if not isinstance(value, str) or value not in options:
        raise InvalidEditError(f"{what}: {value!r} is not one of {', '.join(options)}")
    return value


def clamp_position(position: Any, what: str = "position") -> tuple[float, float, float]:
    """A 3-vector clamped into the workspace box."""
    try:
        items = list(position)
    except TypeError as exc:
        raise InvalidEditError(f"{what}: {position!r} is not a 3-vector") from exc
    if len(items) != 3:
        raise InvalidEditError(f"{what}: expected 3 coordinates, got {len(items)}")
    x, y, z = (
        clamp_float(c, lo, hi, what)
        for c, lo, hi in zip(items, WORKSPACE_MIN_M, WORKSPACE_MAX_M, strict=True)
    )
    return (x, y, z)


def unit_quaternion(wxyz: Any, what: str = "orientation") -> tuple[float, float, float, float]:
    """A finite quaternion (w, x, y, z) normalised to unit length."""
    try:
        items = [float(c) for c in wxyz]
    except (TypeError, ValueError) as exc:
        raise InvalidEditError(f"{what}: {wxyz!r} is not a quaternion") from exc
    if len(items) != 4 or not all(math.isfinite(c) for c in items):
        raise InvalidEditError(f"{what}: expected 4 finite numbers (w, x, y, z)")
    norm = math.sqrt(sum(c * c for c in items))
    if norm < 1e-6:
        raise InvalidEditError(f"{what}: zero quaternion")
    w, x, y, z = (c / norm for c in items)
    return (w, x, y, z)


def target_of(scenario: Scenario, effector: str) -> TargetSpec | None:
    """The target of ``effector``, or None."""
    for name, target in scenario.task.targets.items():
        if name == effector:
            return target
    return None


def _revalidate(scenario: Scenario, data: dict[str, Any]) -> Scenario:
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        first = exc.errors(include_url=False)[0]
        loc = ".".join(str(p) for p in first["loc"])
        raise InvalidEditError(f"{loc}: {first['msg']}") from exc


def _dump(scenario: Scenario) -> dict[str, Any]:
    return scenario.model_dump(mode="python", by_alias=True)


def with_target(scenario: Scenario, effector: str, position: Any) -> Scenario:
    """Move (or add) one effector target; the stored posture is dropped so IK runs."""
    effector = choice(effector, DRAGGABLE_EFFECTORS, "effector")
    pos = clamp_position(position, f"{effector} target")
    targets: dict[str, TargetSpec] = {str(k): v for k, v in scenario.task.targets.items()}
    old = targets.get(effector)
    targets[effector] = (
        old.model_copy(update={"position_m": pos}) if old else TargetSpec(position_m=pos)
    )
    task = scenario.task.model_copy(update={"targets": targets})
    return scenario.model_copy(update={"task": task, "posture": None})


def with_worker(scenario: Scenario, field: str, value: Any) -> Scenario:
    """Change one worker field; stature and mass switch between value and percentile."""
    data = _dump(scenario)
    worker = data["worker"]
    if field == "sex":
        worker["sex"] = choice(value, ("male", "female"), "sex")
    elif field == "stature_m":
        worker["stature_m"] = clamp_float(value, *STATURE_RANGE_M, "stature (m)")
        worker["stature_percentile"] = None
    elif field == "mass_kg":
        worker["mass_kg"] = clamp_float(value, *MASS_RANGE_KG, "mass (kg)")
        worker["mass_percentile"] = None
    elif field in ("stature_percentile", "mass_percentile"):
        worker[field] = clamp_float(value, *PERCENTILE_RANGE, field)
        worker[field.replace("_percentile", "_m" if "stature" in field else "_kg")] = None
    elif field in ("strength_percentile", "fatigue_resistance_percentile"):
        worker[field] = clamp_float(value, *PERCENTILE_RANGE, field)
    elif field == "fatigue_resistance_source":
        worker[field] = choice(value, ("industrial", "theoretical"), field)
    else:
        raise InvalidEditError(f"unknown worker field {field!r}")
    return _revalidate(scenario, data)


def tool_hand(scenario: Scenario) -> str:
    """The hand holding the tool (right when there is no tool)."""
    return scenario.task.tool.hand if scenario.task.tool is not None else "right_hand"


def with_tool_mass(scenario: Scenario, mass_kg: Any) -> Scenario:
    """Set the held tool's mass (a tool is added in the tool hand when there is none)."""
    mass = clamp_float(mass_kg, *TOOL_MASS_RANGE_KG, "tool mass (kg)")
    data = _dump(scenario)
    if data["task"]["tool"] is None:
        data["task"]["tool"] = {"name": "tool", "mass_kg": mass, "hand": "right_hand"}
    else:
        data["task"]["tool"]["mass_kg"] = mass
    return _revalidate(scenario, data)


def thrust_N(scenario: Scenario) -> float:
    """Magnitude of the tool hand's hand-load force, newtons."""
    hand = tool_hand(scenario)
    for load in scenario.task.hand_loads:
        if load.effector == hand:
            return math.sqrt(sum(c * c for c in load.force_N))
    return 0.0


def with_thrust(scenario: Scenario, force_N: Any) -> Scenario:
    """Set the thrust magnitude of the tool hand, keeping its direction (+x when none)."""
    magnitude = clamp_float(force_N, *THRUST_RANGE_N, "thrust (N)")
    hand = tool_hand(scenario)
    loads = list(scenario.task.hand_loads)
    for i, load in enumerate(loads):
        if load.effector == hand:
            norm = math.sqrt(sum(c * c for c in load.force_N))
            direction = tuple(c / norm for c in load.force_N) if norm > 1e-9 else (1.0, 0.0, 0.0)
            force = tuple(magnitude * c for c in direction)
            loads[i] = load.model_copy(update={"force_N": force})
            break
    else:
        loads.append(HandLoadSpec(effector=hand, force_N=(magnitude, 0.0, 0.0)))  # type: ignore[arg-type]
    task = scenario.task.model_copy(update={"hand_loads": loads})
    return _revalidate(scenario, _dump(scenario.model_copy(update={"task": task})))


def with_tool_hand(scenario: Scenario, hand: Any) -> Scenario:
    """Move the tool, its hand load and its target to the other hand."""
    new = choice(hand, ("right_hand", "left_hand"), "hand")
    old = tool_hand(scenario)
    if new == old:
        return scenario
    data = _dump(scenario)
    task = data["task"]
    if task["tool"] is not None:
        task["tool"]["hand"] = new
    for load in task["hand_loads"]:
        if load["effector"] == old:
            load["effector"] = new
    targets = task["targets"]
    if old in targets:
        moved = targets.pop(old)
        if new not in targets:
            targets[new] = moved
    data["posture"] = None
    return _revalidate(scenario, data)


def with_schedule_kind(scenario: Scenario, kind: Any) -> Scenario:
    """Switch the schedule kind, carrying over the work and rest durations."""
    kind = choice(kind, ("cycles", "continuous", "segments"), "schedule")
    current = scenario.task.schedule
    if current.kind == kind:
        return scenario
    work, rest, n = schedule_numbers(scenario)
    schedule: CyclesSchedule | ContinuousSchedule | SegmentSchedule
    if kind == "cycles":
        schedule = CyclesSchedule(n_cycles=n, work_s=work, rest_s=rest)
    elif kind == "continuous":
        schedule = ContinuousSchedule(duration_s=work * n)
    else:
        segs = []
        for _ in range(n):
            segs.append(SegmentSpec(kind="work", duration_s=work))
            if rest > 0:
                segs.append(SegmentSpec(kind="rest", duration_s=rest))
        schedule = SegmentSchedule(segments=segs)
    task = scenario.task.model_copy(update={"schedule": schedule})
    return scenario.model_copy(update={"task": task})


def schedule_numbers(scenario: Scenario) -> tuple[float, float, int]:
    """``(work_s, rest_s, n_cycles)`` summarising the schedule (for the editor's fields)."""
    s = scenario.task.schedule
    if isinstance(s, CyclesSchedule):
        return s.work_s, s.rest_s, s.n_cycles
    if isinstance(s, ContinuousSchedule):
        return s.duration_s, 0.0, 1
    works = [g.duration_s for g in s.segments if g.kind == "work"] or [60.0]
    rests = [g.duration_s for g in s.segments if g.kind == "rest"] or [0.0]
    return works[0], rests[0], max(1, len(works))


def with_cycles(scenario: Scenario, field: str, value: Any) -> Scenario:
    """Edit ``work_s``, ``rest_s`` or ``n_cycles``.

    The schedule becomes ``cycles``; for ``continuous``, ``work_s`` sets the duration.
    """
    work, rest, n = schedule_numbers(scenario)
    if field == "work_s":
        work = clamp_float(value, *WORK_RANGE_S, "work (s)")
    elif field == "rest_s":
        rest = clamp_float(value, *REST_RANGE_S, "rest (s)")
    elif field == "n_cycles":
        n = clamp_int(value, *CYCLES_RANGE, "cycles")
    else:
        raise InvalidEditError(f"unknown schedule field {field!r}")
    schedule: CyclesSchedule | ContinuousSchedule
    if isinstance(scenario.task.schedule, ContinuousSchedule) and field == "work_s":
        schedule = ContinuousSchedule(duration_s=work)
    else:
        schedule = CyclesSchedule(n_cycles=n, work_s=work, rest_s=rest)
    task = scenario.task.model_copy(update={"schedule": schedule})
    return scenario.model_copy(update={"task": task})


def segments_text(scenario: Scenario) -> str:
    """The schedule as editable text: ``work 60, rest 30, work 60 x0.5`` (load fraction)."""
    s = scenario.task.schedule
    if isinstance(s, SegmentSchedule):
        segs = s.segments
    else:
        work, rest, n = schedule_numbers(scenario)
        segs = []
        for _ in range(n):
            segs.append(SegmentSpec(kind="work", duration_s=work))
            if rest > 0:
                segs.append(SegmentSpec(kind="rest", duration_s=rest))
    parts = []
    for g in segs:
        text = f"{g.kind} {g.duration_s:g}"
        if g.kind == "work" and g.load_fraction != 1.0:
            text += f" x{g.load_fraction:g}"
        parts.append(text)
    return ", ".join(parts)


def with_segments_text(scenario: Scenario, text: Any) -> Scenario:
    """Parse ``work 60, rest 30, work 30 x0.5`` into a segment schedule.

    Raises:
        InvalidEditError: Empty, too long, or an item that is not ``work|rest SECONDS [xF]``.
    """
    if not isinstance(text, str) or len(text) > 20_000:
        raise InvalidEditError("segments: expected text of at most 20,000 characters")
    items = [p.strip() for p in text.replace(";", ",").split(",") if p.strip()]
    if not items:
        raise InvalidEditError("segments: give at least one segment, e.g. 'work 60, rest 30'")
    if len(items) > MAX_SEGMENTS:
        raise InvalidEditError(f"segments: at most {MAX_SEGMENTS} segments")
    segs = []
    for item in items:
        words = item.split()
        if len(words) not in (2, 3) or words[0] not in ("work", "rest"):
            raise InvalidEditError(
                f"segments: {item!r} is not 'work SECONDS [xFRACTION]' or 'rest SECONDS'"
            )
        duration = clamp_float(words[1].rstrip("s"), 0.1, 86400.0, f"segment {item!r}")
        fraction = 1.0
        if len(words) == 3:
            if words[0] != "work" or not words[2].startswith("x"):
                raise InvalidEditError(f"segments: {item!r}: only work takes a load fraction xF")
            fraction = clamp_float(words[2][1:], 0.01, 2.0, f"segment {item!r}")
        segs.append(SegmentSpec(kind=words[0], duration_s=duration, load_fraction=fraction))  # type: ignore[arg-type]
    task = scenario.task.model_copy(update={"schedule": SegmentSchedule(segments=segs)})
    return scenario.model_copy(update={"task": task})


def with_object_pose(scenario: Scenario, index: Any, position: Any, wxyz: Any) -> Scenario:
    """Place workstation object ``index`` (clamped into the workspace)."""
    objects = list(scenario.workstation.objects)
    i = clamp_int(index, 0, max(len(objects) - 1, 0), "object index")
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
    data = _dump(scenario)
    data["workstation"]["objects"] = [o.model_dump(mode="python") for o in objects]
    return _revalidate(scenario, data)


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
    try:
        items = list(delta_m)
    except TypeError as exc:
        raise InvalidEditError(f"offset: {delta_m!r} is not a 3-vector") from exc
    if len(items) != 3:
        raise InvalidEditError(f"offset: expected 3 coordinates, got {len(items)}")
    spans = [hi - lo for lo, hi in zip(WORKSPACE_MIN_M, WORKSPACE_MAX_M, strict=True)]
    x, y, z = (clamp_float(c, -s, s, "offset") for c, s in zip(items, spans, strict=True))
    return (x, y, z)


def with_motion(scenario: Scenario, motion: MotionSpec | None) -> Scenario:
    """The study with ``task.motion`` replaced (None: no recorded motion)."""
    task = scenario.task.model_copy(update={"motion": motion})
    return _revalidate(scenario, _dump(scenario.model_copy(update={"task": task})))
