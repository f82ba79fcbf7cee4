"""Mesh parts in a segment's body frame: lofts mapped from ``(u, v, s)`` and joined."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh

from .loft import loft, signed_volume_m3
from .sections import Section

Part = tuple[np.ndarray, np.ndarray]
"""``(vertices (V, 3), faces (F, 3))`` of one closed part, in a segment frame, metres."""


def oriented(vertices: np.ndarray, faces: np.ndarray) -> Part:
    """The part with its faces wound so that the signed volume is positive (normals outward)."""
    if signed_volume_m3(vertices, faces) < 0.0:
        faces = faces[:, ::-1].copy()
    return vertices, faces


def vertical_part(
    rings: Sequence[Section], n_around: int, cap_start_m: float, cap_end_m: float
) -> Part:
    """A loft along the frame's ``-z`` (``s`` = distance down): ``x = u``, ``y = v``, ``z = -s``."""
    usv, faces = loft(rings, n_around, cap_start_m, cap_end_m)
    return oriented(np.column_stack([usv[:, 0], usv[:, 1], -usv[:, 2]]), faces)


def forward_part(
    rings: Sequence[Section], n_around: int, cap_start_m: float, cap_end_m: float
) -> Part:
    """A loft along the frame's ``+x``: ``x = s``, ``y = v``, ``z = u`` (``u`` is height)."""
    usv, faces = loft(rings, n_around, cap_start_m, cap_end_m)
    return oriented(np.column_stack([usv[:, 2], usv[:, 1], usv[:, 0]]), faces)


def joined(parts: Sequence[Part]) -> trimesh.Trimesh:
    """One mesh of several closed parts (each watertight; they may overlap)."""
    verts, faces, offset = [], [], 0
    for v, f in parts:
        verts.append(v)
        faces.append(f + offset)
        offset += len(v)
    return trimesh.Trimesh(np.vstack(verts), np.vstack(faces), process=False)


def tube_between(
    start_m: np.ndarray,
    end_m: np.ndarray,
    radius_start_m: float,
    radius_end_m: float,
    n_around: int,
) -> Part:
    """A round tube from ``start_m`` to ``end_m`` (frame coordinates), with hemispherical ends."""
    start, end = np.asarray(start_m, dtype=float), np.asarray(end_m, dtype=float)
    length = float(np.linalg.norm(end - start))
    axis = (end - start) / length
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e_u = np.cross(axis, helper)
    e_u /= np.linalg.norm(e_u)
    e_v = np.cross(axis, e_u)
    rings = [
        Section(0.0, radius_start_m, radius_start_m),
        Section(length, radius_end_m, radius_end_m),
    ]
    usv, faces = loft(rings, n_around, radius_start_m, radius_end_m)
    xyz = start + usv[:, :1] * e_u + usv[:, 1:2] * e_v + usv[:, 2:3] * axis
    return oriented(xyz, faces)
