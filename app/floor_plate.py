"""The built-in work platform and its foot markings, at floor level (display only).

Both are in the floor's frame (metres, +z up, the worker facing +x, feet about the origin):

- ``platform``: a plate :data:`PLATFORM_EXTENTS_M` whose top is just below the floor (z = 0),
  so it changes no posture: the feet stand where they stood;
- ``foot_markings``: two foot outlines (strips :data:`MARK_WIDTH_M` wide) at
  :data:`FOOT_MARK_CENTRES_M`, and a line along the platform's front edge, just above z = 0.
"""

from __future__ import annotations

import trimesh

PLATFORM_EXTENTS_M = (1.1, 1.2, 0.04)
"""Length (x), width (y) and thickness (z) of the plate, metres."""
PLATFORM_CENTRE_XY_M = (0.05, -0.1)
"""Where the plate's centre is on the floor, metres (it reaches under the hand target)."""
PLATFORM_TOP_Z_M = -0.002
"""The plate's top, just below the floor grid, metres."""
FLOOR_BUILTINS = frozenset({"platform", "foot_markings"})
"""Built-ins that belong to the floor: what-if sweeps of the work height or distance, which
move the workstation, leave them where the worker stands."""
MARK_WIDTH_M = 0.02
MARK_HEIGHT_M = 0.003
FOOT_MARK_SIZE_M = (0.27, 0.11)
"""Length (x) and width (y) of a foot outline, metres."""
FOOT_MARK_CENTRES_M = ((0.06, -0.1), (0.06, 0.1))
"""Centres of the right and left foot outlines (the sole point is near the heel), metres."""


def _strip(cx: float, cy: float, lx: float, ly: float) -> trimesh.Trimesh:
    strip = trimesh.creation.box(extents=[lx, ly, MARK_HEIGHT_M])
    strip.apply_translation([cx, cy, 0.5 * MARK_HEIGHT_M])
    return strip


def _outline(cx: float, cy: float, length_m: float, width_m: float) -> list[trimesh.Trimesh]:
    w = MARK_WIDTH_M
    return [
        _strip(cx, cy - 0.5 * (width_m - w), length_m, w),
        _strip(cx, cy + 0.5 * (width_m - w), length_m, w),
        _strip(cx - 0.5 * (length_m - w), cy, w, width_m - 2 * w),
        _strip(cx + 0.5 * (length_m - w), cy, w, width_m - 2 * w),
    ]


def platform_mesh() -> trimesh.Trimesh:
    """The plate, top at :data:`PLATFORM_TOP_Z_M`."""
    lx, ly, lz = PLATFORM_EXTENTS_M
    plate = trimesh.creation.box(extents=[lx, ly, lz])
    plate.apply_translation([*PLATFORM_CENTRE_XY_M, PLATFORM_TOP_Z_M - 0.5 * lz])
    return plate


def foot_marking_parts() -> list[trimesh.Trimesh]:
    """Closed strips: two foot outlines and the platform's front-edge line."""
    parts: list[trimesh.Trimesh] = []
    for cx, cy in FOOT_MARK_CENTRES_M:
        parts += _outline(cx, cy, *FOOT_MARK_SIZE_M)
    lx, ly, _ = PLATFORM_EXTENTS_M
    front_x = PLATFORM_CENTRE_XY_M[0] + 0.5 * lx - 0.04
    parts.append(_strip(front_x, PLATFORM_CENTRE_XY_M[1], 2 * MARK_WIDTH_M, ly - 0.08))
    return parts


def foot_markings_mesh() -> trimesh.Trimesh:
    """All of :func:`foot_marking_parts` in one mesh."""
    mesh = trimesh.util.concatenate(foot_marking_parts())
    assert isinstance(mesh, trimesh.Trimesh)
    return mesh


__all__ = [
    "FLOOR_BUILTINS",
    "FOOT_MARK_CENTRES_M",
    "PLATFORM_EXTENTS_M",
    "PLATFORM_TOP_Z_M",
    "foot_marking_parts",
    "foot_markings_mesh",
    "platform_mesh",
]
