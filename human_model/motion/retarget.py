r"""Retarget a BVH recording onto the model by matching joint centres with damped least squares.

Euler angles are never copied across (skeletons differ in rest pose, axes and joint layout).
Per frame:

1. BVH forward kinematics gives world joint positions; they are turned into our axes
   (``(x, y, z)_model = (z, x, y)_BVH``) and metres (file units detected from the rest-pose
   height: taller than 3 units means centimetres, unless ``units`` says otherwise).
2. Scaling to the subject: the pelvis (mid-hip) trajectory is scaled by the leg ratio
   ``s_root`` = (our hip-knee + knee-ankle lengths) / (the same in the BVH rest pose), so the
   feet stay on the floor for a subject with other leg proportions. ``scale`` = (sum of our
   hip-knee, knee-ankle, shoulder-elbow, elbow-wrist and pelvis-neck lengths) / (the same sum
   in the BVH rest pose) is reported and gives the uniformly scaled reference positions.
3. Targets walk :data:`~human_model.motion.landmarks.LANDMARK_LINKS` outward from the pelvis:
   for a limb link ``target_child = target_parent + L_model * unit(p_child - p_parent)``
   (the BVH segment *direction* times *our* segment length); for a trunk link (pelvis-neck,
   neck-shoulder, neck-head) ``target_child = target_parent + (L_model / L_bvh) (p_child -
   p_parent)`` with both lengths taken in the rest poses (the pelvis-neck distance changes as
   the spine bends, so its ratio, not our length, is transferred); the shoulders, rigid on
   the upper trunk with the neck, are placed at ``target_neck + R_f (o_shoulder - o_neck)``
   with our rest offsets ``o`` and ``R_f`` the rotation that best maps the BVH rest
   neck-shoulder triangle onto frame ``f``'s (Kabsch: SVD of the 3x3 cross-covariance of the
   two shoulder vectors and their cross product), so body proportions never conflict.
4. IK: Gauss-Newton with Levenberg-Marquardt damping on all landmark position errors
   ``e = p(q) - p^*`` (3 rows each, Jacobian ``J = J_v - [r]_\times J_\omega`` of the point
   at offset ``r`` from its joint):
   ``(J^T J + \lambda I) v = -J^T e``, ``\lambda = \lambda_0 + c |e|^2``, ``q <- clamp(q (+) v)``
   (a step that does not lower the cost is halved, up to ``max_halvings`` times) until the
   largest landmark error is below the tolerance or the cost stops falling. Each
   frame starts from the previous frame's solution; the first from the neutral posture placed
   at the pelvis target and turned to the hips' heading. Joint limits are kept by projection.

Directions the landmarks cannot see (forearm pronation, the split of trunk bending between
the lumbar and thoracic joints) stay where the previous frame left them: the damped step has
no component along them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin

from ..model import BASE_NQ, HumanModel
from .bvh import BvhMotion, bvh_to_model_axes
from .errors import MotionError
from .landmarks import (
    LANDMARK_LINKS,
    REQUIRED_LANDMARKS,
    landmark_positions,
    map_bvh_names,
    model_landmarks,
    zero_posture,
)
from .trajectory import JointTrajectory

BvhUnits = Literal["auto", "cm", "m", "mm", "inch"]
UNIT_TO_M = {"cm": 0.01, "m": 1.0, "mm": 0.001, "inch": 0.0254}
_LEG_LINKS = (
    ("r_hip", "r_knee"),
    ("l_hip", "l_knee"),
    ("r_knee", "r_ankle"),
    ("l_knee", "l_ankle"),
)
_SCALE_LINKS = (
    ("r_hip", "r_knee"),
    ("l_hip", "l_knee"),
    ("r_knee", "r_ankle"),
    ("l_knee", "l_ankle"),
    ("r_shoulder", "r_elbow"),
    ("l_shoulder", "l_elbow"),
    ("r_elbow", "r_wrist"),
    ("l_elbow", "l_wrist"),
    ("pelvis", "neck"),
)


@dataclass(frozen=True)
class RetargetOptions:
    """Settings of the per-frame IK."""

    max_iterations: int = 30
    """Iteration cap per frame (the first frame gets ``first_frame_iterations``)."""
    first_frame_iterations: int = 300
    """Iteration cap of the first frame, which starts from the neutral posture."""
    tolerance_m: float = 1e-5
    """Stop when every landmark is this close to its target, metres."""
    damping_m2: float = 1e-6
    """``lambda_0`` of the damping, m^2."""
    damping_error_gain: float = 0.1
    """``c`` in ``lambda = lambda_0 + c |e|^2``."""
    max_step: float = 0.3
    """Largest change of any coordinate per iteration (rad or m)."""
    max_halvings: int = 4
    """A step that does not lower the cost is halved up to this many times, then the frame
    stops (the closest posture found is kept)."""


@dataclass(frozen=True)
class LandmarkError:
    """Retargeting error of one landmark over all frames, metres."""

    mean_m: float
    """Mean distance from the target."""
    max_m: float
    """Largest distance from the target."""


@dataclass(frozen=True)
class RetargetResult:
    """Outcome of :func:`retarget_bvh`."""

    trajectory: JointTrajectory
    """Joint angles and pelvis placement per frame (inside the joint limits)."""
    style: str
    """``"cmu"`` or ``"mixamo"``: the name table used."""
    landmarks: tuple[str, ...]
    """Landmarks matched, in the column order of the error arrays."""
    scale: float
    """Uniform scale from BVH metres to the subject (limb and trunk length sums)."""
    root_scale: float
    """Scale of the pelvis trajectory (leg-length ratio)."""
    unit_to_m: float
    """File units to metres (detected or given)."""
    target_error_m: np.ndarray
    """(N, L) distance of each landmark from its target (direction x our length), metres."""
    scaled_error_m: np.ndarray
    """(N, L) distance of each landmark from the uniformly scaled BVH joint, metres."""

    def error_report(
        self, which: Literal["target", "scaled"] = "target"
    ) -> dict[str, LandmarkError]:
        """Landmark to (mean, max over frames) of its error, metres."""
        err = self.target_error_m if which == "target" else self.scaled_error_m
        return {
            name: LandmarkError(float(err[:, i].mean()), float(err[:, i].max()))
            for i, name in enumerate(self.landmarks)
        }


def _unit_to_m(motion: BvhMotion, units: BvhUnits) -> float:
    if units != "auto":
        if units not in UNIT_TO_M:
            raise MotionError(f"units must be one of auto, {', '.join(UNIT_TO_M)}; got {units!r}")
        return UNIT_TO_M[units]
    rest = motion.rest_positions()
    height = float(rest[:, 1].max() - rest[:, 1].min())
    return 0.01 if height > 3.0 else 1.0


def _bvh_landmarks(
    motion: BvhMotion, mapping: Mapping[str, int], unit: float
) -> dict[str, np.ndarray]:
    """Landmark to (F, 3) positions in our axes and metres (before the subject scale)."""
    pos, _ = motion.global_transforms()
    pos = bvh_to_model_axes(pos) * unit
    out = {name: pos[:, j] for name, j in mapping.items()}
    out["pelvis"] = 0.5 * (out["r_hip"] + out["l_hip"])
    return out


def _rest_landmarks(
    motion: BvhMotion, mapping: Mapping[str, int], unit: float
) -> dict[str, np.ndarray]:
    rest = bvh_to_model_axes(motion.rest_positions()) * unit
    out = {name: rest[j] for name, j in mapping.items()}
    out["pelvis"] = 0.5 * (out["r_hip"] + out["l_hip"])
    return out


def retarget_bvh(
    human: HumanModel,
    motion: BvhMotion,
    *,
    units: BvhUnits = "auto",
    options: RetargetOptions | None = None,
) -> RetargetResult:
    """Joint angles of ``human`` that follow a BVH recording (see the module docstring).

    Raises:
        SkeletonMappingError: The skeleton lacks required joints (listed in the message).
        MotionError: Unknown ``units``, or a degenerate skeleton (zero-length links).
    """
    opts = options or RetargetOptions()
    style, mapping = map_bvh_names(motion.names)
    unit = _unit_to_m(motion, units)
    names = tuple(
        n for n in (*REQUIRED_LANDMARKS, "r_toe", "l_toe") if n in mapping or n == "pelvis"
    )
    marks = model_landmarks(human)
    zero = landmark_positions(human, zero_posture(human), tuple(marks))
    ours = dict(zip(marks, zero, strict=True))
    rest = _rest_landmarks(motion, mapping, unit)
    bvh_len = sum(float(np.linalg.norm(rest[b] - rest[a])) for a, b in _SCALE_LINKS)
    our_len = sum(float(np.linalg.norm(ours[b] - ours[a])) for a, b in _SCALE_LINKS)
    if bvh_len < 1e-9:
        raise MotionError(f"{motion.source}: the BVH skeleton's limb links have zero length")
    scale = our_len / bvh_len

    def rest_len(a: str, b: str, table: Mapping[str, np.ndarray]) -> float:
        return float(np.linalg.norm(table[b] - table[a]))

    root_scale = sum(rest_len(a, b, ours) for a, b in _LEG_LINKS) / max(
        sum(rest_len(a, b, rest) for a, b in _LEG_LINKS), 1e-12
    )
    raw = _bvh_landmarks(motion, mapping, unit)
    scaled = {n: scale * raw[n] for n in names}
    targets = {"pelvis": root_scale * raw["pelvis"]}
    for parent, child, mode in LANDMARK_LINKS:
        if child not in names:
            continue
        delta = raw[child] - raw[parent]
        length = rest_len(parent, child, ours)
        if mode == "rigid":
            rot = _trunk_rotations(rest, raw)
            offset = ours[child] - ours[parent]
            targets[child] = targets[parent] + np.einsum("fij,j->fi", rot, offset)
        elif mode == "scaled":
            bvh_rest = rest_len(parent, child, rest)
            if bvh_rest < 1e-12:
                raise MotionError(
                    f"{motion.source}: BVH link {parent}-{child} has zero length in the rest pose"
                )
            targets[child] = targets[parent] + (length / bvh_rest) * delta
        else:
            norm = np.linalg.norm(delta, axis=1, keepdims=True)
            if np.any(norm < 1e-12):
                raise MotionError(
                    f"{motion.source}: BVH link {parent}-{child} has zero length in frame "
                    f"{int(np.argmax(norm[:, 0] < 1e-12))}"
                )
            targets[child] = targets[parent] + length * delta / norm
    target_arr = np.stack([targets[n] for n in names], axis=1)  # (F, L, 3)
    scaled_arr = np.stack([scaled[n] for n in names], axis=1)
    solver = _LandmarkIK(human, [marks[n] for n in names], opts)
    q = _initial_posture(human, target_arr[0], names)
    n = motion.n_frames
    qs = np.empty((n, human.model.nq))
    achieved = np.empty((n, len(names), 3))
    for f in range(n):
        iterations = opts.first_frame_iterations if f == 0 else opts.max_iterations
        q, achieved[f] = solver.solve(q, target_arr[f], iterations)
        qs[f] = q
    t = np.arange(n) * motion.frame_time_s
    return RetargetResult(
        trajectory=JointTrajectory.from_configurations(t, qs),
        style=style,
        landmarks=names,
        scale=scale,
        root_scale=root_scale,
        unit_to_m=unit,
        target_error_m=np.linalg.norm(achieved - target_arr, axis=2),
        scaled_error_m=np.linalg.norm(achieved - scaled_arr, axis=2),
    )


def _trunk_rotations(
    rest: Mapping[str, np.ndarray], frames: Mapping[str, np.ndarray]
) -> np.ndarray:
    """(F, 3, 3) rotations mapping the rest neck-shoulder triangle onto each frame's (Kabsch)."""

    def basis(r: np.ndarray, ll: np.ndarray) -> np.ndarray:
        return np.stack([r, ll, np.cross(r, ll)], axis=-1)  # columns

    a = basis(rest["r_shoulder"] - rest["neck"], rest["l_shoulder"] - rest["neck"])
    b = basis(frames["r_shoulder"] - frames["neck"], frames["l_shoulder"] - frames["neck"])
    u, _, vt = np.linalg.svd(b @ a.T)
    d = np.sign(np.linalg.det(u @ vt))
    fix = np.ones((d.size, 3))
    fix[:, 2] = d
    return (u * fix[:, None, :]) @ vt


