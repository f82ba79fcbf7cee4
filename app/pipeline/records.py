"""The frozen records an assessment is made of (everything but :class:`Assessment` itself).

Every value is held at full precision in SI units (angles in the posture's ``angles_deg`` are
degrees, as the name says); rounding for people happens once, in
:mod:`app.pipeline.assessment_json`. This module imports nothing from ``app.pipeline``, so
the modules that compute these records (scores, prediction, fatigue, population) and the
one that assembles them (:mod:`app.pipeline.results`) never import each other in a circle.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from human_model.dynamics import StaticAnalysis
from human_model.ik import TaskResidual
from human_model.lowback import NIOSH_ACTION_LIMIT_N, LowBackLoad

Vector3 = tuple[float, float, float]
"""A point or moment in world axes (x, y, z)."""


@dataclass(frozen=True)
class AssessmentWarning:
    """A warning for the user: a stable code and a sentence."""

    code: str
    """Stable identifier, e.g. ``ma_model_validity``."""
    message: str
    """What to know, in words."""


@dataclass(frozen=True)
class WorkerSummary:
    """The worker an assessment was made for, as resolved from the scenario."""

    sex: str
    stature_m: float
    mass_kg: float
    age_years: float
    strength_z: float
    """Strength z-score of the worker within the population."""
    strength_table: str
    """Label of the strength table used (``built-in`` or ``user table <name>``)."""
    fatigue_resistance_min: float
    """Ma fatigue resistance ``m``, minutes."""
    fatigue_resistance_source: str
    recovery_R_per_min: float
    recovery_is_assumption: bool
    """Whether ``R`` is the fitted default rather than a published value."""


@dataclass(frozen=True)
class PostureResult:
    """The assessed posture: where it came from, its joint angles and, after IK, its residuals."""

    source: str
    """``ik``, ``predicted`` or ``stored``."""
    mode: str
    """The task's posture mode, ``dls`` or ``predict``."""
    angles_deg: Mapping[str, float]
    """Joint angle per DOF, degrees."""
    pelvis_position_m: Vector3
    """Pelvis position, world, metres."""
    converged: bool | None = None
    """Whether the IK met its tolerances; None when no IK ran (a stored posture)."""
    iterations: int | None = None
    """IK iterations; None when no IK ran."""
    residuals: Mapping[str, TaskResidual] | None = None
    """Remaining error per IK task at the assessed posture; None when no IK ran."""
    locked_dofs: tuple[str, ...] = ()
    """DOF the IK held at their stored angle (set in the Posture panel or the scenario)."""

    @property
    def solved(self) -> bool:
        """Whether the posture came from an IK solve (``converged``, ``residuals`` are set)."""
        return self.residuals is not None


@dataclass(frozen=True)
class LowBackResult:
    """The low-back load of the posture and the NIOSH action limit it is judged against."""

    moment_Nm: Vector3
    """Moment at the lumbar joint, world axes."""
    flexion_moment_Nm: float
    lateral_moment_Nm: float
    twist_moment_Nm: float
    compression_N: float
    """Estimated L4/L5 compression, newtons."""
    shear_N: float
    model: str
    """The compression model, in words."""
    niosh_action_limit_N: float
    above_action_limit: bool
    """``compression_N > niosh_action_limit_N``."""

    @classmethod
    def of(cls, back: LowBackLoad) -> LowBackResult:
        """The record of :func:`human_model.lowback.low_back_load`'s result."""
        return cls(
            moment_Nm=_vector3(back.moment_Nm),
            flexion_moment_Nm=float(back.flexion_moment_Nm),
            lateral_moment_Nm=float(back.lateral_moment_Nm),
            twist_moment_Nm=float(back.twist_moment_Nm),
            compression_N=float(back.compression_N),
            shear_N=float(back.shear_N),
            model=back.model,
            niosh_action_limit_N=NIOSH_ACTION_LIMIT_N,
            above_action_limit=back.above_action_limit,
        )


