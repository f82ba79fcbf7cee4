r"""Joint limits: the one place that projects postures into them and locks DOF against them.

Every IK loop meets the same question: a step ``v`` would carry some angles out of
``[q^L, q^U]``. The answer is an active set: lock those DOF (remove their columns, fix their
step), solve again, and repeat until no free DOF leaves the limits or the pass budget is spent
(:func:`solve_with_locks`). Two rules say which DOF to lock and where to:

* :meth:`JointLimits.crossing`: a free DOF whose step would cross a limit is moved exactly onto
  it, ``v_i = q_i^{bound} - q_i`` (the DLS solver);
* :meth:`JointLimits.pushing_out`: a DOF already on a limit (within :data:`AT_LIMIT_RAD`) whose
  step points outward stays where it is, ``v_i = 0`` (the prediction's projection and its
  Levenberg-Marquardt step).

Coordinates: ``q`` has the free-flyer's ``BASE_NQ`` entries first, ``v`` its ``BASE_NV``; the
limits bound the angles ``q[BASE_NQ:]``, which are the ``v[BASE_NV:]`` coordinates.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache, partial
from typing import TypeVar

import numpy as np

from ..errors import InvalidPostureError
from ..model import BASE_NQ, BASE_NV, HumanModel

AT_LIMIT_RAD = 1e-9
"""An angle this close to a limit is on it."""

StepT = TypeVar("StepT")


@dataclass
class LimitLocks:
    """The active set of one step: which tangent coordinates are locked and their fixed step."""

    free: np.ndarray
    """``(nv,)`` bool: True where the DOF may still move."""
    v_locked: np.ndarray
    """``(nv,)`` the step of each locked DOF (0 where free), radians."""

    @classmethod
    def none(cls, nv: int) -> LimitLocks:
        """Nothing locked."""
        return cls(np.ones(nv, dtype=bool), np.zeros(nv))

    def lock(self, index_v: np.ndarray, step: np.ndarray | float = 0.0) -> None:
        """Lock the tangent coordinates ``index_v`` with the given fixed step."""
        self.free[index_v] = False
        self.v_locked[index_v] = step


@dataclass(frozen=True)
class JointLimits:
    """Lower and upper bounds of the angles of one model.

    Args:
        lower_rad: Lower limit per angle, radians (``q[BASE_NQ:]`` order).
        upper_rad: Upper limit per angle, radians.
    """

    lower_rad: np.ndarray
    upper_rad: np.ndarray

    @classmethod
    def of(cls, human: HumanModel) -> JointLimits:
        """The limits of ``human``'s angles."""
        return cls(human.lower_limits_rad, human.upper_limits_rad)

    def holding(self, angle_index: np.ndarray, q: np.ndarray) -> JointLimits:
        """These limits with the angles ``angle_index`` held where ``q`` has them.

        A held angle's lower and upper limits are both its angle in ``q`` (clamped into its
        own limits first), so every solver's limit handling keeps it exactly there: the step
        that would move it is locked at 0 (:meth:`crossing`, :meth:`pushing_out`) and the
        final projection (:meth:`clamp`) restores it.

        Args:
            angle_index: Indices into the angles (``q[BASE_NQ:]`` order) to hold.
            q: The configuration whose angles are held.
        """
        if angle_index.size == 0:
            return self
        held = np.clip(
            q[BASE_NQ + angle_index], self.lower_rad[angle_index], self.upper_rad[angle_index]
        )
        lower, upper = self.lower_rad.copy(), self.upper_rad.copy()
        lower[angle_index] = held
        upper[angle_index] = held
        lower.setflags(write=False)
        upper.setflags(write=False)
        return JointLimits(lower, upper)

    @property
    def nv(self) -> int:
        """Size of a tangent vector of the model."""
        return BASE_NV + int(self.lower_rad.size)

    def clamp(self, q: np.ndarray) -> np.ndarray:
        """A copy of ``q`` with every angle projected into its limits."""
        out = np.array(q, dtype=float)
        out[BASE_NQ:] = np.clip(out[BASE_NQ:], self.lower_rad, self.upper_rad)
        return out

    def clamp_inplace(self, q: np.ndarray) -> np.ndarray:
        """:meth:`clamp` on ``q`` itself (a configuration the caller owns); returns ``q``."""
        angles = q[BASE_NQ:]  # = np.clip(angles, lower, upper), without clip's overhead (~4 us)
        np.maximum(angles, self.lower_rad, out=angles)
        np.minimum(angles, self.upper_rad, out=angles)
        return q

    def on_limit(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Masks over ``nv``: DOF on their lower limit, DOF on their upper limit."""
        angles = q[BASE_NQ:]
        low = np.zeros(self.nv, dtype=bool)
        high = np.zeros(self.nv, dtype=bool)
        low[BASE_NV:] = angles <= self.lower_rad + AT_LIMIT_RAD
        high[BASE_NV:] = angles >= self.upper_rad - AT_LIMIT_RAD
        return low, high

    def angles_on_limit(self, q: np.ndarray) -> np.ndarray:
        """Mask over the angles: on either limit (within :data:`AT_LIMIT_RAD`)."""
        angles = q[BASE_NQ:]
        return (angles <= self.lower_rad + AT_LIMIT_RAD) | (angles >= self.upper_rad - AT_LIMIT_RAD)

    def crossing(
        self, angles: np.ndarray, step_v: np.ndarray, locks: LimitLocks
    ) -> tuple[np.ndarray, np.ndarray]:
        """Free DOF whose step would cross a limit, and the step that puts each on it.

        Returns:
            ``(index_v, step)``: tangent indices and ``bound - angle`` for each.
        """
        new = angles + step_v[BASE_NV:]
        lo, hi = self.lower_rad, self.upper_rad
        idx = np.flatnonzero(locks.free[BASE_NV:] & ((new < lo) | (new > hi)))
        bound = np.where(new[idx] < lo[idx], lo[idx], hi[idx])
        return BASE_NV + idx, bound - angles[idx]

    @staticmethod
    def pushing_out(
        low: np.ndarray, high: np.ndarray, step_v: np.ndarray, locks: LimitLocks
    ) -> tuple[np.ndarray, float]:
        """Free DOF on a limit (masks from :meth:`on_limit`) whose step points outward; step 0."""
        out = locks.free & ((low & (step_v < 0.0)) | (high & (step_v > 0.0)))
        return np.flatnonzero(out), 0.0

    @staticmethod
    def pushing_out_rule(
        low: np.ndarray, high: np.ndarray
    ) -> Callable[[np.ndarray, LimitLocks], tuple[np.ndarray, float]]:
        """:meth:`pushing_out` with the limit masks bound: a rule for :func:`solve_with_locks`."""
        return partial(JointLimits.pushing_out, low, high)


@lru_cache(maxsize=64)
def _angle_index_of(dof_names: tuple[str, ...], locked: tuple[str, ...]) -> np.ndarray:
    unknown = [name for name in locked if name not in dof_names]
    if unknown:
        raise InvalidPostureError(
            f"locked DOF {unknown[0]!r} is not a DOF of the model; the DOF are: "
            + ", ".join(dof_names)
        )
    index = np.array(sorted({dof_names.index(name) for name in locked}), dtype=np.int64)
    index.setflags(write=False)
    return index


def locked_angle_index(human: HumanModel, locked_dofs: tuple[str, ...]) -> np.ndarray:
    """Indices into the angles (``q[BASE_NQ:]`` order) of the DOF named ``locked_dofs``.

    Raises:
        InvalidPostureError: A name is not one of the model's DOF (the message lists them).
    """
    return _angle_index_of(human.dof_names, tuple(locked_dofs))


def solve_with_locks(
    step: Callable[[LimitLocks], StepT],
    blocked: Callable[[StepT, LimitLocks], tuple[np.ndarray, np.ndarray | float]],
    nv: int,
    max_passes: int,
) -> tuple[StepT, LimitLocks]:
    """The active-set loop shared by every solver: solve, lock what leaves the limits, repeat.

    Args:
        step: Solves with the given locks (locked columns removed, their step fixed).
        blocked: The DOF to lock after a step and their fixed step (a rule of
            :class:`JointLimits`).
        nv: Size of a tangent vector.
        max_passes: Solves at most; the locks found after the last one are still returned
            (the caller projects any remaining overshoot onto the limits).

    Returns:
        The last step and the locks (including those found after it).
    """
    locks = LimitLocks.none(nv)
    for _ in range(max(max_passes, 1)):
        result = step(locks)
        index_v, fixed = blocked(result, locks)
        if index_v.size == 0:
            break
        locks.lock(index_v, fixed)
    return result, locks
