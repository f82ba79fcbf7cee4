r"""Posture prediction: the least-effort posture that keeps the hands on their targets.

The body is redundant: the 34 coordinates (pelvis pose and 28 angles) are constrained by the
feet (12 rows) and the targets (3 or 6 rows each), which leaves a family of postures that all
meet the task. Damped least squares (:func:`~human_model.ik.solve_ik`) picks the one closest to
its start with a pull toward neutral; the predictor picks the one with the lowest cost
(:mod:`human_model.effort`, after Ma et al. 2009's multi-objective posture prediction):

.. math::
    \min_q\ C(q) = w_E E(q) + w_D D(q) + w_B B(q) = |r(q)|^2
    \quad \text{s.t.} \quad e(q) = 0, \quad q^L \le q_{angles} \le q^U

with ``e`` the stacked task errors (feet and targets). Method: a Levenberg-Marquardt
(Gauss-Newton) iteration in the null space of the task Jacobian, started from the DLS
solution, each step re-projected onto the task manifold:

1. ``Z`` = orthonormal basis of the null space of the task Jacobian ``J`` (SVD), ``K`` columns;
2. ``A = dr/d\alpha`` by forward differences of the residuals along the ``K`` columns
   (``A_k = (r(q \oplus h Z_k) - r(q)) / h``, ``h = 1e-6``), all columns' statics in one
   batched evaluation (``jacobian="columns"``: one RNEA per column, the reference path), the
   strengths linearised in their governing angle; ``jacobian="analytic"`` takes the exact
   derivatives instead (:meth:`CostEvaluator.residual_jacobian_analytic`, the ``h -> 0``
   limit of the differences: its postures differ from the differences' by the differences'
   ``O(h)`` error carried through the trials, a few 1e-6 rad);
3. the step ``\alpha = -(A^T A + \mu\,\mathrm{diag}(A^T A) + \mu_0 I)^{-1} A^T r``, in the subspace
   of ``\alpha`` that keeps the DOF on a limit from moving outward (active set, exact in
   ``\alpha`` so it needs no new differences);
4. ``q' = \Pi(q \oplus Z \alpha)`` with ``\Pi`` the projection into the joint limits, then
   damped Newton steps ``\delta = -J_F^T (J_F J_F^T + \lambda I)^{-1} e`` (free columns only, the
   IK's damping ``\lambda = \lambda_{min} + c |e|^2``) until every task is within the IK tolerance;
5. accept when ``C(q') < C(q)``, the tasks are met and the centre of pressure stays inside the
   support polygon (when it started inside); then ``\mu \leftarrow \mu / 3``, else
   ``\mu \leftarrow 4 \mu`` and back to 3.

It stops when the cost falls by less than ``1e-3`` relative over an accepted step, or after
``max_iterations``. Every accepted posture meets the tasks to the IK tolerance and lies in the
joint limits; if nothing better than the DLS posture is found, the DLS posture is returned.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from types import MappingProxyType
from typing import Literal

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dpotrf, dpotrs

from ..effort import CostEvaluator, PostureCost, PredictionInputError, PredictionWeights
from ..loads import HandLoad
from ..model import FOOT_EFFECTORS, HumanModel
from ..posture import Posture
from ..strength import JointStrengthModel
from ..support import inside_convex
from .limits import JointLimits, LimitLocks, solve_with_locks
from .problem import solve_limits
from .solver import IKOptions, IKResult, TargetLike, check_targets, solve_ik
from .targets import IKTarget
from .tasks import FrameTask, TaskStack

__all__ = ["DEFAULT_IK_OPTIONS", "JacobianPath", "PredictionResult", "predict_posture"]

JacobianPath = Literal["analytic", "batched", "columns"]
"""How the residual Jacobian is evaluated: its difference columns ``"batched"`` (all at once,
:meth:`CostEvaluator.residual_jacobian`) or ``"columns"`` (one statics call per column, the
reference path, :meth:`CostEvaluator.residual_jacobian_columns`), or ``"analytic"`` (exact
derivatives, :meth:`CostEvaluator.residual_jacobian_analytic`)."""

DEFAULT_IK_OPTIONS = IKOptions(hold_hands_and_head=False)
"""The DLS the prediction starts from: the assessment pipeline's (feet held, targets met,
free limbs pulled toward neutral, not frozen in space)."""
FD_STEP = 1e-6
"""Forward-difference step along a null-space direction (rad or m)."""
MU_START = 1e-3
"""Initial Levenberg-Marquardt damping, relative to the diagonal of ``A^T A``."""
MU_FLOOR = 1e-9
"""Absolute damping floor ``mu_0`` (keeps the normal equations positive definite)."""
MU_MAX = 1e8
"""Give up on a point when the damping needed to descend exceeds this."""
RELATIVE_DECREASE_TOL = 1e-3
"""Converged when an accepted step lowers the cost by less than this fraction."""
MAX_STEP = 0.2
"""Largest change of any coordinate in one step (rad or m)."""
PROJECTION_ITERATIONS = 8
"""Newton steps allowed to bring the tasks back within tolerance after a step."""
NEWTON_LIMIT_PASSES = 3
"""Solves per projection step with the DOF on a limit that push outward locked."""
LM_LIMIT_PASSES = 4
"""Solves per Levenberg-Marquardt trial with the DOF on a limit that push outward locked."""


@dataclass(frozen=True)
class PredictionResult:
    """Outcome of :func:`predict_posture`."""

    q: np.ndarray
    """Predicted configuration, size ``nq``, inside the joint limits."""
    ik: IKResult
    """The DLS solution the prediction started from."""
    cost_dls: PostureCost
    """Cost of the DLS posture."""
    cost: PostureCost
    """Cost of the predicted posture (``cost.total <= cost_dls.total``)."""
    position_error_m: float
    """Largest distance of a targeted effector from its target, metres (as
    :attr:`IKResult.position_error_m`)."""
    iterations: int
    """Accepted plus rejected Levenberg-Marquardt trials."""
    converged: bool
    """The DLS met its targets and the cost stopped decreasing before ``max_iterations``."""
    within_limits: bool
    """Every angle lies inside its joint limits."""
    residuals_m: Mapping[str, float]
    """Position error per constrained effector (targets and feet), metres."""

    @property
    def effort_reduction(self) -> float:
        """``1 - E_pred / E_dls``: the fraction of the DLS posture's effort removed."""
        if self.cost_dls.effort <= 0.0:
            return 0.0
        return 1.0 - self.cost.effort / self.cost_dls.effort