def _initial_posture(human: HumanModel, targets: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    """Neutral posture at the pelvis target, turned about z to the hips' heading."""
    q = human.q_neutral()
    q[:3] = targets[names.index("pelvis")]
    hips = targets[names.index("l_hip")] - targets[names.index("r_hip")]
    yaw = math.atan2(-hips[0], hips[1])  # the pelvis y axis points from the right to the left hip
    q[3:BASE_NQ] = [0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)]
    return q


class _LandmarkIK:
    """Damped Gauss-Newton on landmark positions for one model (owns its ``pinocchio.Data``)."""

    def __init__(self, human: HumanModel, marks: list, opts: RetargetOptions) -> None:
        self.human = human
        self.model = human.model
        self.data = human.create_data()
        self.marks = marks
        self.opts = opts
        self.jac = np.empty((3 * len(marks), self.model.nv))

    def _evaluate(self, q: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pin.computeJointJacobians(self.model, self.data, q)
        points = np.empty((len(self.marks), 3))
        for i, m in enumerate(self.marks):
            placement = self.data.oMi[m.joint_id]
            points[i] = placement.act(m.local_m)
            j = pin.getJointJacobian(
                self.model, self.data, m.joint_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            )
            r = points[i] - placement.translation
            self.jac[3 * i : 3 * i + 3] = j[:3] - pin.skew(r) @ j[3:]
        return points, (points - targets).reshape(-1)

    def solve(
        self, q: np.ndarray, targets: np.ndarray, iterations: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """(configuration, landmark positions) after at most ``iterations`` steps."""
        opts = self.opts
        points, err = self._evaluate(q, targets)
        cost = float(err @ err)
        tol_sq = opts.tolerance_m**2
        for _ in range(iterations):
            if float(np.max((err * err).reshape(-1, 3).sum(axis=1))) <= tol_sq:
                break
            jac = self.jac
            lam = opts.damping_m2 + opts.damping_error_gain * cost
            h = jac.T @ jac
            h.flat[:: h.shape[0] + 1] += lam
            v = np.linalg.solve(h, -jac.T @ err)
            peak = float(np.max(np.abs(v)))
            if peak > opts.max_step:
                v *= opts.max_step / peak
            for _ in range(opts.max_halvings + 1):
                q_new = self.human.clamp_to_limits(pin.integrate(self.model, q, v))
                points_new, err_new = self._evaluate(q_new, targets)
                cost_new = float(err_new @ err_new)
                if cost_new < cost * (1.0 - 1e-9):
                    break
                v = 0.5 * v
            else:
                self._evaluate(q, targets)  # no step helps: keep the accepted posture
                break
            q, points, err, cost = q_new, points_new, err_new, cost_new
        return q, points
