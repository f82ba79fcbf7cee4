r"""Damped-least-squares IK with task priorities, joint limits and a null-space posture pull.

Three priority levels are solved in turn, each in the null space of the ones above
(Siciliano & Slotine 1991 task-priority scheme, damped form):

1. support: feet without a target keep their placement (position and orientation);
2. targets: the effectors the user placed;
3. holds: other effectors without a target (the free hand, the head) keep their position,
   and the centre of mass is pulled over a balance point when one is given;

and in what is left, a pull toward a comfortable neutral posture ``k_p (q_rest - q)`` acts.
Projected into the null spaces, the holds and the pull never disturb the feet or the targets.
For level ``k`` with
weighted Jacobian ``J_k``, residual ``e_k``, and projector ``N`` of the levels above:

.. math::
    \tilde J = J_k N, \quad
    \Delta v = \tilde J^T (\tilde J \tilde J^T + \lambda_k I)^{-1} (-e_k - J_k v), \quad
    N \leftarrow N - \tilde J^T (\tilde J \tilde J^T + \lambda_k I)^{-1} \tilde J

with adaptive damping ``lambda_k = lambda_min + c |e_k|^2`` (Sugihara 2011,
Levenberg-Marquardt style): large away from a solution and near singularities that keep the
error from shrinking, vanishing as the error goes to zero. Joint limits are never violated: a
DOF whose step would cross a limit is moved exactly to it and locked (its column removed) and
the step is solved again; the result is projected into the limits as a last guard.

The pieces: the tasks and their stacks (:mod:`.tasks`, shared with the prediction), the step
(:mod:`.step`), the joint-limit active set (:mod:`.limits`, shared with the prediction), one
solve as data (:mod:`.problem`), the loop (:mod:`.loop`), and here :func:`solve_ik`, which
sets up a solve (reusing the thread's problem of the same shape) and runs the loop.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from typing import Any

import numpy as np
import pinocchio as pin

from ..model import HumanModel
from ..posture import Posture
from .loop import iterate
from .options import IKOptions
from .problem import IKProblem, ProblemLevels, StepBatch, checked_com_xy, problem_shape
from .result import IKResult
from .targets import IKTarget, TargetLike, check_targets

_THREAD = threading.local()
"""Per thread: the batches of one that single solves reuse (their buffers are rewritten)."""
_MAX_CACHED_BATCHES = 32


def _thread_cache(name: str) -> dict[tuple[object, ...], Any]:
    """The calling thread's cache ``name``, ready for one more entry.

    It is emptied when it holds :data:`_MAX_CACHED_BATCHES` entries.
    """
    cache: dict[tuple[object, ...], Any] | None = getattr(_THREAD, name, None)
    if cache is None:
        cache = {}
        setattr(_THREAD, name, cache)
    elif len(cache) >= _MAX_CACHED_BATCHES:
        cache.clear()
    return cache


def _single_batch(
    layout: tuple[tuple[int, ...], bool], human: HumanModel, opts: IKOptions
) -> StepBatch:
    """The calling thread's batch of one for this layout, model and options.

    Every buffer a solve reads is written by it first (the third level's rows before any step
    that uses them), so reusing one across solves changes nothing but the allocations.
    """
    key = (layout, human, opts)
    batch: StepBatch | None = getattr(_THREAD, "batches", {}).get(key)
    if batch is None:
        batch = _thread_cache("batches")[key] = StepBatch.allocate(layout, 1, human, opts)
    return batch


def solve_ik(
    human: HumanModel,
    q_init: np.ndarray,
    targets: Mapping[str, TargetLike],
    options: IKOptions | None = None,
    *,
    q_rest: np.ndarray | None = None,
    com_target_xy: np.ndarray | tuple[float, float] | None = None,
    data: pin.Data | None = None,
) -> IKResult:
    """Move effectors to their targets, starting from (warm-starting at) ``q_init``.

    Args:
        human: The model.
        q_init: Start configuration; angles outside the limits are first projected into them.
        targets: Effector name to :class:`IKTarget` (or a bare world position in metres).
        options: Solver settings.
        q_rest: Posture the null-space pull aims at; the model's neutral posture by default.
        com_target_xy: Optional floor point (x, y) for the centre of mass, solved at the third
            priority with the holds (see :func:`human_model.balance.balanced_com_xy`).
        data: The calling thread's ``pinocchio.Data``; a fresh one when omitted.

    Returns:
        The closest posture found. An unreachable but finite target gives ``converged=False``
        and the remaining distance in ``residuals``; it never raises and never returns NaN.

    Raises:
        InvalidTargetError: An unknown effector name or a non-finite target.
        InvalidPostureError: ``q_init`` has the wrong size or is not finite.
    """
    opts = options or IKOptions()
    parsed = check_targets(human, targets)
    q = human.clamp_to_limits(human.check_q(q_init))
    q_rest = human.q_neutral() if q_rest is None else human.check_q(q_rest)
    posture = Posture(human, q, data if data is not None else human.thread_data())
    problem = _thread_problem(human, posture, parsed, opts, q_rest, checked_com_xy(com_target_xy))
    return iterate([problem], shared_data=False)[0]


def _thread_problem(
    human: HumanModel,
    posture: Posture,
    targets: Mapping[str, IKTarget],
    opts: IKOptions,
    q_rest: np.ndarray,
    com_xy: np.ndarray | None,
) -> IKProblem:
    """The problem of one solve: the calling thread's last one of this shape, aimed anew.

    Built afresh the first time a shape is seen (and always without ``opts.reuse_setup``).
    """
    if not opts.reuse_setup:
        return _new_problem(human, posture, targets, opts, q_rest, com_xy)
    key = (human, opts, problem_shape(human, targets), com_xy is not None)
    problem: IKProblem | None = getattr(_THREAD, "problems", {}).get(key)
    if problem is None:
        problem = _new_problem(human, posture, targets, opts, q_rest, com_xy)
        _thread_cache("problems")[key] = problem
    else:
        problem.retarget(posture, targets, q_rest, com_xy)
    return problem


def _new_problem(
    human: HumanModel,
    posture: Posture,
    targets: Mapping[str, IKTarget],
    opts: IKOptions,
    q_rest: np.ndarray,
    com_xy: np.ndarray | None,
) -> IKProblem:
    levels = ProblemLevels.build(human, posture, targets, opts, com_xy)
    batch = _single_batch(levels.layout, human, opts)
    return IKProblem.build(human, posture, levels, opts, q_rest, batch, 0)
