r"""Reach envelope of a limb: the convex hull of where its effector gets with the trunk fixed.

The limb's chain is the joints from the effector's parent DOF up to (not including) the first
joint outside the limb (for ``right_hand``: shoulder flexion, abduction, rotation, elbow
flexion, pronation; the trunk joint above is the base). Its angles are sampled on a grid
within their limits, and the effector's position is carried down the chain in the base
joint's frame, joint by joint, vectorised over the samples:

.. math::
    R_j = R_{i} R_{p,j} R_z(\theta_j), \qquad t_j = R_{i} t_{p,j} + t_{i},
    \qquad p = R_{last} t_f + t_{last}

(the same recursion as :class:`human_model.kinematics.KinematicBatch`, from the identity at
the base). The envelope is the convex hull of those points, so it moves with the trunk: in
the world, ``p_world = R_base p + t_base`` for the current placement of the base joint.
Every sample lies within the chain's length of the first joint, and so does the hull.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
import trimesh

from .errors import HumanModelError
from .kinematics import KinematicTree
from .model import HumanModel
from .skeleton import effector_specs

DEFAULT_SAMPLES_PER_DOF = 15
"""Grid values per DOF of the chain (an arm: ``15^4 = 50,625`` hand positions; the pronation
angle does not move the hand, which lies on its axis, so one value of it is taken)."""


@dataclass(frozen=True, eq=False)
class ReachEnvelope:
    """A convex reach envelope in the frame of the joint its limb hangs from."""

    effector: str
    """The effector whose reach it is, e.g. ``"right_hand"``."""
    base_joint_id: int
    """Pinocchio joint the limb's first joint is attached to (its frame holds the hull)."""
    dofs: tuple[str, ...]
    """The limb's DOF, from the base outward."""
    vertices_m: np.ndarray = field(repr=False)
    """``(V, 3)`` hull vertices in the base joint's frame, metres."""
    faces: np.ndarray = field(repr=False)
    """``(F, 3)`` outward-wound hull triangles."""
    plane_normals: np.ndarray = field(repr=False)
    """``(F, 3)`` outward unit normal of each face."""
    plane_offsets_m: np.ndarray = field(repr=False)
    """``(F,)`` ``n . x`` of each face's plane, metres (inside: ``n . x <= offset``)."""
    first_joint_m: np.ndarray = field(repr=False)
    """Centre of the limb's first joint in the base frame, metres."""
    chain_length_m: float
    """Sum of the chain's joint-to-joint and joint-to-effector distances, metres."""

    def outside_distance_m(self, points_m: np.ndarray) -> np.ndarray:
        """How far each base-frame point lies outside the hull's face planes (<= 0: inside).

        ``max_f (n_f . x - offset_f)``: the signed distance for a point outside one face,
        and a lower bound of it elsewhere.
        """
        pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
        return np.max(pts @ self.plane_normals.T - self.plane_offsets_m, axis=1)

    def contains(self, points_m: np.ndarray, tolerance_m: float = 0.0) -> np.ndarray:
        """Whether each base-frame point is inside the hull (within ``tolerance_m``)."""
        return self.outside_distance_m(points_m) <= tolerance_m


def limb_chain(human: HumanModel, effector: str) -> tuple[tuple[str, ...], int]:
    """The limb's DOF from its root outward, and the joint its root hangs from.

    The chain climbs from the effector's parent DOF while the DOF's group starts with the
    same side prefix (``r_`` or ``l_``).

    Raises:
        HumanModelError: The effector's parent DOF is not on a side (e.g. the head).
    """
    spec = next((e for e in effector_specs() if e.name == effector), None)
    if spec is None:
        raise HumanModelError(
            f"unknown effector {effector!r}; effectors are {human.effector_names}"
        )
    groups = {d.name: d.group for d in human.dofs}
    side = groups[spec.parent_dof][:2]
    if side not in ("r_", "l_"):
        raise HumanModelError(f"{effector} does not end a left or right limb")
    tree = KinematicTree.of(human)
    names_by_joint = {human.joint_id(d): d for d in human.dof_names}
    chain: list[str] = []
    joint = human.joint_id(spec.parent_dof)
    while joint in names_by_joint and groups[names_by_joint[joint]].startswith(side):
        chain.append(names_by_joint[joint])
        joint = tree.parents[joint]
    return tuple(reversed(chain)), joint


def limb_points_m(
    human: HumanModel, effector: str, angles_rad: np.ndarray
) -> tuple[np.ndarray, int]:
    """The effector's positions in the base joint's frame for ``(N, n_dof)`` chain angles.

    Returns:
        The ``(N, 3)`` positions (metres) and the base joint's id.
    """
    dofs, base = limb_chain(human, effector)
    tree = KinematicTree.of(human)
    angles = np.asarray(angles_rad, dtype=float).reshape(-1, len(dofs))
    n = angles.shape[0]
    rot = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    pos = np.zeros((n, 3))
    for k, dof in enumerate(dofs):
        j = human.joint_id(dof)
        pos = rot @ tree.placement_translations_m[j] + pos
        c, s = np.cos(angles[:, k]), np.sin(angles[:, k])
        rz = np.zeros((n, 3, 3))
        rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2] = c, -s, s, c, 1.0
        rot = rot @ tree.placement_rotations[j] @ rz
    frame = human.model.frames[human.frame_id(effector)]
    return rot @ np.asarray(frame.placement.translation) + pos, base


def reach_envelope(
    human: HumanModel, effector: str = "right_hand", samples_per_dof: int = DEFAULT_SAMPLES_PER_DOF
) -> ReachEnvelope:
    """The convex reach envelope of ``effector`` with the trunk fixed (see the module doc)."""
    dofs, base = limb_chain(human, effector)
    limits = {d.name: (d.lower_rad, d.upper_rad) for d in human.dofs}
    frame = human.model.frames[human.frame_id(effector)]
    offset = np.asarray(frame.placement.translation)
    spins = float(np.linalg.norm(offset[:2])) < 1e-9  # the effector on the last joint's axis
    axes = [np.linspace(*limits[d], samples_per_dof) for d in dofs]
    if spins:  # turning the last joint does not move the effector: one value will do
        axes[-1] = axes[-1][:1]
    grid = np.array(list(itertools.product(*axes)))
    points, _ = limb_points_m(human, effector, grid)
    hull = trimesh.convex.convex_hull(points)
    normals = np.asarray(hull.face_normals, dtype=float)
    vertices = np.asarray(hull.vertices, dtype=float)
    faces = np.asarray(hull.faces, dtype=np.int64)
    offsets = np.einsum("ij,ij->i", normals, vertices[faces[:, 0]])
    tree = KinematicTree.of(human)
    first = tree.placement_translations_m[human.joint_id(dofs[0])]
    links = [tree.placement_translations_m[human.joint_id(d)] for d in dofs[1:]]
    length = float(
        sum(np.linalg.norm(t) for t in links) + np.linalg.norm(frame.placement.translation)
    )
    return ReachEnvelope(
        effector, base, dofs, vertices, faces, normals, offsets, np.array(first), length
    )


__all__ = [
    "DEFAULT_SAMPLES_PER_DOF",
    "ReachEnvelope",
    "limb_chain",
    "limb_points_m",
    "reach_envelope",
]