def _constraint_tasks(
    human: HumanModel,
    targets: Mapping[str, IKTarget],
    ik: IKResult,
    feet: Mapping[int, pin.SE3],
    solved: Posture,
    opts: IKOptions,
) -> list[FrameTask]:
    """What every predicted posture must keep, as IK tasks.

    * a target the DLS met (within the IK tolerance): the target itself;
    * a target the DLS could not meet: held where the DLS left the effector (its closest point);
    * a foot without a target: held where it stands in ``feet`` (frame id to placement);
    * with ``opts.hold_hands_and_head``, the other hands and the head: held at their DLS position.
    """
    tol_p, tol_r = opts.position_tolerance_m, opts.orientation_tolerance_rad
    tasks = []
    for name in human.effector_names:
        fid = human.frame_id(name)
        if name in targets:
            t = targets[name]
            rot = t.rotation
            if rot is None and name in FOOT_EFFECTORS:
                rot = feet[fid].rotation.copy()
            res = ik.residuals[name]
            if res.position_m <= tol_p and res.rotation_rad <= tol_r:
                tasks.append(
                    FrameTask(fid, t.position_m, rot, t.position_weight, t.orientation_weight, name)
                )
            else:
                tasks.append(FrameTask.hold(solved, fid, rot is not None, name))
        elif name in FOOT_EFFECTORS:
            tasks.append(FrameTask.held_at(feet[fid], fid, True, name))
        elif opts.hold_untargeted and opts.hold_hands_and_head:
            tasks.append(FrameTask.hold(solved, fid, False, name))
    return tasks


