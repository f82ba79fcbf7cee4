"""Work-area heat maps: endurance and % capable over a grid of hand targets.

"Where can this task be placed?" A grid of targets for one hand, on a plane through a centre
or in a box (several parallel planes), each solved and assessed like the live pipeline but on
a lean path that computes only what the map shows:

1. posture: :func:`~app.pipeline.prediction.resolve_task_posture` with the grid point as the
   hand's target (the other targets kept, the stored posture dropped), from the neutral
   posture, centre of mass balanced against the loads, in the task's ``posture_mode`` (DLS, or
   the least-effort prediction, about 30 times slower): the same call ``assess()`` makes. In
   ``dls`` mode the postures of :data:`BATCH_POINTS` points are solved together
   (:func:`human_model.ik.solve_ik_batch`, equal to one ``solve_ik`` per point);
2. static torques with the tool and hand loads, feet support, for all postures of a batch at
   once (:func:`human_model.batch_statics.static_torques_batch` on a
   :class:`~human_model.kinematics.KinematicBatch`);
3. strength per DOF in the direction of its torque
   (:meth:`~human_model.strength.JointStrengthModel.mean_sd_series`), the worker's strength
   ``S = max(mean + z sd, 0.01 mean)``, relative load ``f = |tau| / S`` and
   ``percent capable = 100 Phi((mean - |tau|) / sd)``, as ``(N, 28)`` arrays;
4. the critical DOF ``argmax f`` (the first critical joint of ``assess()``), and its Ma
   endurance over the schedule in closed form, for all grid points in one vectorised call.

Skipped compared with ``assess()``: the three-compartment model, the fatigue curves, the low
back, the warnings and the JSON summaries. The numbers are therefore those ``assess()`` gives
for the same target (tests/pipeline/test_heatmap.py checks it point by point). Steps 2 and 3
have a per-point reference, :meth:`PointSolver.solve` (one ``static_analysis`` and strength
lookup per point), which the batched :meth:`PointSolver.metrics_many` equals within 1e-9
relative (tests/pipeline/test_heatmap_batch.py).

The IK is not warm-started from neighbouring grid points: the body is redundant and the
solver stops at its task tolerance, so the start decides where in the null space the posture
ends, and warm starts carry the posture along the grid. On the 20 x 20 frontal grid of the
drilling task (benchmarks/bench_heatmap.py): snake-order starts from the previous point change
the peak relative load by a median 13 % (p95 185 %, up to 3 times); the milder variant, each
row solved as a batch from the converged postures of the row below, halves the iterations
(2.3 a point instead of 4.9) but still moves the joints by a median 20 degrees (up to 57) and
the peak relative load by a median 4.7 % (p95 22 %, up to 42 %), far beyond what the IK's
millimetre tolerance explains. A cold map equals ``assess()`` point by point.

Points whose target is missed by more than ``UNREACHED_M`` are ``reached=False`` (their numbers
are those of the closest posture, as ``assess()`` reports them) and drawn grey.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Literal, get_args

import numpy as np
from numpy.typing import ArrayLike

from app.scenario.schema import PostureSpec, Scenario, TargetSpec, TaskSpec
from fatigue import MaFatigueModel
from human_model import HumanModel
from human_model.batch_statics import static_torques_batch
from human_model.dynamics import static_analysis
from human_model.ik import IKTarget, solve_ik_batch
from human_model.kinematics import KinematicBatch
from human_model.loads import place_loads
from human_model.model import BASE_NQ, BASE_NV
from human_model.strength import StrengthTables, percent_capable, worker_strength_from

from .assessment import UNREACHED_M, scenario_strength_tables, task_loads
from .posture import IK_OPTIONS, ResolvedPosture, balance_target_xy, ik_targets, solve_start
from .prediction import predicts, resolve_task_posture
from .schedule import torque_schedule
from .worker_profile import ResolvedWorker, human_for, resolve_worker

Plane = Literal["frontal", "sagittal", "horizontal"]
PLANES: tuple[str, ...] = get_args(Plane)
HeatmapMetric = Literal["endurance_s", "percent_capable"]
METRICS: tuple[str, ...] = get_args(HeatmapMetric)
HEATMAP_EFFECTORS = ("right_hand", "left_hand")
PLANE_AXES: dict[str, tuple[int, int, int]] = {
    "frontal": (1, 2, 0),
    "sagittal": (0, 2, 1),
    "horizontal": (0, 1, 2),
}
"""World axes (u, v, w) of each plane: u along ``width_m``, v along ``height_m``, w the normal
(along ``depth_m``). Frontal: y (left) and z (up), normal x; sagittal: x (forward) and z,
normal y; horizontal: x and y, normal z."""
MAX_POINTS_PER_AXIS = 100
MAX_POINTS = 10_000
"""At most this many grid points in one map (about 25 s on this machine)."""
MAX_SIZE_M = 4.0
"""Largest width, height and depth, metres."""
MAX_CENTRE_M = 10.0
"""Largest centre coordinate, metres from the origin."""

BATCH_POINTS = 50
"""Grid points whose DLS postures are solved together (progress and cancel act between
batches; predict mode goes point by point)."""

ProgressCallback = Callable[[int, int], None]


class HeatmapSpecError(ValueError):
    """A heat-map specification that cannot be used (the message names the field)."""


def _positive_int(name: str, value: object, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise HeatmapSpecError(f"{name} must be an integer from {lo} to {hi}, got {value!r}")
    if not lo <= int(value) <= hi:
        raise HeatmapSpecError(f"{name} must be from {lo} to {hi}, got {value}")
    return int(value)


def _length(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise HeatmapSpecError(f"{name} must be a number of metres, got {value!r}")
    x = float(value)
    if not math.isfinite(x) or not 0.0 <= x <= MAX_SIZE_M:
        raise HeatmapSpecError(f"{name} must be from 0 to {MAX_SIZE_M:g} m, got {value!r}")
    return x


@dataclass(frozen=True)
class HeatmapSpec:
    """A grid of hand targets: ``n_u x n_v`` points on a plane, ``n_w`` planes deep.

    The grid is centred on ``centre_m``; along each in-plane axis it spans the full
    ``width_m`` (u) and ``height_m`` (v) with evenly spaced points including both ends (one
    point sits at the centre). ``n_w > 1`` makes a volume: ``n_w`` parallel planes spanning
    ``depth_m`` along the normal. Axes per plane: :data:`PLANE_AXES`.

    Raises:
        HeatmapSpecError: Unknown plane or effector, a non-finite or far centre, a size
            outside 0 to 4 m (or 0 with more than one point along it), point counts outside
            1 to 100 per axis or more than 10,000 in all.
    """

    plane: Plane
    centre_m: tuple[float, float, float]
    width_m: float
    height_m: float
    n_u: int = 20
    n_v: int = 20
    effector: str = "right_hand"
    depth_m: float = 0.0
    n_w: int = 1

    def __post_init__(self) -> None:
        if self.plane not in PLANES:
            raise HeatmapSpecError(f"plane {self.plane!r} is not one of {', '.join(PLANES)}")
        if self.effector not in HEATMAP_EFFECTORS:
            raise HeatmapSpecError(
                f"effector {self.effector!r} is not one of {', '.join(HEATMAP_EFFECTORS)}"
            )
        try:
            centre = tuple(float(c) for c in self.centre_m)  # type: ignore[union-attr]
        except (TypeError, ValueError) as exc:
            raise HeatmapSpecError(f"centre_m must be 3 numbers, got {self.centre_m!r}") from exc
        if len(centre) != 3 or not all(math.isfinite(c) and abs(c) <= MAX_CENTRE_M for c in centre):
            raise HeatmapSpecError(
                f"centre_m must be 3 finite numbers within {MAX_CENTRE_M:g} m of the origin, "
                f"got {self.centre_m!r}"
            )
        object.__setattr__(self, "centre_m", centre)
        for name, n_name in (("width_m", "n_u"), ("height_m", "n_v"), ("depth_m", "n_w")):
            n = _positive_int(n_name, getattr(self, n_name), 1, MAX_POINTS_PER_AXIS)
            size = _length(name, getattr(self, name))
            if n > 1 and size <= 0.0:
                raise HeatmapSpecError(f"{name} must be > 0 m for {n_name} = {n} points")
            object.__setattr__(self, n_name, n)
            object.__setattr__(self, name, size)
        if self.n_points > MAX_POINTS:
            raise HeatmapSpecError(
                f"n_u x n_v x n_w = {self.n_points} points; at most {MAX_POINTS} per map"
            )

    @property
    def n_points(self) -> int:
        """Number of grid points."""
        return self.n_u * self.n_v * self.n_w

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(n_w, n_v, n_u)``: the grid-order arrays reshape to this."""
        return self.n_w, self.n_v, self.n_u

    @property
    def spacing_m(self) -> float:
        """Smallest distance between neighbouring points (``inf`` for a single point)."""
        steps = [
            size / (n - 1)
            for size, n in (
                (self.width_m, self.n_u),
                (self.height_m, self.n_v),
                (self.depth_m, self.n_w),
            )
            if n > 1
        ]
        return min(steps, default=math.inf)

    def points_m(self) -> np.ndarray:
        """Grid points, shape ``(n_points, 3)``, world metres, in grid order.

        Grid order: point ``(iw * n_v + iv) * n_u + iu`` sits at
        ``centre + (iu / (n_u - 1) - 1/2) width e_u + (iv / (n_v - 1) - 1/2) height e_v
        + (iw / (n_w - 1) - 1/2) depth e_w`` (the offset is 0 along an axis with one point).
        """
        iu, iv, iw = PLANE_AXES[self.plane]

        def offsets(size: float, n: int) -> np.ndarray:
            return np.linspace(-size / 2, size / 2, n) if n > 1 else np.zeros(1)

        w, v, u = np.meshgrid(
            offsets(self.depth_m, self.n_w),
            offsets(self.height_m, self.n_v),
            offsets(self.width_m, self.n_u),
            indexing="ij",
        )
        out = np.tile(np.asarray(self.centre_m, dtype=float), (self.n_points, 1))
        out[:, iu] += u.ravel()
        out[:, iv] += v.ravel()
        out[:, iw] += w.ravel()
        return out


