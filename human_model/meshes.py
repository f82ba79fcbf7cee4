"""Display meshes per segment: the worker's body surface (display only, not inertia).

Each mesh is expressed in its segment's body frame (the frame named after the segment, at
its origin landmark, world-aligned in the zero posture), so a viewer places it with that
frame's world placement and a posture change moves frames only. The surfaces are lofted from
ANSUR II cross-sections (:mod:`human_model.surface`); every mesh is closed (watertight, normals
outward) and the whole body stays within :data:`BODY_TRIANGLE_BUDGET` triangles.
"""

from __future__ import annotations

import numpy as np
import trimesh

from .model import HumanModel, SegmentBody
from .surface import body_surface

BODY_TRIANGLE_BUDGET = 40_000
"""Most triangles the whole body's display surface may have."""


def segment_meshes(human: HumanModel) -> dict[str, trimesh.Trimesh]:
    """Segment name to display mesh (body frame, metres), for every segment of the model."""
    return body_surface(human)


def segment_mesh(human: HumanModel, segment: SegmentBody) -> trimesh.Trimesh:
    """The display mesh of one segment, in its body frame, metres.

    It builds the whole body: call :func:`segment_meshes` once for several segments.
    """
    return body_surface(human)[segment.name]


def mesh_bounds_ok(mesh: trimesh.Trimesh) -> bool:
    """Whether a mesh has vertices and faces and only finite coordinates."""
    return bool(len(mesh.vertices) and len(mesh.faces) and np.all(np.isfinite(mesh.vertices)))
