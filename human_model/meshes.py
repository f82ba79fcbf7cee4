"""Display meshes per segment, sized from the anthropometry (display only, not inertia).

Each mesh is expressed in its segment's body frame (the frame named after the segment, at
its origin landmark, world-aligned in the zero posture), so a viewer places it with that
frame's world placement. Girths are display choices: fractions of stature scaled by
``sqrt(BMI / 22.5)``.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from .model import HumanModel, SegmentBody

# (half-width y, half-depth x) as fractions of stature, for the display only.
_GIRTH = {
    "head": (0.050, 0.055),
    "upper_trunk": (0.095, 0.060),
    "mid_trunk": (0.085, 0.058),
    "lower_trunk": (0.090, 0.062),
    "upper_arm": (0.024, 0.024),
    "forearm": (0.020, 0.020),
    "hand": (0.022, 0.010),
    "thigh": (0.040, 0.040),
    "shank": (0.028, 0.028),
    "foot": (0.028, 0.022),
}


def _capsule_between(length: float, radius: float) -> trimesh.Trimesh:
    """A capsule from z = 0 down to z = -length (rounded ends inside the segment)."""
    body = max(length - 2.0 * radius, 1e-4)
    mesh = trimesh.creation.capsule(height=body, radius=radius, count=[12, 12])
    mesh.apply_translation([0.0, 0.0, -0.5 * length])
    return mesh


def segment_mesh(human: HumanModel, segment: SegmentBody) -> trimesh.Trimesh:
    """The display mesh of one segment, in its body frame, metres."""
    h = human.dimensions.stature_m
    girth = math.sqrt(max(human.anthropometry.bmi, 12.0) / 22.5)
    half_y, half_x = (v * h * girth for v in _GIRTH[segment.kind])
    length = segment.length_m
    if segment.kind == "head":
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        mesh.apply_scale([half_x, half_y, 0.5 * length])
        mesh.apply_translation([0.0, 0.0, -0.5 * length])
    elif segment.kind in ("upper_trunk", "mid_trunk", "lower_trunk"):
        mesh = _capsule_between(length + 0.6 * half_x, half_x)
        mesh.apply_translation([0.0, 0.0, 0.3 * half_x])
        mesh.apply_scale([1.0, half_y / half_x, 1.0])
    elif segment.kind == "hand":
        mesh = trimesh.creation.box(extents=[2 * half_x, 2 * half_y, length * 1.6])
        mesh.apply_translation([0.0, 0.0, -0.8 * length])
    elif segment.kind == "foot":
        ankle_height = human.dimensions.lengths_m["ankle_height"]
        mesh = trimesh.creation.box(extents=[length, 2 * half_y, 0.8 * ankle_height])
        mesh.apply_translation([0.5 * length, 0.0, 0.4 * ankle_height])
    else:
        radius = half_y
        mesh = _capsule_between(length, radius)
    return mesh


def segment_meshes(human: HumanModel) -> dict[str, trimesh.Trimesh]:
    """Segment name to display mesh (body frame), for every segment of the model."""
    return {s.name: segment_mesh(human, s) for s in human.segments}


def mesh_bounds_ok(mesh: trimesh.Trimesh) -> bool:
    """Whether a mesh has vertices and faces and only finite coordinates."""
    return bool(len(mesh.vertices) and len(mesh.faces) and np.all(np.isfinite(mesh.vertices)))