def _empty_index() -> np.ndarray:
    return np.zeros(0, dtype=int)


@dataclass(frozen=True, eq=False)
class Heatmap:
    """The metrics at each computed grid point (all arrays share the first dimension N).

    A complete map has ``N = spec.n_points`` in grid order (:meth:`HeatmapSpec.points_m`); a
    cancelled one holds only the points computed before the cancel, still in grid order, and
    ``grid_index`` says which they are.
    """

    spec: HeatmapSpec
    points_m: np.ndarray
    """Targets, ``(N, 3)`` world metres."""
    endurance_s: np.ndarray
    """Ma endurance of the critical DOF, seconds; ``inf`` = completes the schedule."""
    percent_capable: np.ndarray
    """Share of the population strong enough at the limiting DOF (min over DOF), percent."""
    peak_relative_load: np.ndarray
    """Largest ``|tau| / S_worker`` over the DOF."""
    reached: np.ndarray
    """Whether every target was met within ``UNREACHED_M`` (bool)."""
    cancelled: bool = False
    grid_index: np.ndarray = field(default_factory=_empty_index)
    """Grid-order index of each point."""
    critical_dof: tuple[str, ...] = ()
    """The critical DOF of each point."""

    @property
    def n(self) -> int:
        """Number of points computed."""
        return int(self.points_m.shape[0])

    def metric(self, name: HeatmapMetric) -> np.ndarray:
        """The array of one metric by name.

        Raises:
            HeatmapSpecError: Unknown metric.
        """
        if name not in METRICS:
            raise HeatmapSpecError(f"metric {name!r} is not one of {', '.join(METRICS)}")
        return np.asarray(getattr(self, name))


