"""What-if sweeps: one design variable over a range, the posture solved and assessed at each value.

Each value gives a modified scenario (:func:`scenario_at`) that the live pipeline assesses
(``assess(scenario, AssessOptions(population=False))``), so a sweep point is exactly what the
designer would see after typing that value. The variables:

* ``work_height_m``: z of the **work point**, the target of the work hand (the tool hand when
  it has a target, else the right hand, else the left hand). Every hand target and every
  workstation object move up or down together by the same offset (a raised work surface);
  foot and head targets stay.
* ``work_distance_m``: the worker's horizontal distance from the feet midpoint (the midpoint of
  the two sole points of the neutral posture, or of the foot targets) to the work point. The
  hand targets and the workstation objects (but the floor's) move together along the horizontal line from the
  feet midpoint through the work point (straight forward, +x, if the work point is right above
  the feet); heights are kept.
* ``tool_mass_kg``: the held tool's mass (a 0-offset tool is added to the right hand if there is
  none).
* ``thrust_N``: the magnitude of the tool hand's hand-load force, its direction kept (+x, forward,
  when there is none).
* ``stature_percentile``: the worker's ANSUR II stature percentile; the mass is kept as given
  (a mass percentile stays that percentile, an explicit mass stays that mass: the percentiles
  are marginal, so either way the same mass).

The height and the distance drop a stored posture so the IK solves each value (as dragging a
target does); the other variables keep it (as the Task and Worker edits of the web app do).

Per point: ``endurance_s`` of the critical joint (Ma model, ``inf`` when the schedule is
completed), the peak relative load over all DOF, the **percent capable** as the share of the
population strong enough at the limiting DOF (the minimum over DOF of ``percent_capable``),
RULA when the assessment carries scores, the critical DOF and whether every target was reached.

**Best value**: the reached point with the longest endurance; ties (several complete the
schedule) go to the lowest peak relative load, then to the first such value.

The IK is *not* warm-started from the previous point: the human is redundant and the solver
stops at its tolerance, so a warm start drifts along the sweep to different (often contorted)
postures; measured on the drilling scenario, 20 warm-started 1 cm steps already moved a joint
by 12 degrees from the posture ``assess()`` finds (docs/sweeps.md). Cold starts keep each point
equal to the assessment of its scenario and cost 13 ms a point.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, Literal, NamedTuple, get_args

import numpy as np
from scipy.special import ndtr

from app.floor_plate import FLOOR_BUILTINS
from app.scenario.schema import HandLoadSpec, Scenario, TargetSpec, ToolSpec
from human_model.anthropometry import population_stats
from human_model.strength import StrengthTables

from .assessment import UNREACHED_M, AssessOptions, assess, scenario_strength_tables
from .results import Assessment
from .worker_profile import human_for, resolve_worker

SweepVariable = Literal[
    "work_height_m", "work_distance_m", "tool_mass_kg", "thrust_N", "stature_percentile"
]
SWEEP_VARIABLES: tuple[str, ...] = get_args(SweepVariable)
VARIABLE_LIMITS: dict[str, tuple[float, float]] = {
    "work_height_m": (0.0, 2.5),
    "work_distance_m": (0.0, 2.0),
    "tool_mass_kg": (0.0, 50.0),
    "thrust_N": (0.0, 2000.0),
    "stature_percentile": (0.1, 99.9),
}
"""Allowed values of each variable: the scenario schema's limits (tool mass, force, percentile)
and the web app's workspace height (2.5 m) and a 2 m reach bound for the distance."""
MAX_SWEEP_VALUES = 1000
"""At most this many values in one sweep (13 s on the live path)."""
DEFAULT_STEPS = 21
"""Values in a default sweep (the web panel's default)."""
HANDS = ("right_hand", "left_hand")

ProgressCallback = Callable[[int, int], None]
"""``progress(done, total)``, called after each point."""


class SweepError(ValueError):
    """A sweep cannot run: base of the specific errors below."""


