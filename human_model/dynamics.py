r"""Static inverse dynamics: joint torques under gravity, held tools and hand forces.

Torque convention: ``tau[dof]`` is the moment the muscles must produce about the DOF's axis,
positive in the DOF's positive direction (see the README table), in N*m.

With loads ``(f_e, m_e)`` exerted by effectors on the environment and a tool of mass ``m_t``:

.. math::
    \tau = g(q) + \sum_e J_e^T [f_e; m_e] + \sum_t J_t^T [0, 0, m_t g; 0] - \sum_{feet} J_k^T w_k

computed by Pinocchio's RNEA at zero velocity and acceleration with the loads as external
forces. ``support="pelvis"`` holds the pelvis fixed (no ground reaction; the six base rows are
then the wrench the pelvis mount would supply). ``support="feet"`` (default) lets the ground
carry the body: the six base rows give the total ground wrench ``(F, M)`` (world axes, about
the origin on the floor), and it is shared between the two sole points ``p_R, p_L`` as a
standing person shares it:

1. vertical load by the lever rule: the centre of pressure ``c = (-M_y, M_x) / F_z`` is
   projected on the segment ``p_L p_R``; ``s = (c - p_L).(p_R - p_L) / |p_R - p_L|^2`` clipped to
   [0, 1] gives ``f_z,R = s F_z`` and ``f_z,L = (1 - s) F_z``;
2. what the vertical forces cannot balance (the centre of pressure off that segment) is
   carried by foot moments about x and y, split in proportion to each foot's vertical load;
3. horizontal forces in proportion to the vertical loads (as friction would share them);
4. the remaining moment about the vertical (yaw) as free moments, in proportion to the
   vertical loads.

The sum of the foot wrenches is exactly ``(F, M)``, so the six base rows vanish and the leg
torques are those of a standing person, not a hanging one.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin

from .errors import InvalidLoadError
from .loads import HandLoad
from .model import BASE_NV, FOOT_EFFECTORS, HumanModel
from .support import convex_hull_2d, inside_convex

__all__ = [
    "FootReaction",
    "HandLoad",
    "JointTorques",
    "StaticAnalysis",
    "add_world_force",
    "share_ground_wrench",
    "static_analysis",
    "static_joint_torques",
]

MOMENT_LENGTH_M = 0.01
"""``ell`` of the foot-wrench split: a moment of ``ell`` x force costs as much as the force."""
LUMBAR_DOF = "waist_flexion"
"""The low-back moment is the moment transmitted at this joint (the lumbar joint centre)."""
Support = Literal["feet", "pelvis"]


class JointTorques(Mapping[str, float]):
    """DOF name to static torque, N*m, in model order; also a vector."""

    def __init__(self, names: Sequence[str], vector_Nm: np.ndarray) -> None:
        self.names = tuple(names)
        self.vector_Nm = np.asarray(vector_Nm, dtype=float).copy()
        self.vector_Nm.setflags(write=False)
        self._index = {n: i for i, n in enumerate(self.names)}

    def __getitem__(self, name: str) -> float:
        return float(self.vector_Nm[self._index[name]])

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def __repr__(self) -> str:
        return f"JointTorques({dict(self)})"


@dataclass(frozen=True)
class FootReaction:
    """Ground wrench on one foot, world axes."""

    name: str
    """Effector name of the foot."""
    point_m: np.ndarray
    """Sole point the wrench is given at, metres."""
    force_N: np.ndarray
    """Force of the ground on the foot, newtons."""
    moment_Nm: np.ndarray
    """Moment of the ground on the foot about ``point_m``, newton-metres."""


@dataclass(frozen=True)
class StaticAnalysis:
    """Everything the static model says about one posture and its loads."""

    torques: JointTorques
    """Static torque per DOF, N*m."""
    support: str
    """``"feet"`` or ``"pelvis"``."""
    com_m: np.ndarray
    """Whole-body centre of mass (tools excluded), world, metres."""
    support_polygon_m: np.ndarray
    """Convex hull of the soles on the floor, counter-clockwise (x, y), metres."""
    com_inside_support: bool
    """Whether the centre of mass projects inside the support polygon (static balance)."""
    cop_m: np.ndarray | None
    """Centre of pressure of the ground reaction on the floor (x, y); None with a fixed pelvis."""
    cop_inside_support: bool | None
    """Whether the centre of pressure (which includes hand forces) lies inside the polygon."""
    foot_reactions: tuple[FootReaction, ...]
    """Ground wrench per foot (empty with a fixed pelvis)."""
    feet_push_only: bool
    """Whether every foot's vertical reaction is >= 0 (no foot would have to pull the floor)."""
    base_wrench: np.ndarray
    """Generalized force left on the six pelvis coordinates (zero when the feet carry the body)."""
    low_back_point_m: np.ndarray
    """Lumbar joint centre, world, metres."""
    low_back_moment_Nm: np.ndarray
    """Moment the lower body must supply at the lumbar joint to hold the upper body, world axes
    (a forward-bent trunk needs an extensor moment: negative about +y)."""
    low_back_force_N: np.ndarray
    """Force the lower body must supply at the lumbar joint to hold the upper body, world axes."""
    trunk_axis: np.ndarray
    """Unit vector along the lumbar trunk segment (upward in the neutral posture), world axes."""

    @property
    def inside_support(self) -> bool:
        """Balance verdict: the centre of mass projects inside the support polygon."""
        return self.com_inside_support