@dataclass(frozen=True)
class PointMetrics:
    """The lean path's numbers at one target (before the vectorised endurance)."""

    q: np.ndarray
    reached: bool
    peak_relative_load: float
    percent_capable: float
    critical_dof: str
    critical_torque_Nm: float
    critical_strength_Nm: float


@dataclass(frozen=True, eq=False)
class GridMetrics:
    """The lean path's numbers at many targets, one entry per point (before the endurance).

    Made by :meth:`PointSolver.metrics_many`; entry ``k`` equals :meth:`PointSolver.metrics`
    of the ``k``-th posture.
    """

    q: np.ndarray
    """``(N, nq)`` postures."""
    reached: np.ndarray
    """``(N,)`` whether every target was met within ``UNREACHED_M``."""
    peak_relative_load: np.ndarray
    """``(N,)`` largest ``|tau| / S_worker`` over the DOF."""
    percent_capable: np.ndarray
    """``(N,)`` smallest % capable over the DOF."""
    critical_dof: tuple[str, ...]
    """The DOF of the peak relative load, per point."""
    critical_torque_Nm: np.ndarray
    """``(N,)`` its torque."""
    critical_strength_Nm: np.ndarray
    """``(N,)`` the worker's strength there."""

    @property
    def n(self) -> int:
        """Number of points."""
        return int(self.reached.shape[0])

    def head(self, n: int) -> GridMetrics:
        """The first ``n`` points."""
        return GridMetrics(
            self.q[:n],
            self.reached[:n],
            self.peak_relative_load[:n],
            self.percent_capable[:n],
            self.critical_dof[:n],
            self.critical_torque_Nm[:n],
            self.critical_strength_Nm[:n],
        )

    @classmethod
    def concatenate(cls, parts: list[GridMetrics], nq: int) -> GridMetrics:
        """The points of ``parts`` in order (``nq`` shapes the postures of an empty list)."""
        if not parts:
            e = np.zeros(0)
            return cls(np.zeros((0, nq)), np.zeros(0, dtype=bool), e, e, (), e, e)
        return cls(
            np.concatenate([p.q for p in parts]),
            np.concatenate([p.reached for p in parts]),
            np.concatenate([p.peak_relative_load for p in parts]),
            np.concatenate([p.percent_capable for p in parts]),
            tuple(d for p in parts for d in p.critical_dof),
            np.concatenate([p.critical_torque_Nm for p in parts]),
            np.concatenate([p.critical_strength_Nm for p in parts]),
        )