class UnknownSweepVariableError(SweepError):
    """The variable is not one of :data:`SWEEP_VARIABLES`."""

    def __init__(self, variable: object) -> None:
        self.variable = variable
        super().__init__(f"sweep variable {variable!r} is not one of {', '.join(SWEEP_VARIABLES)}")


class SweepValueError(SweepError):
    """A value list that is empty, too long, not finite or outside the variable's limits."""


class SweepScenarioError(SweepError):
    """The scenario lacks what the variable needs (a hand target to move)."""


@dataclass(frozen=True)
class SweepPoint:
    """The assessment of one value of the swept variable."""

    value: float
    """The variable's value (its unit is in its name)."""
    endurance_s: float
    """Endurance of the critical joint, Ma model, seconds; ``inf`` = completes the schedule."""
    peak_relative_load: float
    """Largest ``|torque| / worker strength`` over the DOF (1 = maximal effort)."""
    percent_capable: float
    """Share of the population strong enough at the limiting DOF (min over DOF), percent."""
    rula_score: int | None
    """RULA grand score (1 to 7) when the assessment carries scores, else None."""
    critical_dof: str
    """The most loaded DOF (the one whose fatigue gives the endurance)."""
    reached: bool
    """Every target within :data:`~app.pipeline.assessment.UNREACHED_M` of its position."""


@dataclass(frozen=True)
class SweepResult:
    """A finished (or cancelled) sweep."""

    variable: SweepVariable
    points: tuple[SweepPoint, ...]
    """One per value assessed, in the order of the values given."""
    best_index: int | None
    """Index into ``points`` of the best value (see :func:`best_index`), None if none reached."""
    cancelled: bool
    """True when the cancel event stopped the sweep before its last value."""

    @property
    def best(self) -> SweepPoint | None:
        """The best point, or None."""
        return None if self.best_index is None else self.points[self.best_index]


class SweepMetrics(NamedTuple):
    """What a sweep reads from one assessment (see :func:`sweep_metrics`)."""

    endurance_s: float
    peak_relative_load: float
    percent_capable: float
    rula_score: int | None
    critical_dof: str
    reached: bool


def sweep_metrics(assessment: Assessment | Any) -> SweepMetrics:
    """The sweep's numbers of one assessment.

    ``endurance_s`` is the Ma endurance of the first (most loaded) critical joint,
    ``peak_relative_load = max_dof |tau| / S_worker``, ``percent_capable = min_dof
    100 Phi((mean - |tau|) / sd)``, ``rula_score = assessment.scores.rula.grand_score`` when the
    assessment has a ``scores`` attribute (None otherwise), and ``reached`` is True when every
    IK target residual is at most ``UNREACHED_M`` (always True for a stored posture).
    """
    joints = assessment.joints
    endurance = float(joints[0].ma.endurance_s) if joints else math.inf
    critical = str(joints[0].dof) if joints else ""
    dofs = assessment.dofs
    peak = max((float(r.relative_load) for r in dofs), default=0.0)
    capable = min((float(r.percent_capable) for r in dofs), default=100.0)
    scores = getattr(assessment, "scores", None)
    rula = getattr(getattr(scores, "rula", None), "grand_score", None)
    residuals = assessment.posture.residuals or {}
    reached = all(r.position_m <= UNREACHED_M for r in residuals.values() if r.role == "target")
    return SweepMetrics(
        endurance, peak, capable, None if rula is None else int(rula), critical, reached
    )


def best_index(points: Iterable[SweepPoint]) -> int | None:
    """Index of the best point: the longest endurance among the reached points.

    Ties (equal endurance, typically several ``inf`` that complete the schedule) go to the
    lowest peak relative load, then to the earliest point. None when no point was reached.
    """
    best: int | None = None
    key: tuple[float, float] | None = None
    for i, p in enumerate(points):
        if not p.reached:
            continue
        k = (p.endurance_s, -p.peak_relative_load)
        if key is None or k > key:
            best, key = i, k
    return best