def _foot_placements(human: HumanModel, posture: Posture) -> dict[int, pin.SE3]:
    """Frame id to a copy of the world placement of each foot in ``posture``."""
    return {
        fid: posture.frame_placement(fid).copy()
        for fid in (human.frame_id(name) for name in FOOT_EFFECTORS)
    }


def _null_space(jac: np.ndarray) -> np.ndarray:
    """Orthonormal basis (columns) of the null space of ``jac`` (SVD, relative cut 1e-9)."""
    if jac.shape[0] == 0:
        return np.eye(jac.shape[1])
    _, sing, vt = np.linalg.svd(jac, full_matrices=True)
    rank = int(np.sum(sing > 1e-9 * max(float(sing[0]), 1e-12)))
    return vt[rank:].T.copy()


def _spd_solve(h: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``h^-1 b`` for a symmetric positive (semi)definite ``h``: Cholesky, else least squares."""
    chol, info = dpotrf(h, lower=0, clean=0)
    if info == 0:
        return np.asarray(dpotrs(chol, b)[0])
    return np.asarray(np.linalg.lstsq(h, b, rcond=None)[0])


def _free_newton_step(
    jac: np.ndarray, err: np.ndarray, damping: float, locks: LimitLocks
) -> np.ndarray:
    """Damped Newton step on the free columns: ``dv_F = J_F^T (J_F J_F^T + lambda I)^-1 (-e)``."""
    free = locks.free
    jf = jac[:, free]
    gram = jf @ jf.T
    gram.flat[:: gram.shape[0] + 1] += damping
    dv = np.zeros(jac.shape[1])
    dv[free] = jf.T @ _spd_solve(gram, -err)
    return dv


def _restricted_step(
    a: np.ndarray, r: np.ndarray, z: np.ndarray, mu: float, locks: LimitLocks
) -> np.ndarray:
    """LM step ``dv = Z alpha`` with ``dv[locked] = 0``: ``alpha = W beta``, ``W`` spans that set."""
    locked = ~locks.free
    w = _null_space(z[locked]) if locked.any() else np.eye(z.shape[1])
    if w.shape[1] == 0:
        return z @ np.zeros(z.shape[1])
    aw = a @ w
    h = aw.T @ aw
    h.flat[:: h.shape[0] + 1] += mu * np.diag(h) + MU_FLOOR
    beta = _spd_solve(h, -(aw.T @ r))
    return z @ (w @ beta)


def predict_posture(
    human: HumanModel,
    q_init: np.ndarray,
    targets: Mapping[str, TargetLike],
    *,
    loads: Sequence[HandLoad] = (),
    strength: JointStrengthModel,
    strength_z: float = 0.0,
    weights: PredictionWeights = PredictionWeights(),  # noqa: B008 - frozen, immutable
    ik_options: IKOptions = DEFAULT_IK_OPTIONS,
    com_target_xy: np.ndarray | tuple[float, float] | None = None,
    data: pin.Data | None = None,
    max_iterations: int = 40,
    jacobian: JacobianPath = "batched",
) -> PredictionResult:
    """The least-cost posture that meets the targets, starting from the DLS solution.

    Args:
        human: The model.
        q_init: Start of the DLS solve (warm start), size ``nq``.
        targets: Effector name to :class:`IKTarget` (or a bare world position in metres).
        loads: Loads at the effectors (tool weight, forces, moments), as for the dynamics.
        strength: The worker's strength model (e.g. ``JointStrengthModel.from_anthropometry``).
        strength_z: The worker's strength z-score (every joint at the same percentile).
        weights: Weights of effort, discomfort and balance.
        ik_options: Settings of the DLS solve; its tolerances are the ones the prediction keeps.
        com_target_xy: Centre-of-mass floor point for the DLS balance task (see
            :func:`human_model.balance.balanced_com_xy`); the prediction balances through its
            balance term instead.
        data: The calling thread's ``pinocchio.Data``.
        max_iterations: Cap on Levenberg-Marquardt trials (accepted or rejected), >= 0.
        jacobian: ``"batched"`` (the default), ``"columns"``, the per-column reference path
            the tests and ``benchmarks/bench_predict.py`` compare it with, or ``"analytic"``,
            the exact derivatives (compiled statics derivatives; see the module docstring).

    Returns:
        The prediction. An unreachable target keeps the DLS's closest point (the effector is
        held where the DLS left it) and ``converged=False``; no targets optimise the standing
        posture with the feet held. Never NaN, never outside the joint limits.

    Raises:
        InvalidTargetError: An unknown effector or a non-finite target.
        InvalidPostureError: ``q_init`` is malformed.
        InvalidLoadError: A load names an unknown effector.
        PredictionInputError: Bad weights, strength model, z-score or ``max_iterations``.
    """
    if not isinstance(max_iterations, int) or max_iterations < 0:
        raise PredictionInputError(f"max_iterations must be an int >= 0, got {max_iterations!r}")
    if jacobian not in ("analytic", "batched", "columns"):
        raise PredictionInputError(
            f"jacobian must be 'analytic', 'batched' or 'columns', got {jacobian!r}"
        )
    parsed = check_targets(human, targets)
    data = data if data is not None else human.thread_data()
    start = _foot_placements(
        human, Posture(human, human.clamp_to_limits(human.check_q(q_init)), data)
    )
    ik = solve_ik(human, q_init, parsed, ik_options, com_target_xy=com_target_xy, data=data)
    evaluator = CostEvaluator(human, loads, strength, strength_z, weights, ik.q, data)
    cost_dls = evaluator.cost(ik.q)
    posture = Posture(human, ik.q, data)
    solved_feet = _foot_placements(human, posture)
    tol = (ik_options.position_tolerance_m, ik_options.orientation_tolerance_rad)
    q, iterations, stalled = np.array(ik.q), 0, False
    # Feet where q_init has them (as the DLS was asked); when the DLS could not keep them there
    # (an unreachable target drags the body), where the DLS left them.
    feet_sources = [start, solved_feet] if ik_options.hold_untargeted else [solved_feet]
    for feet in feet_sources:
        posture.update(ik.q)  # a failed projection below moves it
        tasks = _constraint_tasks(human, parsed, ik, feet, posture, ik_options)
        constraints = TaskStack(tasks, human.model.nv, tol)
        optimizer = _Optimizer(
            human,
            evaluator,
            constraints,
            posture,
            cost_dls.cop_inside_support,
            ik_options,
            jacobian,
        )
        feasible = np.array(ik.q) if constraints.met(posture) else optimizer.project(ik.q)
        if feasible is not None:
            break
    if feasible is not None and max_iterations > 0:
        q, iterations, stalled = optimizer.run(feasible, max_iterations)
    cost = evaluator.cost(q)
    if not cost.total < cost_dls.total:
        q, cost = np.array(ik.q), cost_dls
    posture.update(q)
    residuals = {}
    for task in constraints.tasks:
        residuals[task.name] = task.residual(posture)[0]
    error = 0.0
    for name, t in parsed.items():
        reached = posture.frame_placement(human.frame_id(name)).translation
        error = max(error, float(np.linalg.norm(reached - t.position_m)))
    return PredictionResult(
        q=np.array(q),
        ik=ik,
        cost_dls=cost_dls,
        cost=cost,
        position_error_m=error,
        iterations=iterations,
        converged=ik.converged and stalled,
        within_limits=human.within_limits(q),
        residuals_m=MappingProxyType(residuals),
    )


class _Optimizer:
    """Levenberg-Marquardt in the task null space (see the module docstring)."""

    def __init__(
        self,
        human: HumanModel,
        evaluator: CostEvaluator,
        constraints: TaskStack,
        posture: Posture,
        keep_cop_inside: bool,
        opts: IKOptions,
        jacobian: JacobianPath = "batched",
    ) -> None:
        self.human = human
        self.residual_jacobian = {
            "analytic": evaluator.residual_jacobian_analytic,
            "batched": evaluator.residual_jacobian,
            "columns": evaluator.residual_jacobian_columns,
        }[jacobian]
        self.damping_min = opts.damping_min
        self.damping_gain = opts.damping_error_gain
        self.model = human.model
        self.evaluator = evaluator
        self.constraints = constraints
        self.posture = posture
        self.keep_cop_inside = keep_cop_inside
        self.limits = solve_limits(
            human, opts, posture.q
        )  # locked DOF held where the DLS kept them

    def project(self, q: np.ndarray) -> np.ndarray | None:
        """Newton steps onto the tasks with the limits kept; None if it does not get there."""
        posture, cons = self.posture, self.constraints
        posture.update(q)
        if cons.rows == 0:
            return q
        for _ in range(PROJECTION_ITERATIONS):
            if cons.met(posture, 0.5):
                return np.array(posture.q)
            err = cons.error(posture).copy()
            jac = cons.jacobian(posture).copy()
            low, high = self.limits.on_limit(posture.q)
            damping = self.damping_min + self.damping_gain * float(err @ err)
            dv, _ = solve_with_locks(
                partial(_free_newton_step, jac, err, damping),
                JointLimits.pushing_out_rule(low, high),
                self.model.nv,
                NEWTON_LIMIT_PASSES,
            )
            peak = float(np.max(np.abs(dv)))
            if peak > MAX_STEP:
                dv *= MAX_STEP / peak
            posture.update(self.limits.clamp(pin.integrate(self.model, posture.q, dv)))
        return np.array(posture.q) if cons.met(posture) else None

    def _acceptable(self, cop: np.ndarray | None) -> bool:
        if not self.keep_cop_inside:
            return True
        return cop is not None and inside_convex(self.evaluator.polygon_m, cop)

    def run(self, q0: np.ndarray, max_iterations: int) -> tuple[np.ndarray, int, bool]:
        """(best posture, trials used, whether it stopped on the decrease criterion)."""
        model, ev, cons = self.model, self.evaluator, self.constraints
        q = np.array(q0)
        f = float("inf")
        mu = MU_START
        trials = 0
        while trials < max_iterations:
            self.posture.update(q)
            z = _null_space(cons.jacobian(self.posture)) if cons.rows else np.eye(model.nv)
            if z.shape[1] == 0:
                return q, trials, True
            raw, jac, _ = self.residual_jacobian(q, z, FD_STEP)
            r = ev.row_weights * raw
            f = float(r @ r)
            a = ev.row_weights[:, None] * jac
            if not (np.isfinite(f) and np.all(np.isfinite(a))):
                return q, trials, False  # cannot happen with finite strengths; keep what we have
            low, high = self.limits.on_limit(q)
            improved = False
            while trials < max_iterations and mu < MU_MAX:
                trials += 1
                dv, locks = solve_with_locks(
                    partial(_restricted_step, a, r, z, mu),
                    JointLimits.pushing_out_rule(low, high),
                    model.nv,
                    LM_LIMIT_PASSES,
                )
                dv[~locks.free] = 0.0
                peak = float(np.max(np.abs(dv))) if dv.size else 0.0
                if peak > MAX_STEP:
                    dv *= MAX_STEP / peak
                if peak < 1e-12:
                    return q, trials, True
                candidate = self.project(self.limits.clamp(pin.integrate(model, q, dv)))
                if candidate is not None:
                    raw, cop = ev.raw_residuals(candidate)
                    r_new = ev.row_weights * raw
                    f_new = float(r_new @ r_new)
                    if np.isfinite(f_new) and f_new < f and self._acceptable(cop):
                        decrease = (f - f_new) / max(f, 1e-300)
                        q, f = candidate, f_new
                        mu = max(mu / 3.0, 1e-12)
                        improved = True
                        if decrease < RELATIVE_DECREASE_TOL:
                            return q, trials, True
                        break
                mu *= 4.0
            if not improved:
                return q, trials, mu >= MU_MAX
        return q, trials, False