class PointSolver:
    """The lean per-target path for one scenario and effector (models and loads built once).

    Args:
        scenario: The study (its stored posture is ignored: targets are solved).
        effector: The hand whose target moves.
    """

    def __init__(
        self,
        scenario: Scenario,
        effector: str = "right_hand",
        strength_tables: StrengthTables | None = None,
    ) -> None:
        self.scenario = scenario
        self.effector = effector
        self.worker: ResolvedWorker = resolve_worker(
            scenario.worker, scenario_strength_tables(scenario, strength_tables)
        )
        self.human: HumanModel = human_for(self.worker.anthropometry)
        self.loads = task_loads(scenario.task)
        self.strength = self.worker.strength_model()
        self._placed = place_loads(self.human, self.loads)
        self._targets = {str(k): v for k, v in scenario.task.targets.items()}
        self._template = self._targets.get(effector)
        centre = self._template.position_m if self._template is not None else (0.0, 0.0, 0.0)
        self._ik_template = ik_targets(self.task_at(centre))
        posture = scenario.posture
        self.held: PostureSpec | None = posture if posture and posture.solve_targets else None
        """A stored posture the targets are solved from, its locked DOF held at every point
        (a posture taken as it is would not follow the targets: ignored, as before)."""

    def task_at(self, position_m: ArrayLike) -> TaskSpec:
        """The task with the effector's target at ``position_m`` (its orientation kept)."""
        p = tuple(float(c) for c in np.asarray(position_m, dtype=float).reshape(3))
        target = (
            self._template.model_copy(update={"position_m": p})
            if self._template is not None
            else TargetSpec(position_m=p)  # type: ignore[arg-type]
        )
        targets = {**self._targets, self.effector: target}
        return self.scenario.task.model_copy(update={"targets": targets})

    def ik_targets_at(self, position_m: ArrayLike) -> dict[str, IKTarget]:
        """``ik_targets(self.task_at(position_m))``, without a pydantic copy of the task per point.

        The IK targets of the task are built once; per point only the effector's target is
        rebuilt with the new position (its orientation and weights kept), in the same order.
        """
        x, y, z = (float(c) for c in np.asarray(position_m, dtype=float).reshape(3))
        p = (x, y, z)
        template = self._ik_template
        return {**template, self.effector: replace(template[self.effector], position=p)}

    def posture_at(
        self, position_m: ArrayLike, q_start: np.ndarray | None = None
    ) -> ResolvedPosture:
        """The posture at one target in the task's mode (``q_start`` None: neutral, as assess)."""
        return resolve_task_posture(
            self.human,
            self.task_at(position_m),
            self.held,
            strength=self.strength,
            strength_z=self.worker.strength_z,
            q_start=q_start,
            loads=self.loads,
        )

    def solve(self, position_m: ArrayLike, q_start: np.ndarray | None = None) -> PointMetrics:
        """Posture, torques and strengths at one target: the per-point reference path.

        :meth:`posture_at`, then :meth:`metrics` (one ``static_analysis`` and strength lookup
        per point); :meth:`solve_many` is the same, batched.
        """
        return self.metrics(self.posture_at(position_m, q_start))

    @property
    def batches(self) -> bool:
        """Whether :meth:`solve_many` solves the postures together (``dls`` mode)."""
        return not predicts(self.scenario.task, self.held)

    def postures(self, positions_m: ArrayLike) -> list[ResolvedPosture]:
        """The posture at each target from neutral, as :meth:`solve` finds it.

        In ``dls`` mode the postures are solved as one batch (:func:`solve_ik_batch`, equal to
        one solve per target); in ``predict`` mode each is predicted on its own.
        """
        points = np.asarray(positions_m, dtype=float).reshape(-1, 3)
        if not self.batches:
            return [self.posture_at(p) for p in points]
        human = self.human
        start, options = solve_start(human, self.held, None, IK_OPTIONS)
        targets = [self.ik_targets_at(p) for p in points]
        coms = [balance_target_xy(human, t, start, self.loads) for t in targets]
        results = solve_ik_batch(
            human, [start] * len(points), targets, options, com_targets_xy=coms
        )
        return [
            ResolvedPosture(r.q, "ik", r, locked_dofs=options.locked_dofs, snapshot=r.snapshot)
            for r in results
        ]

    def solve_many(self, positions_m: ArrayLike) -> GridMetrics:
        """:meth:`solve` at each target from neutral: :meth:`postures`, then :meth:`metrics_many`."""
        return self.metrics_many(self.postures(positions_m))

    def metrics(self, posture: ResolvedPosture) -> PointMetrics:
        """Torques, strengths and the critical DOF of a solved posture (the lean path)."""
        human = self.human
        static = static_analysis(human, posture.snapshot, self.loads, data=human.thread_data())
        angles = human.joint_angles(posture.q)
        torques = dict(static.torques)
        estimates = self.strength.estimate_all(torques, angles)
        names = human.dof_names
        tau = np.fromiter((torques[n] for n in names), float, len(names))
        mean = np.fromiter((estimates[n].mean_Nm for n in names), float, len(names))
        sd = np.fromiter((estimates[n].sd_Nm for n in names), float, len(names))
        s_worker = worker_strength_from(mean, sd, self.worker.strength_z)
        relative = np.abs(tau) / s_worker
        capable = np.asarray(percent_capable(tau, mean, sd))
        i = int(np.argmax(relative))
        reached = posture.ik is None or posture.ik.position_error_m <= UNREACHED_M
        return PointMetrics(
            q=posture.q,
            reached=bool(reached),
            peak_relative_load=float(relative[i]),
            percent_capable=float(capable.min()),
            critical_dof=names[i],
            critical_torque_Nm=float(tau[i]),
            critical_strength_Nm=float(s_worker[i]),
        )

    def metrics_many(self, postures: list[ResolvedPosture]) -> GridMetrics:
        """:meth:`metrics` of many postures at once, as arrays over the postures.

        The same quantities, stacked: the forward kinematics of all postures
        (:meth:`KinematicBatch.from_configurations`, compiled), the static torques as subtree
        sums (:func:`~human_model.batch_statics.static_torques_batch`, feet support, the same
        loads), the strengths of every DOF in the direction of its torque at the posture's
        angles (:meth:`~human_model.strength.JointStrengthModel.mean_sd_series`), then
        ``S = max(mean + z sd, 0.01 mean)``, ``f = |tau| / S`` and
        ``100 Phi((mean - |tau|) / sd)`` as ``(N, 28)`` arrays. Equal to :meth:`metrics` per
        posture to rounding (the torques are summed in another order than RNEA's; tests hold
        them within 1e-9 relative). The snapshots the IK left are not read: copying 400 of
        them out of Pinocchio costs ~30 ms, the numpy kinematics of the stack ~1 ms.
        """
        human = self.human
        nq = human.model.nq
        if not postures:
            return GridMetrics.concatenate([], nq)
        qs = np.array([p.q for p in postures], dtype=float).reshape(-1, nq)
        kin = KinematicBatch.from_configurations(human, qs, compiled=True)
        tau = static_torques_batch(human, kin, self._placed)[:, BASE_NV:]
        names = human.dof_names
        mean, sd = self.strength.mean_sd_series(names, tau, qs[:, BASE_NQ:])
        s_worker = worker_strength_from(mean, sd, self.worker.strength_z)
        relative = np.abs(tau) / s_worker
        capable = np.asarray(percent_capable(tau, mean, sd))
        i = np.argmax(relative, axis=1)
        rows = np.arange(qs.shape[0])
        reached = np.array(
            [p.ik is None or p.ik.position_error_m <= UNREACHED_M for p in postures], dtype=bool
        )
        return GridMetrics(
            q=qs,
            reached=reached,
            peak_relative_load=relative[rows, i],
            percent_capable=capable.min(axis=1),
            critical_dof=tuple(names[k] for k in i.tolist()),
            critical_torque_Nm=tau[rows, i],
            critical_strength_Nm=s_worker[rows, i],
        )

    def endurance_s(self, torque_Nm: ArrayLike, strength_Nm: ArrayLike) -> np.ndarray:
        """Ma endurance over the schedule of torques at strengths (s), vectorised.

        ``k = 1/m``, closed form per segment (:class:`fatigue.MaFatigueModel`), the same model
        and schedule as the assessment's critical joint.
        """
        torque = np.asarray(torque_Nm, dtype=float).reshape(-1)
        strength = np.asarray(strength_Nm, dtype=float).reshape(-1)
        if torque.size == 0:
            return np.zeros(0)
        worker = self.worker
        model = MaFatigueModel(
            k_per_min=1.0 / worker.m_min, R_per_min=worker.R_per_min, strength_Nm=strength
        )
        schedule = torque_schedule(self.scenario.task.schedule, torque)
        return np.asarray(model.endurance_s(schedule), dtype=float).reshape(-1)


