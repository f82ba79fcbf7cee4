"""One IK solve as data: its priority levels, the batch rows it fills, its step and result.

:class:`ProblemLevels` sorts the tasks of a solve into the three priorities (support, targets,
holds); :class:`StepBatch` holds the batch-shaped buffers of the compiled step for problems of
one row layout; :class:`IKProblem` is one solve writing into its sample of a batch (the rows,
the numpy reference step, the result). The loop that runs problems is :mod:`.loop`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType

import numpy as np
import pinocchio as pin

from ..errors import InvalidTargetError
from ..kinematics import KinematicSnapshot
from ..model import BASE_NQ, BASE_NV, FOOT_EFFECTORS, HumanModel
from ..posture import Posture
from .limits import JointLimits, locked_angle_index
from .options import IKOptions
from .result import IKResult, TaskResidual
from .step import Level, StackedRows, StepSettings, limited_step
from .step_compiled import compiled_limited_step, compiled_step_available, frame_task_rows
from .targets import IKTarget
from .tasks import ComTask, FrameTask, Task, TaskStack


@lru_cache(maxsize=64)
def effector_frames(human: HumanModel) -> tuple[tuple[str, int], ...]:
    """(effector name, frame id) of a model, looked up once."""
    return tuple((name, human.frame_id(name)) for name in human.effector_names)


def problem_shape(human: HumanModel, targets: Mapping[str, IKTarget]) -> tuple[object, ...]:
    """What a problem's tasks and rows depend on besides the model and options.

    Per targeted effector (in the model's order): its name, whether it has an orientation, and
    its weights. Two solves of one shape can share a problem, aimed anew
    (:meth:`IKProblem.retarget`).
    """
    return tuple(
        (name, targets[name].rotation is not None, t.position_weight, t.orientation_weight)
        for name, _ in effector_frames(human)
        if (t := targets.get(name)) is not None
    )


def _build_levels(
    human: HumanModel, posture: Posture, targets: Mapping[str, IKTarget], opts: IKOptions
) -> tuple[list[FrameTask], list[FrameTask], list[FrameTask]]:
    hold = opts.hold_untargeted
    support, aimed, held = [], [], []
    for name, fid in effector_frames(human):
        if name in targets:
            t = targets[name]
            rot = t.rotation
            if rot is None and name in FOOT_EFFECTORS:
                rot = posture.frame_placement(fid).rotation.copy()  # a moved foot stays level
            aimed.append(
                FrameTask(fid, t.position_m, rot, t.position_weight, t.orientation_weight, name)
            )
        elif hold and name in FOOT_EFFECTORS:
            support.append(FrameTask.hold(posture, fid, True, name))
        elif hold and opts.hold_hands_and_head:
            held.append(FrameTask.hold(posture, fid, False, name))
    return support, aimed, held


@lru_cache(maxsize=64)
def _step_scale_for(
    dof_names: tuple[str, ...], joint_weights: tuple[tuple[str, float], ...]
) -> np.ndarray:
    weights = np.ones(BASE_NV + len(dof_names))
    for i, name in enumerate(dof_names):
        for key, w in joint_weights:
            if key in name:
                weights[BASE_NV + i] = w
                break
    weights[:BASE_NV] = dict(joint_weights).get("pelvis", 1.0)
    scale = 1.0 / np.sqrt(weights)
    scale.setflags(write=False)
    return scale


def step_scale(human: HumanModel, joint_weights: tuple[tuple[str, float], ...]) -> np.ndarray:
    """``1 / sqrt(w)`` per tangent coordinate: the change of variables of the weighted step."""
    return _step_scale_for(human.dof_names, joint_weights)


def solve_limits(human: HumanModel, opts: IKOptions, q_start: np.ndarray) -> JointLimits:
    """The limits one solve keeps: the model's, with ``opts.locked_dofs`` held at ``q_start``.

    Raises:
        InvalidPostureError: A locked name is not a DOF of the model.
    """
    limits = JointLimits.of(human)
    if not opts.locked_dofs:
        return limits
    return limits.holding(locked_angle_index(human, opts.locked_dofs), q_start)


def checked_com_xy(com_target_xy: np.ndarray | tuple[float, float] | None) -> np.ndarray | None:
    """The centre-of-mass floor target as a ``(2,)`` array (None stays None).

    Raises:
        InvalidTargetError: ``com_target_xy`` is not 2 finite numbers.
    """
    if com_target_xy is None:
        return None
    com_xy = np.asarray(com_target_xy, dtype=float).reshape(-1)
    if com_xy.size != 2 or not np.all(np.isfinite(com_xy)):
        raise InvalidTargetError(f"com_target_xy must be 2 finite numbers, got {com_target_xy!r}")
    return com_xy


@dataclass(frozen=True)
class ProblemLevels:
    """The tasks of one solve by priority, before any buffer is laid out."""

    support: list[FrameTask]
    """Feet without a target, held where they stand."""
    aimed: list[FrameTask]
    """The targets."""
    third: list[Task]
    """Other held effectors and the centre-of-mass aim (dropped while polishing)."""

    @classmethod
    def build(
        cls,
        human: HumanModel,
        posture: Posture,
        targets: Mapping[str, IKTarget],
        opts: IKOptions,
        com_target_xy: np.ndarray | tuple[float, float] | None,
    ) -> ProblemLevels:
        """The levels of ``targets`` at ``posture`` (holds where the effectors stand now).

        Raises:
            InvalidTargetError: ``com_target_xy`` is not 2 finite numbers.
        """
        support, aimed, held = _build_levels(human, posture, targets, opts)
        third: list[Task] = list(held)
        com_xy = checked_com_xy(com_target_xy)
        if com_xy is not None:
            third.append(ComTask(com_xy))
        return cls(support, aimed, third)

    def retarget(
        self, posture: Posture, targets: Mapping[str, IKTarget], com_xy: np.ndarray | None
    ) -> None:
        """Aim the same tasks anew, as :meth:`build` would for ``targets`` at ``posture``.

        ``targets`` must have the shape the levels were built for (the same effectors, each
        with or without an orientation); the held effectors are held where they stand now.
        """
        for task in self.aimed:
            target = targets[task.name]
            rot = target.rotation
            if rot is None and task.name in FOOT_EFFECTORS:
                rot = posture.frame_placement(task.frame_id).rotation.copy()
            task.retarget(target.position_m, rot)
        for held in (*self.support, *self.third):
            if isinstance(held, ComTask):
                assert com_xy is not None  # the shape has a centre-of-mass task
                held.retarget(com_xy)
                continue
            placement = posture.frame_placement(held.frame_id)
            held_rotation = None if held.rotation is None else placement.rotation.copy()
            held.retarget(placement.translation.copy(), held_rotation)

    @property
    def stacked(self) -> list[list[Task]]:
        """The non-empty levels in priority order (the third last)."""
        out: list[list[Task]] = [list(level) for level in (self.support, self.aimed) if level]
        if self.third:
            out.append(list(self.third))
        return out

    @property
    def layout(self) -> tuple[tuple[int, ...], bool]:
        """(rows per stacked level, whether the last is the third).

        Problems with the same layout can share one batch of the compiled step.
        """
        return tuple(sum(t.dim for t in level) for level in self.stacked), bool(self.third)


_ONLY_SAMPLE = np.zeros(1, dtype=np.int64)
"""The sample list of a batch of one."""


@dataclass
class StepBatch:
    """The compiled step's batch-shaped inputs and output for ``B`` problems of one layout."""

    rows: StackedRows
    n_levels: np.ndarray
    """``(B,)`` levels each sample uses this step."""
    polishing: np.ndarray
    """``(B,)`` bool."""
    q: np.ndarray
    """``(B, nq)``."""
    q_rest: np.ndarray
    lower: np.ndarray
    """``(B, n_angles)``."""
    upper: np.ndarray
    v: np.ndarray
    """``(B, nv)`` the steps."""
    n_primary: int
    scale: np.ndarray
    options: IKOptions

    def __post_init__(self) -> None:
        opts = self.options
        self.settings = StepSettings(
            opts.damping_min, opts.damping_error_gain, opts.max_step, opts.max_limit_passes
        )

    @classmethod
    def allocate(
        cls, layout: tuple[tuple[int, ...], bool], size: int, human: HumanModel, opts: IKOptions
    ) -> StepBatch:
        """Buffers for ``size`` problems of ``layout`` (filled as the problems are built)."""
        level_rows, has_third = layout
        level_start = np.concatenate([[0], np.cumsum(level_rows)]).astype(np.int64)
        n_rows = int(level_start[-1])
        nq, nv = human.model.nq, human.model.nv
        n_angles = nv - BASE_NV
        return cls(
            rows=StackedRows(
                np.zeros((size, n_rows, nv)),
                np.zeros((size, n_rows)),
                np.ones((size, n_rows)),
                level_start,
            ),
            n_levels=np.zeros(size, dtype=np.int64),
            polishing=np.zeros(size, dtype=bool),
            q=np.zeros((size, nq)),
            q_rest=np.zeros((size, nq)),
            lower=np.zeros((size, n_angles)),
            upper=np.zeros((size, n_angles)),
            v=np.zeros((size, nv)),
            n_primary=len(level_rows) - int(has_third),
            scale=step_scale(human, opts.joint_weights),
            options=opts,
        )

    def step(self, problems: Sequence[IKProblem]) -> None:
        """One compiled step for each of ``problems`` (their rows filled), into ``v``."""
        if len(problems) == self.v.shape[0] == 1:
            samples = _ONLY_SAMPLE
        else:
            samples = np.fromiter((p.index for p in problems), np.int64, len(problems))
        opts = self.options
        compiled_limited_step(
            self.rows,
            samples,
            self.n_levels,
            self.n_primary,
            self.polishing,
            self.q,
            self.q_rest,
            self.lower,
            self.upper,
            self.scale,
            self.settings,
            opts.posture_gain,
            opts.max_secondary_step,
            self.v,
        )


@dataclass
class IKProblem:
    """One solve: its posture, its priority levels (stacks filling rows of a batch), its state."""

    human: HumanModel
    posture: Posture
    options: IKOptions
    tasks: ProblemLevels
    ranked: list[TaskStack]
    """The primary levels: support (held feet), then the targets."""
    hold: TaskStack | None
    """The third level (other held effectors, the centre of mass), dropped while polishing."""
    q_rest: np.ndarray
    limits: JointLimits
    scale: np.ndarray
    settings: StepSettings
    batch: StepBatch
    index: int
    """This problem's sample in ``batch``."""

    @classmethod
    def build(
        cls,
        human: HumanModel,
        posture: Posture,
        levels: ProblemLevels,
        opts: IKOptions,
        q_rest: np.ndarray,
        batch: StepBatch,
        index: int,
    ) -> IKProblem:
        """The problem of ``levels``, its stacks writing into row block ``index`` of ``batch``."""
        nv = human.model.nv
        tol = (opts.position_tolerance_m, opts.orientation_tolerance_rad)
        rows = batch.rows
        stacks = [
            TaskStack(level, nv, tol, rows.jac[index, a:b], rows.err[index, a:b])
            for level, a, b in zip(
                levels.stacked, rows.level_start[:-1], rows.level_start[1:], strict=True
            )
        ]
        ranked = stacks[: batch.n_primary]
        hold = stacks[batch.n_primary] if levels.third else None
        limits = solve_limits(human, opts, posture.q)
        return cls(
            human=human,
            posture=posture,
            options=opts,
            tasks=levels,
            ranked=ranked,
            hold=hold,
            q_rest=q_rest,
            limits=limits,
            scale=step_scale(human, opts.joint_weights),
            settings=StepSettings(
                opts.damping_min, opts.damping_error_gain, opts.max_step, opts.max_limit_passes
            ),
            batch=batch,
            index=index,
        )

    def __post_init__(self) -> None:
        self._write_sample()
        self._primary = _PrimaryRows.of(self.ranked)
        self._polishing = False
        self._rows = _CompiledRows.of(self)

    def _write_sample(self) -> None:
        """This problem's row weights, rest posture and limits into its sample of the batch."""
        batch, b, hold = self.batch, self.index, self.hold
        batch.rows.row_weight[b] = np.concatenate(
            [s.sqrt_w for s in self.ranked]
            + ([np.full(hold.rows, self.options.hold_gain)] if hold else [])
        )
        batch.q_rest[b] = self.q_rest
        batch.lower[b] = self.limits.lower_rad
        batch.upper[b] = self.limits.upper_rad

    def retarget(
        self,
        posture: Posture,
        targets: Mapping[str, IKTarget],
        q_rest: np.ndarray,
        com_xy: np.ndarray | None,
    ) -> None:
        """Make this problem the one :meth:`build` would make for a new solve of its shape.

        The tasks are aimed anew (:meth:`ProblemLevels.retarget`), and the sample of the
        batch (shared with other problems of the same layout) is written again.
        """
        self.posture = posture
        self.tasks.retarget(posture, targets, com_xy)
        self.q_rest = q_rest
        if self.options.locked_dofs:
            self.limits = solve_limits(self.human, self.options, posture.q)
        self._write_sample()
        self._rows.retarget()
        self._polishing = False

    @property
    def compiled(self) -> bool:
        """Whether the step (and the error measures) run compiled."""
        return self.options.compiled_step and compiled_step_available()

    def evaluate(self) -> tuple[float, float]:
        """(largest squared error-to-tolerance ratio, weighted cost) of the primary levels.

        ``cost = sum w e^2``; the ratio is taken per 3-row block (position or orientation).
        The errors stay in the stacks' buffers for the step.
        """
        if self.compiled:
            return self._rows.evaluate(self.posture, self._primary)
        for stack in self.ranked:
            stack.error(self.posture)
        errors = [stack.error_buffer for stack in self.ranked]
        worst = max(s.worst_ratio_sq(e) for s, e in zip(self.ranked, errors, strict=True))
        cost = sum(
            float(np.dot(s.sqrt_w * e, s.sqrt_w * e))
            for s, e in zip(self.ranked, errors, strict=True)
        )
        return worst, cost

    def levels(self, polishing: bool) -> tuple[list[Level], np.ndarray]:
        """The step's levels (weighted rows, scaled columns) and its scaled secondary gradient.

        While polishing, the third level and the posture pull are left out.
        """
        posture, opts, scale = self.posture, self.options, self.scale
        levels = [
            ((s.sqrt_w[:, None] * scale[None, :]) * s.jacobian(posture), s.sqrt_w * s.error_buffer)
            for s in self.ranked
        ]
        secondary = np.zeros(scale.size)
        if polishing:
            return levels, secondary
        if self.hold is not None:
            row_scale = opts.hold_gain * np.broadcast_to(scale, (self.hold.rows, scale.size))
            levels.append(
                (row_scale * self.hold.jacobian(posture), opts.hold_gain * self.hold.error(posture))
            )
        secondary = opts.posture_gain * pin.difference(self.human.model, posture.q, self.q_rest)
        secondary[:BASE_NV] = 0.0
        peak = float(np.max(np.abs(secondary)))
        if peak > opts.max_secondary_step:
            secondary *= opts.max_secondary_step / peak
        return levels, secondary / scale

    def prepare_step(self, polishing: bool) -> None:
        """Say whether the next step polishes (no third level, no posture pull)."""
        self._polishing = polishing

    def step(self) -> np.ndarray:
        """The numpy reference step ``v`` at the current posture (:func:`limited_step`).

        The primary levels' errors are those :meth:`evaluate` left in the buffers.
        """
        levels, secondary = self.levels(self._polishing)
        return limited_step(
            levels,
            secondary,
            self.posture.q[BASE_NQ:],
            self.limits,
            self.scale,
            self.settings,
            len(self.ranked),
        )

    def fill_step_rows(self) -> None:
        """Write this problem's Jacobians (and third-level rows) into the batch for its step."""
        posture, batch, b = self.posture, self.batch, self.index
        n_levels = len(self.ranked)  # their rows were written by evaluate()
        if not self._polishing and self.hold is not None:
            self._rows.write_third(posture)
            n_levels += 1
        batch.n_levels[b] = n_levels
        batch.polishing[b] = self._polishing
        batch.q[b] = posture.q

    def result(self, converged: bool, iterations: int, rows_current: bool = False) -> IKResult:
        """The result at the current posture.

        With ``rows_current`` (the last :meth:`evaluate` ran at this posture), the residuals of
        the tasks the compiled kernel writes are read off their rows.
        """
        posture, lv = self.posture, self.tasks
        from_rows = self._rows.row_of if rows_current and self.compiled else {}
        err = self._rows.err
        residuals = {}
        roles = (("support", lv.support), ("target", lv.aimed), ("hold", lv.third))
        for role, level in roles:
            for task in level:
                r = from_rows.get(id(task))
                if r is None:
                    pos, rot = task.residual(posture)
                else:
                    e = err[r : r + task.dim].tolist()
                    pos = math.hypot(e[0], e[1], e[2])
                    rot = math.hypot(e[3], e[4], e[5]) if task.dim == 6 else 0.0
                residuals[task.name] = TaskResidual(pos, rot, role)
        on_limit = JointLimits.of(self.human).angles_on_limit(
            posture.q
        )  # model limits: held DOF are not on one
        return IKResult(
            q=np.array(posture.q),
            converged=converged,
            iterations=iterations,
            residuals=MappingProxyType(residuals),
            dofs_at_limit=tuple(n for n, hit in zip(self.human.dof_names, on_limit) if hit),
            snapshot=KinematicSnapshot.from_posture(posture),
        )


@lru_cache(maxsize=512)
def _support_mask(model: pin.Model, frame_id: int) -> np.ndarray:
    """Tangent columns that move a frame: the DOF of its joint and of the joint's ancestors."""
    mask = np.zeros(model.nv, dtype=bool)
    for j in model.supports[model.frames[frame_id].parentJoint]:
        if j > 0:
            joint = model.joints[j]
            mask[joint.idx_v : joint.idx_v + joint.nv] = True
    mask.setflags(write=False)
    return mask


@lru_cache(maxsize=512)
def _support_stack(model: pin.Model, frame_ids: tuple[int, ...]) -> np.ndarray:
    """``(K, nv)`` :func:`_support_mask` of each frame, stacked."""
    out = np.zeros((len(frame_ids), model.nv), dtype=bool)
    for k, fid in enumerate(frame_ids):
        out[k] = _support_mask(model, fid)
    out.setflags(write=False)
    return out


_EYE3 = np.eye(3)
_EYE3.setflags(write=False)


@dataclass
class _CompiledRows:
    """How the compiled path writes one problem's rows.

    Frame tasks with first-order rows (positions, holds) are written by the kernel
    :func:`~.step_compiled.frame_task_rows` from the frame placements and Pinocchio's joint
    Jacobians; the others (exact orientation targets, the centre of mass) by their own
    ``write_error`` / ``write_jacobian``.
    """

    err: np.ndarray
    jac: np.ndarray
    frame_ids: list[int]
    placements: np.ndarray
    support: np.ndarray
    orientation: np.ndarray
    row0: np.ndarray
    target_p: np.ndarray
    target_rt: np.ndarray
    primary_python: list[tuple[Task, slice]]
    third_python: list[tuple[Task, slice]]
    row_of: dict[int, int]
    """``id(task)`` to its first row, for the tasks the kernel writes."""
    kernel_tasks: tuple[FrameTask, ...]
    """The tasks the kernel writes, in the order of ``target_p``."""

    @classmethod
    def of(cls, problem: IKProblem) -> _CompiledRows:
        rows, b = problem.batch.rows, problem.index
        model = problem.human.model
        kernel: list[tuple[FrameTask, int]] = []
        primary_python: list[tuple[Task, slice]] = []
        third_python: list[tuple[Task, slice]] = []
        stacks = [(s, True) for s in problem.ranked]
        if problem.hold is not None:
            stacks.append((problem.hold, False))
        for k, (stack, primary) in enumerate(stacks):
            start = int(rows.level_start[k])
            for task, sl in zip(stack.tasks, stack.slices, strict=True):
                first_order = isinstance(task, FrameTask) and (
                    task.rotation is None or not task.exact_orientation_jacobian
                )
                if first_order:
                    kernel.append((task, start + sl.start))  # type: ignore[arg-type]
                else:
                    block = slice(start + sl.start, start + sl.stop)
                    (primary_python if primary else third_python).append((task, block))
        n = len(kernel)
        eye = _EYE3
        frame_ids = tuple(t.frame_id for t, _ in kernel)
        return cls(
            err=rows.err[b],
            jac=rows.jac[b],
            frame_ids=list(frame_ids),
            placements=np.zeros((n, 4, 4)),
            support=_support_stack(model, frame_ids),
            orientation=np.array([t.rotation is not None for t, _ in kernel], dtype=bool),
            row0=np.array([r for _, r in kernel], dtype=np.int64),
            target_p=np.array([t.position_m for t, _ in kernel]).reshape(n, 3),
            target_rt=np.array(
                [eye if t.rotation is None else t.rotation.T for t, _ in kernel]
            ).reshape(n, 3, 3),
            primary_python=primary_python,
            third_python=third_python,
            row_of={id(t): r for t, r in kernel},
            kernel_tasks=tuple(t for t, _ in kernel),
        )

    def retarget(self) -> None:
        """Copy the kernel tasks' (new) targets into ``target_p`` and ``target_rt``."""
        for k, task in enumerate(self.kernel_tasks):
            self.target_p[k] = task.position_m
            if task.rotation is not None:
                self.target_rt[k] = task.rotation.T

    def evaluate(self, posture: Posture, primary: _PrimaryRows) -> tuple[float, float]:
        """Write the primary rows (and the kernel's third-level rows); the primary measures."""
        for task, sl in self.primary_python:
            task.write_error(posture, self.err[sl])
            task.write_jacobian(posture, self.jac[sl])
        oMf = posture.data.oMf
        placements = self.placements
        for k, fid in enumerate(self.frame_ids):
            placements[k] = oMf[fid].homogeneous
        return frame_task_rows(
            placements,
            posture.data.J,
            self.support,
            self.orientation,
            self.row0,
            self.target_p,
            self.target_rt,
            self.err,
            self.jac,
            primary.sqrt_w,
            primary.inv_tol_sq,
        )

    def write_third(self, posture: Posture) -> None:
        """The third level's rows the kernel does not write (the centre of mass)."""
        for task, sl in self.third_python:
            task.write_error(posture, self.err[sl])
            task.write_jacobian(posture, self.jac[sl])


@dataclass(frozen=True)
class _PrimaryRows:
    """Row weights and per-block inverse squared tolerances of the primary levels."""

    sqrt_w: np.ndarray
    inv_tol_sq: np.ndarray

    @classmethod
    def of(cls, ranked: list[TaskStack]) -> _PrimaryRows:
        if not ranked:
            return cls(np.zeros(0), np.zeros(0))
        return cls(
            np.concatenate([s.sqrt_w for s in ranked]),
            np.concatenate([s.inv_tol_sq for s in ranked]),
        )