def check_variable(variable: object) -> SweepVariable:
    """``variable`` if it is a sweep variable.

    Raises:
        UnknownSweepVariableError: Anything else.
    """
    if not isinstance(variable, str) or variable not in SWEEP_VARIABLES:
        raise UnknownSweepVariableError(variable)
    return variable  # type: ignore[return-value]


def check_values(variable: SweepVariable, values: Iterable[float] | np.ndarray) -> np.ndarray:
    """The values as a 1-D float array, checked against the variable's limits.

    Raises:
        SweepValueError: Not numbers, none, more than :data:`MAX_SWEEP_VALUES`, a NaN or
            infinity, or a value outside :data:`VARIABLE_LIMITS`.
    """
    try:
        arr = np.asarray(list(values), dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise SweepValueError(f"{variable}: sweep values must be numbers ({exc})") from exc
    if arr.size == 0:
        raise SweepValueError(f"{variable}: give at least one value to sweep")
    if arr.size > MAX_SWEEP_VALUES:
        raise SweepValueError(
            f"{variable}: {arr.size} values; at most {MAX_SWEEP_VALUES} per sweep"
        )
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise SweepValueError(f"{variable}: value {bad[0]} is {arr[bad[0]]}; values must be finite")
    lo, hi = VARIABLE_LIMITS[variable]
    out = np.flatnonzero((arr < lo) | (arr > hi))
    if out.size:
        raise SweepValueError(
            f"{variable}: value {out[0]} is {arr[out[0]]:g}, outside the allowed {lo:g} to {hi:g}"
        )
    return arr


def work_effector(scenario: Scenario) -> str:
    """The hand whose target is the work point: the tool hand, else the right, else the left.

    Raises:
        SweepScenarioError: No hand has a target.
    """
    targets = scenario.task.targets
    tool = scenario.task.tool
    order = ([tool.hand] if tool is not None else []) + list(HANDS)
    for hand in order:
        if hand in targets:
            return hand
    raise SweepScenarioError(
        "the work height and distance move the hand targets, but the task has none; "
        "give right_hand or left_hand a target first"
    )


def _target(scenario: Scenario, effector: str) -> TargetSpec | None:
    for name, target in scenario.task.targets.items():
        if name == effector:
            return target
    return None


def work_point_m(scenario: Scenario) -> np.ndarray:
    """World position of the work point (the work hand's target), metres.

    Raises:
        SweepScenarioError: No hand has a target.
    """
    target = _target(scenario, work_effector(scenario))
    assert target is not None
    return np.array(target.position_m, dtype=float)


def feet_midpoint_xy(scenario: Scenario) -> np.ndarray:
    """Midpoint (x, y) of the two sole points: foot targets where given, else the neutral posture."""
    human = human_for(resolve_worker(scenario.worker).anthropometry)
    q = human.q_neutral()
    points = []
    for foot in ("right_foot", "left_foot"):
        target = _target(scenario, foot)
        if target is not None:
            points.append(np.asarray(target.position_m[:2], dtype=float))
        else:
            points.append(np.asarray(human.effector_placement(q, foot).translation[:2]))
    return np.asarray(0.5 * (points[0] + points[1]), dtype=float)


def stature_percentile_of(scenario: Scenario) -> float:
    """The worker's stature percentile: as given, or ``100 Phi((H - mean) / sd)`` of a stature.

    Clipped to the schema's 0.1 to 99.9; ANSUR II mean and SD of the worker's sex.
    """
    worker = scenario.worker
    if worker.stature_m is None:
        return float(worker.stature_percentile or 50.0)
    mean, sd = population_stats("stature", worker.sex)
    lo, hi = VARIABLE_LIMITS["stature_percentile"]
    return float(min(max(100.0 * ndtr((worker.stature_m - mean) / sd), lo), hi))


def current_value(scenario: Scenario, variable: SweepVariable) -> float:
    """The variable's value in ``scenario`` (as defined in the module docstring)."""
    variable = check_variable(variable)
    task = scenario.task
    if variable == "tool_mass_kg":
        return float(task.tool.mass_kg) if task.tool is not None else 0.0
    if variable == "thrust_N":
        hand = _tool_hand(scenario)
        for load in task.hand_loads:
            if load.effector == hand:
                return float(np.linalg.norm(load.force_N))
        return 0.0
    if variable == "stature_percentile":
        return stature_percentile_of(scenario)
    point = work_point_m(scenario)
    if variable == "work_height_m":
        return float(point[2])
    return float(np.linalg.norm(point[:2] - feet_midpoint_xy(scenario)))


def sweep_range(scenario: Scenario, variable: SweepVariable) -> tuple[float, float]:
    """A sensible default range of ``variable`` for this scenario (always containing its value).

    * work height: 0.40 to 1.05 statures (knee to just above the head; 0.70 to 1.84 m for the
      50th-percentile man);
    * work distance: 0.15 m to 0.45 statures (close in front of the body to beyond arm's reach);
    * tool mass: 0 to twice the current mass, at least 10 kg;
    * thrust: 0 to twice the current thrust, at least 100 N;
    * stature percentile: 5 to 95.

    Each range is clipped to :data:`VARIABLE_LIMITS` and rounded to 3 decimals.

    Raises:
        UnknownSweepVariableError: Not a sweep variable.
        SweepScenarioError: Height or distance on a task without a hand target.
    """
    variable = check_variable(variable)
    value = current_value(scenario, variable)
    stature = resolve_worker(scenario.worker).anthropometry.stature_m
    if variable == "work_height_m":
        lo, hi = 0.40 * stature, 1.05 * stature
    elif variable == "work_distance_m":
        lo, hi = 0.15, 0.45 * stature
    elif variable == "tool_mass_kg":
        lo, hi = 0.0, max(10.0, 2.0 * value)
    elif variable == "thrust_N":
        lo, hi = 0.0, max(100.0, 2.0 * value)
    else:
        lo, hi = 5.0, 95.0
    limit_lo, limit_hi = VARIABLE_LIMITS[variable]
    lo = max(limit_lo, min(lo, value))
    hi = min(limit_hi, max(hi, value))
    return round(lo, 3), round(hi, 3)


def _tool_hand(scenario: Scenario) -> str:
    tool = scenario.task.tool
    return tool.hand if tool is not None else "right_hand"


def _moved(scenario: Scenario, delta_m: np.ndarray) -> Scenario:
    """Hand targets and the workstation but its floor moved by ``delta_m``; no stored posture."""
    dx = [float(c) for c in delta_m]

    def shift(p: tuple[float, float, float]) -> tuple[float, float, float]:
        return (p[0] + dx[0], p[1] + dx[1], p[2] + dx[2])

    targets: dict[Any, TargetSpec] = {}
    for name, target in scenario.task.targets.items():
        moved = name in HANDS
        targets[name] = (
            target.model_copy(update={"position_m": shift(target.position_m)}) if moved else target
        )
    objects = [
        o
        if o.builtin in FLOOR_BUILTINS
        else o.model_copy(update={"position_m": shift(o.position_m)})
        for o in scenario.workstation.objects
    ]
    task = scenario.task.model_copy(update={"targets": targets})
    workstation = scenario.workstation.model_copy(update={"objects": objects})
    return scenario.model_copy(update={"task": task, "workstation": workstation, "posture": None})


def scenario_at(scenario: Scenario, variable: SweepVariable, value: float) -> Scenario:
    """The scenario with ``variable`` set to ``value`` (definitions in the module docstring).

    Raises:
        UnknownSweepVariableError: Not a sweep variable.
        SweepValueError: ``value`` not finite or outside :data:`VARIABLE_LIMITS`.
        SweepScenarioError: Height or distance on a task without a hand target.
    """
    variable = check_variable(variable)
    x = float(check_values(variable, [value])[0])
    task = scenario.task
    if variable == "tool_mass_kg":
        tool = (
            task.tool.model_copy(update={"mass_kg": x})
            if task.tool is not None
            else ToolSpec(name="tool", mass_kg=x, hand="right_hand")
        )
        new_task = task.model_copy(update={"tool": tool})
        return scenario.model_copy(update={"task": new_task})
    if variable == "thrust_N":
        hand = _tool_hand(scenario)
        loads = list(task.hand_loads)
        for i, load in enumerate(loads):
            if load.effector == hand:
                norm = float(np.linalg.norm(load.force_N))
                unit = np.asarray(load.force_N) / norm if norm > 1e-12 else np.array([1.0, 0, 0])
                force = tuple(float(c) for c in x * unit)
                loads[i] = load.model_copy(update={"force_N": force})
                break
        else:
            loads.append(HandLoadSpec(effector=hand, force_N=(x, 0.0, 0.0)))  # type: ignore[arg-type]
        new_task = task.model_copy(update={"hand_loads": loads})
        return scenario.model_copy(update={"task": new_task})
    if variable == "stature_percentile":
        worker = scenario.worker.model_copy(update={"stature_percentile": x, "stature_m": None})
        return scenario.model_copy(update={"worker": worker})
    point = work_point_m(scenario)
    if variable == "work_height_m":
        return _moved(scenario, np.array([0.0, 0.0, x - point[2]]))
    feet = feet_midpoint_xy(scenario)
    offset = point[:2] - feet
    norm = float(np.linalg.norm(offset))
    unit = offset / norm if norm > 1e-9 else np.array([1.0, 0.0])
    new_xy = feet + x * unit
    return _moved(scenario, np.array([new_xy[0] - point[0], new_xy[1] - point[1], 0.0]))


def sweep(
    scenario: Scenario,
    variable: SweepVariable,
    values: Iterable[float] | np.ndarray,
    *,
    progress: ProgressCallback | None = None,
    cancel: threading.Event | None = None,
    on_point: Callable[[int, SweepPoint], None] | None = None,
    strength_tables: StrengthTables | None = None,
) -> SweepResult:
    """Assess ``scenario_at(scenario, variable, v)`` for each value ``v``, in the given order.

    Each value runs the live pipeline ``assess(..., AssessOptions(population=False))`` from the
    neutral posture (see the module docstring for why there is no warm start).

    Args:
        scenario: The study.
        variable: What to vary.
        values: The values, checked against :data:`VARIABLE_LIMITS` before anything runs.
        progress: Called as ``progress(done, total)`` after each point.
        cancel: When set, the sweep stops before its next point and returns the points so far
            with ``cancelled=True``.
        on_point: Called as ``on_point(index, point)`` after each point (live plots).
        strength_tables: The user strength table the scenario names (as loaded with it by
            :func:`app.scenario.load_scenario`), used at every point; ``None``: built-in.

    Raises:
        UnknownSweepVariableError, SweepValueError, SweepScenarioError: As their names say,
            before any point is assessed.
        StrengthTableMismatchError: The scenario names a user table that was not passed in
            (checked before any point is assessed).
    """
    variable = check_variable(variable)
    xs = check_values(variable, values)
    if variable in ("work_height_m", "work_distance_m"):
        work_effector(scenario)
    options = AssessOptions(
        population=False, strength_tables=scenario_strength_tables(scenario, strength_tables)
    )
    points: list[SweepPoint] = []
    cancelled = False
    for i, x in enumerate(xs):
        if cancel is not None and cancel.is_set():
            cancelled = True
            break
        assessment = assess(scenario_at(scenario, variable, float(x)), options)
        point = SweepPoint(float(x), *sweep_metrics(assessment))
        points.append(point)
        if on_point is not None:
            on_point(i, point)
        if progress is not None:
            progress(i + 1, int(xs.size))
    return SweepResult(variable, tuple(points), best_index(points), cancelled)