def heatmap(
    scenario: Scenario,
    spec: HeatmapSpec,
    *,
    progress: ProgressCallback | None = None,
    cancel: threading.Event | None = None,
    strength_tables: StrengthTables | None = None,
) -> Heatmap:
    """Endurance, % capable and peak relative load with the effector's target at each grid point.

    Args:
        scenario: The study; the effector's target moves over the grid, everything else stays
            (a stored posture is dropped; an effector without a target gets one).
        spec: The grid.
        progress: Called as ``progress(done, total)`` after each point (in ``dls`` mode the
            points of a batch are reported together once it is solved).
        cancel: When set, the map stops before its next point and returns the points so far
            with ``cancelled=True`` (a batch under way is finished first).
        strength_tables: The user strength table the scenario names (as loaded with it by
            :func:`app.scenario.load_scenario`); ``None``: built-in.

    Raises:
        HeatmapSpecError: ``spec`` is not a :class:`HeatmapSpec`.
        StrengthTableMismatchError: The scenario names a user table that was not passed in.
    """
    if not isinstance(spec, HeatmapSpec):
        raise HeatmapSpecError(f"spec must be a HeatmapSpec, got {type(spec).__name__}")
    solver = PointSolver(scenario, spec.effector, strength_tables)
    grid = spec.points_m()
    total = spec.n_points
    parts: list[GridMetrics] = []
    done = 0
    cancelled = False
    chunk = BATCH_POINTS if solver.batches else 1
    for start in range(0, total, chunk):
        if cancel is not None and cancel.is_set():
            cancelled = True
            break
        part = solver.solve_many(grid[start : start + chunk])
        for k in range(part.n):
            if cancel is not None and cancel.is_set():
                cancelled = True
                part = part.head(k)
                break
            done += 1
            if progress is not None:
                progress(done, total)
        parts.append(part)
        if cancelled:
            break
    results = GridMetrics.concatenate(parts, solver.human.model.nq)
    n = results.n
    return Heatmap(
        spec=spec,
        points_m=grid[:n].copy(),
        endurance_s=solver.endurance_s(results.critical_torque_Nm, results.critical_strength_Nm),
        percent_capable=results.percent_capable.copy(),
        peak_relative_load=results.peak_relative_load.copy(),
        reached=results.reached.copy(),
        cancelled=cancelled,
        grid_index=np.arange(n),
        critical_dof=results.critical_dof,
    )


