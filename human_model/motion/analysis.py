r"""Analysis of a recorded motion over time: torques, the quasi-static check, fatigue.

* :func:`torque_series`: per-frame static joint torques, what
  :func:`human_model.dynamics.static_joint_torques` gives frame by frame (equal to round-off,
  about 1e-12 N*m), computed without its per-call validation and balance outputs: the same
  Pinocchio calls per frame, and the foot-reaction split vectorised over frames.
* :func:`quasi_static_check`: joint velocities and accelerations by central finite
  differences (``numpy.gradient`` on the sample times; the pelvis through
  ``pinocchio.difference``) and the inertial torques
  ``tau_inertial = RNEA(q, v, a) - g(q)``. **Criterion**: a frame and DOF is *too fast for a
  quasi-static analysis* when ``|tau_inertial| > max_ratio * max(|tau_static|, floor_Nm)``
  (defaults 10 % and 5 N*m) or when the joint's angular speed exceeds ``max_speed_rad_s``
  (default 180 deg/s). The inertial torque is taken with the pelvis free (its acceleration
  included), without re-sharing the ground reaction between the feet.
* Fatigue with a time-varying load: the relative load ``f = |tau| / strength`` per sample,
  held constant over each sample interval (zero-order hold, as
  :meth:`fatigue.Schedule.from_samples`; ``f = 0`` is rest). The Ma model is solved exactly
  per interval (``C <- C exp(-k f dt)`` in work, ``C <- 1 - (1 - C) exp(-R dt)`` in rest);
  the three-compartment model is integrated interval by interval with exact matrix
  exponentials of its affine regimes (:func:`tcc_capacity_series`; regime switches at sample
  boundaries, checked against :class:`fatigue.ThreeCompartmentModel`). Repeating the recording in cycles with
  rests builds the schedule by concatenation (recording, rest, recording, ...).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin

from fatigue import MaFatigueModel, RestSegment, Schedule, ThreeCompartmentModel
from fatigue.schedule import concatenate

from ..dynamics import HandLoad, add_world_force, share_ground_wrench
from ..errors import InvalidLoadError, InvalidPostureError
from ..model import BASE_NQ, BASE_NV, FOOT_EFFECTORS, HumanModel
from .errors import MotionError
from .trajectory import JointTrajectory

Support = Literal["feet", "pelvis"]
SECONDS_PER_MINUTE = 60.0
MAX_RELATIVE_LOAD = 0.999
"""Relative loads at or above strength are capped here (the fatigue models need f < 1)."""


def _configurations(human: HumanModel, motion: JointTrajectory | np.ndarray) -> np.ndarray:
    q = motion.configurations(human) if isinstance(motion, JointTrajectory) else motion
    q = np.asarray(q, dtype=float)
    nq = human.model.nq
    if q.ndim != 2 or q.shape[1] != nq:
        raise InvalidPostureError(f"configurations must have shape (N, {nq}), got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise InvalidPostureError(
            f"configuration of frame {int(np.argwhere(~np.isfinite(q))[0][0])} is not finite"
        )
    norms = np.linalg.norm(q[:, 3:BASE_NQ], axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-6):
        raise InvalidPostureError(
            f"pelvis quaternion of frame {int(np.argmax(np.abs(norms - 1.0) > 1e-6))} must "
            "have unit norm"
        )
    return q


def torque_series(
    human: HumanModel,
    motion: JointTrajectory | np.ndarray,
    loads: Sequence[HandLoad] = (),
    support: Support = "feet",
) -> np.ndarray:
    r"""Static torque per frame and DOF, N*m, shape (N, 28): ``static_joint_torques`` per frame.

    Per frame: ``tau = RNEA(q, 0, 0, f_ext)`` with the loads as external forces, then with
    ``support="feet"`` the ground wrench (the six base rows) is shared between the soles as
    in :mod:`human_model.dynamics` and ``tau -= sum_k J_k^T w_k``.

    Args:
        human: The model.
        motion: A trajectory, or configurations of shape (N, nq).
        loads: Loads at effectors, the same in every frame.
        support: ``"feet"`` or ``"pelvis"``.

    Raises:
        InvalidLoadError: Unknown effector or support.
        InvalidPostureError: Malformed configurations (frame named).
    """
    if support not in ("feet", "pelvis"):
        raise InvalidLoadError(f"support must be 'feet' or 'pelvis', got {support!r}")
    for load in loads:
        if load.effector not in human.effector_names:
            raise InvalidLoadError(
                f"load on unknown effector {load.effector!r}; valid: {', '.join(human.effector_names)}"
            )
    qs = _configurations(human, motion)
    out = np.empty((qs.shape[0], len(human.dof_names)))
    for lo in range(0, qs.shape[0], _CHUNK_FRAMES):
        out[lo : lo + _CHUNK_FRAMES] = _torque_chunk(
            human, qs[lo : lo + _CHUNK_FRAMES], loads, support
        )
    return out


_CHUNK_FRAMES = 2048
"""Frames whose foot Jacobians are held at once (2048 x 2 x 6 x 34 doubles, 6.7 MB)."""


def _torque_chunk(
    human: HumanModel, qs: np.ndarray, loads: Sequence[HandLoad], support: Support
) -> np.ndarray:
    """:func:`torque_series` for a block of frames: Pinocchio per frame, the rest vectorised."""
    model, data = human.model, human.create_data()
    gravity = float(-model.gravity.linear[2])
    zeros = np.zeros(model.nv)
    load_frames = [
        (
            load,
            human.frame_id(load.effector),
            model.frames[human.frame_id(load.effector)].parentJoint,
        )
        for load in loads
    ]
    feet = [human.frame_id(f) for f in FOOT_EFFECTORS]
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    n = qs.shape[0]
    tau = np.empty((n, model.nv))
    if support == "feet":
        base_rot = np.empty((n, 3, 3))
        base_pos = np.empty((n, 3))
        points = np.empty((n, 2, 3))
        jac = np.empty((n, 2, 6, model.nv))
    fext = pin.StdVec_Force()
    fext.extend([pin.Force.Zero() for _ in range(model.njoints)])
    for i, q in enumerate(qs):
        if support == "feet":
            pin.computeJointJacobians(model, data, q)
        else:
            pin.forwardKinematics(model, data, q)
        if load_frames:
            for _, _, joint in load_frames:
                fext[joint] = pin.Force.Zero()
            for load, fid, joint in load_frames:
                grip = pin.updateFramePlacement(model, data, fid)
                add_world_force(data, fext, joint, grip.translation, -load.force, -load.moment)
                if load.mass_kg > 0.0:
                    weight = np.array([0.0, 0.0, -load.mass_kg * gravity])
                    tool = grip.act(load.com_offset)
                    add_world_force(data, fext, joint, tool, weight, np.zeros(3))
            tau[i] = pin.rnea(model, data, q, zeros, zeros, fext)
        else:
            tau[i] = pin.rnea(model, data, q, zeros, zeros)
        if support == "feet":
            base_rot[i] = data.oMi[1].rotation
            base_pos[i] = data.oMi[1].translation
            for k, fid in enumerate(feet):
                points[i, k] = pin.updateFramePlacement(model, data, fid).translation
                jac[i, k] = pin.getFrameJacobian(model, data, fid, lwa)
    if support == "feet":
        wrenches = share_ground_wrench(base_rot, base_pos, tau[:, :BASE_NV], points)
        tau -= np.einsum("nkrv,nkr->nv", jac, wrenches)
    return tau[:, BASE_NV:]


@dataclass(frozen=True)
class QuasiStaticCheck:
    """Where a motion is too fast for a quasi-static analysis (criterion in the module doc)."""

    velocity_rad_s: np.ndarray
    """(N, 28) joint angular velocity, rad/s."""
    acceleration_rad_s2: np.ndarray
    """(N, 28) joint angular acceleration, rad/s^2."""
    inertial_torque_Nm: np.ndarray
    """(N, 28) ``RNEA(q, v, a) - g(q)`` on the DOF rows, N*m."""
    too_fast: np.ndarray
    """(N, 28) bool: the criterion holds at this frame and DOF."""
    warnings: tuple[str, ...]
    """One message per DOF that violates the criterion somewhere."""

    @property
    def quasi_static(self) -> bool:
        """True when no frame violates the criterion."""
        return not bool(self.too_fast.any())


def quasi_static_check(
    human: HumanModel,
    traj: JointTrajectory,
    static_torque_Nm: np.ndarray | None = None,
    *,
    max_ratio: float = 0.1,
    floor_Nm: float = 5.0,
    max_speed_rad_s: float = math.pi,
) -> QuasiStaticCheck:
    """Finite-difference velocities, inertial torques and the quasi-static criterion.

    Args:
        human: The model.
        traj: The motion (at least 3 frames).
        static_torque_Nm: (N, 28) static torques (:func:`torque_series`); computed when omitted.
        max_ratio: Largest allowed ``|tau_inertial| / max(|tau_static|, floor_Nm)``.
        floor_Nm: Static torques below this count as this (a joint holding almost nothing).
        max_speed_rad_s: Largest allowed joint angular speed.

    Raises:
        MotionError: Fewer than 3 frames, or a non-positive threshold.
    """
    if traj.n_frames < 3:
        raise MotionError(f"the quasi-static check needs >= 3 frames, got {traj.n_frames}")
    for name, value in (
        ("max_ratio", max_ratio),
        ("floor_Nm", floor_Nm),
        ("max_speed_rad_s", max_speed_rad_s),
    ):
        if not math.isfinite(value) or value <= 0.0:
            raise MotionError(f"{name} must be a finite number > 0, got {value!r}")
    qs = traj.configurations(human)
    t = traj.t_s
    static = torque_series(human, qs) if static_torque_Nm is None else np.asarray(static_torque_Nm)
    if static.shape != (traj.n_frames, len(human.dof_names)):
        raise MotionError(
            f"static_torque_Nm must have shape {(traj.n_frames, len(human.dof_names))}, "
            f"got {static.shape}"
        )
    model, data = human.model, human.create_data()
    n = traj.n_frames
    v = np.empty((n, model.nv))
    for i in range(n):
        a, b = max(i - 1, 0), min(i + 1, n - 1)
        v[i] = pin.difference(model, qs[a], qs[b]) / (t[b] - t[a])
    v[:, BASE_NV:] = np.gradient(traj.angles_rad, t, axis=0)
    acc = np.gradient(v, t, axis=0)
    inertial = np.empty((n, len(human.dof_names)))
    for i in range(n):
        full = pin.rnea(model, data, qs[i], v[i], acc[i])
        inertial[i] = (full - pin.computeGeneralizedGravity(model, data, qs[i]))[BASE_NV:]
    reference = np.maximum(np.abs(static), floor_Nm)
    ratio = np.abs(inertial) / reference
    speed = np.abs(v[:, BASE_NV:])
    too_fast = (ratio > max_ratio) | (speed > max_speed_rad_s)
    warnings = []
    for j in np.flatnonzero(too_fast.any(axis=0)):
        frames = np.flatnonzero(too_fast[:, j])
        warnings.append(
            f"{human.dof_names[j]}: too fast for a quasi-static analysis in {frames.size} of {n} "
            f"frames (first at t = {t[frames[0]]:.3f} s): inertial torque up to "
            f"{100 * ratio[:, j].max():.0f} % of max(|static torque|, {floor_Nm:g} N*m), speed up "
            f"to {math.degrees(speed[:, j].max()):.0f} deg/s (criterion: inertial > "
            f"{100 * max_ratio:g} % or speed > {math.degrees(max_speed_rad_s):.0f} deg/s)"
        )
    return QuasiStaticCheck(v[:, BASE_NV:], acc[:, BASE_NV:], inertial, too_fast, tuple(warnings))


def relative_load_series(
    torque_Nm: np.ndarray, strength_Nm: float | np.ndarray
) -> tuple[np.ndarray, list[str]]:
    """``f = |tau| / strength`` per sample, capped at :data:`MAX_RELATIVE_LOAD` with a warning.

    Args:
        torque_Nm: (N,) or (N, k) torques.
        strength_Nm: Strength per column (scalar or (k,)), > 0.

    Raises:
        MotionError: Non-finite torques, or a strength that is not finite and > 0.
    """
    tau = np.asarray(torque_Nm, dtype=float)
    strength = np.asarray(strength_Nm, dtype=float)
    if not np.all(np.isfinite(tau)):
        raise MotionError("torque_Nm must be finite")
    if not np.all(np.isfinite(strength)) or np.any(strength <= 0.0):
        raise MotionError(f"strength_Nm must be finite and > 0 N*m, got {strength_Nm!r}")
    f = np.abs(tau) / strength
    warnings = []
    over = f >= MAX_RELATIVE_LOAD
    if over.any():
        warnings.append(
            f"the torque reaches or exceeds the strength in {int(over.sum())} samples (largest "
            f"{f.max():.3g} x strength); capped at {MAX_RELATIVE_LOAD} for the fatigue models"
        )
    return np.minimum(f, MAX_RELATIVE_LOAD), warnings


def motion_schedule(
    t_s: np.ndarray, relative_load: np.ndarray, n_cycles: int = 1, rest_s: float = 0.0
) -> Schedule:
    """The recording as a schedule: zero-order hold per sample, repeated with rests.

    ``n_cycles`` copies of :meth:`Schedule.from_samples` separated by ``rest_s`` of rest (no
    rest after the last copy), joined with :func:`fatigue.schedule.concatenate`.

    A ``rest_s`` of 0 joins the copies back to back.

    Raises:
        MotionError: ``n_cycles`` is not an integer >= 1, or ``rest_s`` is negative or not
            finite.
    """
    if isinstance(n_cycles, bool) or not isinstance(n_cycles, int) or n_cycles < 1:
        raise MotionError(f"n_cycles must be an integer >= 1, got {n_cycles!r}")
    if not math.isfinite(rest_s) or rest_s < 0.0:
        raise MotionError(f"rest_s must be a finite number >= 0 s, got {rest_s!r}")
    one = Schedule.from_samples(t_s, relative_load)
    parts = []
    for i in range(n_cycles):
        parts.append(one)
        if rest_s > 0.0 and i < n_cycles - 1:
            parts.append(Schedule(segments=(RestSegment(duration_s=rest_s),)))
    return concatenate(parts)


def _interval_arrays(
    t_s: np.ndarray, relative_load: np.ndarray, n_cycles: int, rest_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """(durations (M,), loads (M, k)) of the cycled zero-order-hold schedule."""
    dt = np.diff(t_s)
    f = relative_load[:-1]
    durations, loads = [], []
    for i in range(n_cycles):
        durations.append(dt)
        loads.append(f)
        if rest_s > 0.0 and i < n_cycles - 1:
            durations.append(np.array([rest_s]))
            loads.append(np.zeros((1, f.shape[1])))
    return np.concatenate(durations), np.concatenate(loads)


def ma_capacity_series(
    t_s: np.ndarray,
    relative_load: np.ndarray,
    k_per_min: float | np.ndarray,
    R_per_min: float | np.ndarray,
    n_cycles: int = 1,
    rest_s: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ma capacity at every interval boundary and endurance, exact per sample interval.

    The same numbers as ``MaFatigueModel(k, R).simulate(motion_schedule(...), times)`` and
    ``.endurance_s(...)``, for many joints at once (one column per joint).

    Args:
        t_s: (N,) sample times, strictly increasing.
        relative_load: (N,) or (N, k) relative loads in [0, 1); 0 is rest.
        k_per_min: Fatigue rate per column, 1/min.
        R_per_min: Recovery rate per column, 1/min.
        n_cycles: Repetitions of the recording.
        rest_s: Rest between repetitions, seconds.

    Returns:
        (times (M + 1,), capacity (M + 1, k), endurance_s (k,), ``inf`` when never reached);
        for a 1-D load, capacity has shape (M + 1,) and endurance_s shape (1,).
    """
    t = np.asarray(t_s, dtype=float)
    f = np.asarray(relative_load, dtype=float)
    squeeze = f.ndim == 1
    f2 = f[:, None] if squeeze else f
    if t.ndim != 1 or t.size < 2 or f2.shape[0] != t.size:
        raise MotionError(f"t_s (N >= 2) and relative_load (N, ...) disagree: {t.shape}, {f.shape}")
    if np.any(np.diff(t) <= 0) or np.any(f2 < 0) or np.any(f2 >= 1) or not np.all(np.isfinite(f2)):
        raise MotionError("t_s must increase strictly and relative_load lie in [0, 1)")
    dur, loads = _interval_arrays(t, f2, n_cycles, rest_s)
    k = np.broadcast_to(np.asarray(k_per_min, dtype=float), f2.shape[1:])
    R = np.broadcast_to(np.asarray(R_per_min, dtype=float), f2.shape[1:])
    dt_min = dur / SECONDS_PER_MINUTE
    work = loads > 0.0
    decay = np.where(work, np.exp(-k * loads * dt_min[:, None]), np.exp(-R * dt_min[:, None]))
    add = np.where(work, 0.0, 1.0 - decay)
    cap = np.empty((dur.size + 1, f2.shape[1]))
    c = np.ones(f2.shape[1])
    cap[0] = c
    for i in range(dur.size):  # C <- a C + b (work: a = exp(-k f dt), b = 0; rest: 1 - a)
        c = decay[i] * c + add[i]
        cap[i + 1] = c
    starts = np.concatenate(([0.0], np.cumsum(dur)))
    c0 = cap[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        tau_min = np.where(c0 > loads, np.log(c0 / loads) / (k * loads), 0.0)
    hit = work & (tau_min <= dt_min[:, None])
    first = np.where(hit.any(axis=0), np.argmax(hit, axis=0), -1)
    cols = np.arange(f2.shape[1])
    endurance = np.where(
        first >= 0, starts[first] + tau_min[first, cols] * SECONDS_PER_MINUTE, math.inf
    )
    if squeeze:
        return starts, cap[:, 0], endurance[:1]
    return starts, cap, endurance


@dataclass(frozen=True)
class MotionFatigue:
    """Fatigue of one joint over a recording repeated in cycles."""

    t_s: np.ndarray
    """Times of the curves: every sample-interval boundary of the schedule, seconds."""
    ma_capacity: np.ndarray
    """Ma model capacity ``C(t)`` (exact per sample interval)."""
    ma_endurance_s: float
    """Ma model endurance (``inf`` if the schedule is completed)."""
    tcc_capacity: np.ndarray | None
    """Three-compartment capacity ``1 - M_F`` at ``t_s`` (None without a 3CC model)."""
    tcc_endurance_s: float | None
    """Three-compartment endurance (``inf`` if completed; None without a 3CC model)."""
    schedule: Schedule
    """The schedule both models ran on."""


def motion_fatigue(
    t_s: np.ndarray,
    relative_load: np.ndarray,
    ma: MaFatigueModel,
    tcc: ThreeCompartmentModel | None = None,
    *,
    n_cycles: int = 1,
    rest_s: float = 0.0,
) -> MotionFatigue:
    """Ma and (optionally) three-compartment fatigue of one joint over a cycled recording.

    Args:
        t_s: (N,) sample times.
        relative_load: (N,) relative load of the joint (see :func:`relative_load_series`).
        ma: Ma model with scalar ``k`` and ``R`` (its ``strength_Nm`` is not used).
        tcc: Three-compartment model, or None to skip it.
        n_cycles: Repetitions of the recording.
        rest_s: Rest between repetitions, seconds.
    """
    f = np.asarray(relative_load, dtype=float)
    if f.ndim != 1:
        raise MotionError(f"relative_load must be 1-D for one joint, got shape {f.shape}")
    schedule = motion_schedule(t_s, f, n_cycles, rest_s)
    times, cap, endurance = ma_capacity_series(t_s, f, ma.k_per_min, ma.R_per_min, n_cycles, rest_s)
    tcc_cap = None
    tcc_end = None
    if tcc is not None:
        _, tcc_cap, tcc_end = tcc_capacity_series(t_s, f, tcc, n_cycles, rest_s)
    return MotionFatigue(times, cap, float(endurance[0]), tcc_cap, tcc_end, schedule)


def _expm_batch(a: np.ndarray) -> np.ndarray:
    """``expm`` of a stack (M, n, n): scaling and squaring with a degree-14 Taylor polynomial.

    The stack is scaled by ``2^-s`` so that its largest infinity norm is <= 1/4, where the
    Taylor remainder is below ``0.25^15 / 15! ~ 1e-21``; then squared ``s`` times.
    """
    norm = float(np.abs(a).sum(axis=-1).max()) if a.size else 0.0
    s = max(0, math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0
    x = a / 2.0**s
    eye = np.broadcast_to(np.eye(a.shape[-1]), a.shape)
    out = eye + x
    term = x
    for k in range(2, 15):
        term = term @ x / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def _tcc_systems(F: float, Re: np.ndarray, L: float, TL: np.ndarray, limited: bool) -> np.ndarray:
    """Augmented 4x4 matrices ``[[A, b], [0, 0]]`` of one 3CC regime, one per interval."""
    m = TL.size
    a = np.zeros((m, 4, 4))
    if limited:  # C = L M_R
        a[:, 0, 0] = -L
        a[:, 0, 2] = Re
        a[:, 1, 0] = L
        a[:, 1, 1] = -F
    else:  # C = L (TL - M_A)
        a[:, 0, 1] = L
        a[:, 0, 2] = Re
        a[:, 0, 3] = -L * TL
        a[:, 1, 1] = -(L + F)
        a[:, 1, 3] = L * TL
    a[:, 2, 1] = F
    a[:, 2, 2] = -Re
    return a


def tcc_capacity_series(
    t_s: np.ndarray,
    relative_load: np.ndarray,
    model: ThreeCompartmentModel,
    n_cycles: int = 1,
    rest_s: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, float]:
    r"""Three-compartment capacity ``1 - M_F`` at every interval boundary, and endurance.

    The equations of :class:`fatigue.ThreeCompartmentModel` (3CC-r: ``Re = R`` in work,
    ``R r`` in rest), integrated interval by interval with the exact propagator
    ``x_{i+1} = expm(A_i dt_i) x_i`` of the affine regime in force at the interval's start
    (:func:`_expm_batch` for all intervals at once). Unlike the package model, which locates
    each regime switch inside an interval with Brent's method, the switch here happens at the
    next sample boundary, so the curves agree with it to about ``L dt`` times the jump of
    the controller's slope (tested: within 2e-3 at 30 Hz). Endurance is the first time
    during work at which ``M_R + M_A < TL``, linearly interpolated inside its interval.

    Returns:
        (times (M + 1,), capacity (M + 1,), endurance_s or ``inf``).
    """
    t = np.asarray(t_s, dtype=float)
    f = np.asarray(relative_load, dtype=float)
    if f.ndim != 1 or t.shape != f.shape or t.size < 2:
        raise MotionError(
            f"t_s and relative_load must be 1-D of equal length >= 2: {t.shape}, {f.shape}"
        )
    dur, loads2 = _interval_arrays(t, f[:, None], n_cycles, rest_s)
    tl = loads2[:, 0]
    work = tl > 0.0
    re = np.where(work, model.R_per_s, model.R_per_s * model.r)
    props = []
    for limited in (False, True):
        a = _tcc_systems(model.F_per_s, re, model.L_per_s, tl, limited) * dur[:, None, None]
        short = dur <= 10.0 * float(np.median(dur))
        p = np.empty_like(a)
        p[short] = _expm_batch(a[short])
        for j in np.flatnonzero(~short):  # long rests between cycles
            p[j] = _expm_batch(a[j : j + 1])[0]
        props.append(p)
    free, lim = props
    x = np.array([1.0, 0.0, 0.0, 1.0])
    cap = np.empty(dur.size + 1)
    cap[0] = 1.0
    endurance = math.inf
    starts = np.concatenate(([0.0], np.cumsum(dur)))
    for i in range(dur.size):
        g0 = x[0] + x[1] - tl[i]
        x = (lim[i] if g0 < 0.0 else free[i]) @ x
        cap[i + 1] = 1.0 - x[2]
        if work[i] and math.isinf(endurance):
            g1 = x[0] + x[1] - tl[i]
            if g0 < 0.0:
                endurance = float(starts[i])
            elif g1 < 0.0:
                endurance = float(starts[i] + dur[i] * g0 / (g0 - g1))
    return starts, cap, endurance