def add_world_force(
    data: pin.Data,
    fext: list | pin.StdVec_Force,
    joint: int,
    point: np.ndarray,
    f: np.ndarray,
    m: np.ndarray,
) -> None:
    """Add force ``f`` at world ``point`` plus a couple ``m`` to joint ``joint``'s body.

    The world wrench about the origin is ``(f, m + point x f)``; it is moved into the joint
    frame with ``oMi[joint].actInv``.
    """
    world = pin.Force(f, m + np.cross(point, f))
    fext[joint] = fext[joint] + data.oMi[joint].actInv(world)


def share_ground_wrench(
    base_rot: np.ndarray, base_pos: np.ndarray, base_rows: np.ndarray, points: np.ndarray
) -> np.ndarray:
    """Foot wrenches ``(N, 2, 6)`` [force; moment about the sole point], world axes.

    Vectorised over N frames. Per frame, the ground wrench ``(F, M)`` (world axes, about the
    origin) comes from the six base rows ``base_rows`` (the free flyer's local frame, pose
    ``base_rot``, ``base_pos``); the centre of pressure ``c = (-M_y, M_x) / F_z`` gives the share
    ``s = clip((c - p_L).(p_R - p_L) / |p_R - p_L|^2, 0, 1)`` (0.5 when ``F_z <= 0``); forces
    ``(s, 1 - s) F``; moments ``(s, 1 - s) (M - sum p x f)``. ``points[:, 0]`` is the right sole
    point, ``points[:, 1]`` the left.
    """
    force = np.einsum("nij,nj->ni", base_rot, base_rows[:, :3])
    moment = np.einsum("nij,nj->ni", base_rot, base_rows[:, 3:]) + np.cross(base_pos, force)
    p_r, p_l = points[:, 0], points[:, 1]
    fz = force[:, 2]
    standing = fz > 1e-9
    safe_fz = np.where(standing, fz, 1.0)
    cop = np.stack([-moment[:, 1] / safe_fz, moment[:, 0] / safe_fz], axis=1)
    line = p_r[:, :2] - p_l[:, :2]
    denom = np.maximum(np.einsum("ni,ni->n", line, line), 1e-12)
    s = np.clip(np.einsum("ni,ni->n", cop - p_l[:, :2], line) / denom, 0.0, 1.0)
    s = np.where(standing, s, 0.5)
    shares = np.stack([s, 1.0 - s], axis=1)
    forces = shares[:, :, None] * force[:, None, :]
    rest = moment - np.cross(p_r, forces[:, 0]) - np.cross(p_l, forces[:, 1])
    moments = shares[:, :, None] * rest[:, None, :]
    return np.concatenate([forces, moments], axis=2)


def _foot_reactions(human: HumanModel, data: pin.Data, base_rows: np.ndarray) -> list[FootReaction]:
    """Share the ground wrench between the feet (lever rule, friction and free moments ~ load)."""
    points = np.array([[data.oMf[human.frame_id(f)].translation for f in FOOT_EFFECTORS]])
    wrench = share_ground_wrench(
        data.oMi[1].rotation[None], data.oMi[1].translation[None], base_rows[None], points
    )[0]
    return [
        FootReaction(name, points[0, k].copy(), wrench[k, :3].copy(), wrench[k, 3:].copy())
        for k, name in enumerate(FOOT_EFFECTORS)
    ]