# ------------------------------------------------------------------ colour scales


@dataclass(frozen=True)
class ColourBand:
    """One class of a heat-map colour scale: values from ``lower`` up to the next band's."""

    lower: float
    """Smallest value in the band (inclusive)."""
    rgb: tuple[int, int, int]
    label: str
    """Legend text."""


ENDURANCE_BANDS: tuple[ColourBand, ...] = (
    ColourBand(math.inf, (26, 150, 65), "completes the schedule"),
    ColourBand(240.0, (166, 217, 106), "fails after 4 min or more"),
    ColourBand(120.0, (254, 224, 80), "fails after 2 to 4 min"),
    ColourBand(60.0, (253, 141, 60), "fails after 1 to 2 min"),
    ColourBand(0.0, (215, 25, 28), "fails within 1 min"),
)
"""Endurance classes, highest first. Display choices (no literature threshold): whole minutes
of holding before the critical joint fails."""
PERCENT_CAPABLE_BANDS: tuple[ColourBand, ...] = (
    ColourBand(99.0, (26, 150, 65), "99 % or more capable"),
    ColourBand(90.0, (166, 217, 106), "90 to 99 %"),
    ColourBand(75.0, (254, 224, 80), "75 to 90 %"),
    ColourBand(25.0, (253, 141, 60), "25 to 75 %"),
    ColourBand(0.0, (215, 25, 28), "under 25 %"),
)
"""% capable classes, highest first. 99 %, 75 % and 25 % are the levels of the NIOSH (1981)
Work Practices Guide's action limit (99 % of men, 75 % of women capable) and maximum
permissible limit (25 % of men), which 3DSSPP's strength design and upper limits follow (tag U:
not read in the primary text here); 90 % is the Results table's highlight level."""
UNREACHED_RGB = (150, 150, 150)
"""Grey: the target cannot be reached (or the value is missing)."""
BANDS: dict[str, tuple[ColourBand, ...]] = {
    "endurance_s": ENDURANCE_BANDS,
    "percent_capable": PERCENT_CAPABLE_BANDS,
}