@dataclass(frozen=True)
class BalanceResult:
    """Static balance: the centre of mass and of pressure against the feet's support polygon."""

    com_m: Vector3
    """Whole-body centre of mass, world, metres."""
    inside_support: bool
    """Whether the centre of mass projects inside the support polygon."""
    cop_m: tuple[float, ...] | None
    """Centre of pressure on the floor (x, y); None with a fixed pelvis."""
    cop_inside_support: bool | None
    support_polygon_m: tuple[tuple[float, ...], ...]
    """Convex hull of the soles (x, y), counter-clockwise, metres."""

    @classmethod
    def of(cls, static: StaticAnalysis) -> BalanceResult:
        """The record of a :class:`human_model.dynamics.StaticAnalysis`'s balance."""
        return cls(
            com_m=_vector3(static.com_m),
            inside_support=bool(static.inside_support),
            cop_m=None if static.cop_m is None else tuple(float(c) for c in static.cop_m),
            cop_inside_support=static.cop_inside_support,
            support_polygon_m=tuple(
                tuple(float(c) for c in p) for p in np.asarray(static.support_polygon_m)
            ),
        )


def _vector3(v: np.ndarray) -> Vector3:
    x, y, z = (float(c) for c in np.asarray(v).ravel())
    return (x, y, z)


@dataclass(frozen=True)
class DofResult:
    """One DOF's row of the results table."""

    name: str
    group: str
    torque_Nm: float
    direction: str
    strength_mean_Nm: float
    strength_sd_Nm: float
    worker_strength_Nm: float
    relative_load: float
    percent_capable: float
    strength_confidence: str
    strength_source: str
    strength_uncertainty_fraction: float = 0.0
    """How far the strength row's mean may be off (SEM or a stated band), fraction."""


@dataclass(frozen=True)
class ModelOutcome:
    """Endurance and end-of-schedule fatigue from one fatigue model."""

    model: str
    endurance_s: float
    """Seconds until failure; ``inf`` when the schedule is completed."""
    fatigue_index_end: float
    """``(Gmax - Gcem) / Gmax`` at the end of the schedule."""
    parameters: dict[str, float | str | bool]

    @property
    def completes(self) -> bool:
        """Whether the schedule is completed."""
        return math.isinf(self.endurance_s)


@dataclass(frozen=True)
class JointFatigue:
    """Fatigue of one critical joint (governed by its most loaded DOF)."""

    joint: str
    dof: str
    relative_load: float
    ma: ModelOutcome
    three_compartment: ModelOutcome
    t_s: np.ndarray = field(repr=False)
    capacity: np.ndarray = field(repr=False)
    capacity_3cc: np.ndarray = field(repr=False)
    load: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class SubgroupResult:
    """One of the 81 worker-selection subgroups."""

    height: str
    weight: str
    strength: str
    fatigue_resistance: str
    stature_m: float
    mass_kg: float
    torque_Nm: float
    strength_Nm: float
    m_min: float
    relative_load: float
    endurance_s: float

    @property
    def completes(self) -> bool:
        """Whether the subgroup completes the schedule."""
        return math.isinf(self.endurance_s)


@dataclass(frozen=True)
class PopulationResult:
    """Monte Carlo share who complete the schedule, and the worker-selection table."""

    joint: str
    dof: str
    n_workers: int
    seed: int
    percent_complete: float
    endurance_s: np.ndarray = field(repr=False)
    reduction_end: np.ndarray = field(repr=False)
    torque_grid_Nm: np.ndarray = field(repr=False)
    grid_stature_m: np.ndarray = field(repr=False)
    grid_mass_kg: np.ndarray = field(repr=False)
    subgroups: tuple[SubgroupResult, ...] = ()
    age_years: float = 35.0
    """Age of every sampled worker and subgroup (the scenario worker's; not sampled)."""

    def endurance_histogram(self, bins: int = 20) -> tuple[np.ndarray, np.ndarray]:
        """Counts of failure times over ``bins`` bins (completers excluded), and the edges."""
        finite = self.endurance_s[np.isfinite(self.endurance_s)]
        if finite.size == 0:
            return np.zeros(bins, dtype=int), np.linspace(0.0, 1.0, bins + 1)
        return np.histogram(finite, bins=bins, range=(0.0, float(finite.max()) + 1e-9))