def static_analysis(
    human: HumanModel,
    q: np.ndarray,
    loads: Sequence[HandLoad] = (),
    support: Support = "feet",
    data: pin.Data | None = None,
) -> StaticAnalysis:
    """Static torques, ground reactions, balance and low-back moment for a posture.

    Args:
        human: The model.
        q: Configuration, size ``nq``.
        loads: Loads at effectors (tool weight, forces, moments).
        support: ``"feet"`` (ground reaction on both feet) or ``"pelvis"`` (fixed pelvis).
        data: The calling thread's ``pinocchio.Data`` (its own by default).

    Raises:
        InvalidLoadError: A load names an unknown effector, or ``support`` is unknown.
        InvalidPostureError: ``q`` is malformed.
    """
    if support not in ("feet", "pelvis"):
        raise InvalidLoadError(f"support must be 'feet' or 'pelvis', got {support!r}")
    model = human.model
    data = data if data is not None else human.thread_data()
    q = human.check_q(q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    gravity = float(-model.gravity.linear[2])
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for load in loads:
        if load.effector not in human.effector_names:
            raise InvalidLoadError(
                f"load on unknown effector {load.effector!r}; valid: {', '.join(human.effector_names)}"
            )
        fid = human.frame_id(load.effector)
        joint = model.frames[fid].parentJoint
        grip = data.oMf[fid]
        add_world_force(data, fext, joint, grip.translation, -load.force, -load.moment)
        if load.mass_kg > 0.0:
            tool_com = grip.act(load.com_offset)
            weight = np.array([0.0, 0.0, -load.mass_kg * gravity])
            add_world_force(data, fext, joint, tool_com, weight, np.zeros(3))
    tau = np.array(pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv), fext))
    lumbar = human.joint_id(LUMBAR_DOF)
    low_back_moment = data.oMi[lumbar].rotation @ np.array(data.f[lumbar].angular)
    low_back_force = data.oMi[lumbar].rotation @ np.array(data.f[lumbar].linear)
    low_back_point = data.oMi[lumbar].translation.copy()
    trunk_axis = data.oMf[human.frame_id("mid_trunk")].rotation[:, 2].copy()

    corners = np.vstack(
        [
            np.array(
                [data.oMi[human.joint_id(ankle)].act(c) for c in human.foot_corners_local[foot]]
            )
            for foot, ankle in zip(
                FOOT_EFFECTORS, ("r_ankle_dorsiflexion", "l_ankle_dorsiflexion"), strict=True
            )
        ]
    )
    polygon = convex_hull_2d(corners)
    com = np.array(pin.centerOfMass(model, data, q, False))
    reactions: list[FootReaction] = []
    cop = None
    cop_inside = None
    if support == "feet":
        reactions = _foot_reactions(human, data, tau[:BASE_NV])
        for reaction in reactions:
            jac = pin.getFrameJacobian(
                model, data, human.frame_id(reaction.name), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            )
            tau -= jac.T @ np.concatenate([reaction.force_N, reaction.moment_Nm])
        force = sum((r.force_N for r in reactions), np.zeros(3))
        moment = sum((np.cross(r.point_m, r.force_N) + r.moment_Nm for r in reactions), np.zeros(3))
        if force[2] > 1e-9:
            cop = np.array([-moment[1] / force[2], moment[0] / force[2]])
            cop_inside = inside_convex(polygon, cop)
    return StaticAnalysis(
        torques=JointTorques(human.dof_names, tau[BASE_NV:]),
        support=support,
        com_m=com,
        support_polygon_m=polygon,
        com_inside_support=inside_convex(polygon, com),
        cop_m=cop,
        cop_inside_support=cop_inside,
        foot_reactions=tuple(reactions),
        feet_push_only=all(r.force_N[2] >= 0.0 for r in reactions),
        base_wrench=tau[:BASE_NV].copy(),
        low_back_point_m=low_back_point,
        low_back_moment_Nm=low_back_moment,
        low_back_force_N=low_back_force,
        trunk_axis=trunk_axis,
    )


def static_joint_torques(
    human: HumanModel,
    q: np.ndarray,
    loads: Sequence[HandLoad] = (),
    support: Support = "feet",
    data: pin.Data | None = None,
) -> JointTorques:
    """Static torque per DOF (N*m) for a posture and its loads; see :func:`static_analysis`."""
    return static_analysis(human, q, loads, support, data).torques