def heatmap_legend(metric: HeatmapMetric) -> tuple[ColourBand, ...]:
    """The colour scale of a metric, highest class first (grey :data:`UNREACHED_RGB` aside).

    Raises:
        HeatmapSpecError: Unknown metric.
    """
    if metric not in BANDS:
        raise HeatmapSpecError(f"metric {metric!r} is not one of {', '.join(METRICS)}")
    return BANDS[metric]


def heatmap_colors(
    values: ArrayLike, metric: HeatmapMetric, reached: ArrayLike | None = None
) -> np.ndarray:
    """RGB colour of each value on the metric's scale (:func:`heatmap_legend`), ``(N, 3)`` uint8.

    A value takes the colour of the highest band whose ``lower`` it reaches; NaN and
    unreached points (``reached`` False) are grey.

    Raises:
        HeatmapSpecError: Unknown metric, or ``reached`` of another length.
    """
    bands = heatmap_legend(metric)
    x = np.asarray(values, dtype=float).reshape(-1)
    out = np.empty((x.size, 3), dtype=np.uint8)
    out[:] = UNREACHED_RGB
    assigned = np.isnan(x)
    for band in bands:
        hit = ~assigned & (x >= band.lower)
        out[hit] = band.rgb
        assigned |= hit
    out[~assigned] = bands[-1].rgb  # below the lowest band (negative): the worst colour
    if reached is not None:
        ok = np.asarray(reached, dtype=bool).reshape(-1)
        if ok.size != x.size:
            raise HeatmapSpecError(f"reached has {ok.size} entries for {x.size} values")
        out[~ok] = UNREACHED_RGB
    return out
