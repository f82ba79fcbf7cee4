"""The orbital junction's rivet holes: their numbers, where they are, which one is drilled.

The holes lie on the fuselage section's arc every ``HOLE_SPACING_DEG`` degrees
(:func:`hole_angles_deg`), in the section's frame ``p_k = (-R cos a_k, 0, R sin a_k)``.
They are numbered 1, 2, ... from the lowest hole upward (ascending angle), as a worker
counts them along the junction.

The hole being drilled is the hole nearest the drill's bit tip, if that hole is at most
:data:`DRILLED_HOLE_MAX_DISTANCE_M` away (the drill is at the skin); otherwise none is.
"""

from __future__ import annotations

import math

import numpy as np

FUSELAGE_RADIUS_M = 1.98
"""Inner radius of the fuselage section's skin (about an A320's), metres."""
SKIN_THICKNESS_M = 0.02
HOLE_SPACING_DEG = 4.0
HOLE_ARC_DEG = 60.0
"""The holes run from ``-HOLE_ARC_DEG`` to ``+HOLE_ARC_DEG`` (0 faces the worker)."""
HOLE_RADIUS_M = 0.015
"""Radius of the discs drawn for the holes (larger than a rivet hole, to be seen), metres."""
DRILLED_HOLE_MAX_DISTANCE_M = 0.10
"""A hole further than this from the bit tip is not being drilled, metres."""


def hole_angles_deg() -> np.ndarray:
    """Angles of the junction holes from the point facing the worker, degrees (+ = up)."""
    n = int(HOLE_ARC_DEG // HOLE_SPACING_DEG)
    return np.arange(-n, n + 1) * HOLE_SPACING_DEG


def hole_numbers() -> tuple[int, ...]:
    """The number of each hole of :func:`hole_angles_deg`: 1 for the lowest, counting upward."""
    order = np.argsort(hole_angles_deg(), kind="stable")
    numbers = np.empty(order.size, dtype=int)
    numbers[order] = np.arange(1, order.size + 1)
    return tuple(int(n) for n in numbers)


def hole_positions_local() -> np.ndarray:
    """Junction holes in the fuselage section's frame, metres: ``(-R cos a, 0, R sin a)``."""
    a = np.radians(hole_angles_deg())
    return np.column_stack(
        [-FUSELAGE_RADIUS_M * np.cos(a), np.zeros_like(a), FUSELAGE_RADIUS_M * np.sin(a)]
    )


def hole_normals_local() -> np.ndarray:
    """Outward normals of the skin at the holes (pointing toward the worker)."""
    p = hole_positions_local()
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def to_world(
    points_local: np.ndarray,
    rotation: np.ndarray,
    position_m: tuple[float, float, float] | np.ndarray,
    scale: float = 1.0,
) -> np.ndarray:
    """Points of an object's frame in the world: ``p_world = R (s p) + t``."""
    return (np.asarray(points_local, dtype=float) * scale) @ np.asarray(rotation).T + np.asarray(
        position_m, dtype=float
    )


def drilled_hole(holes_world_m: np.ndarray, tip_world_m: np.ndarray) -> int | None:
    """Index of the hole being drilled: the one nearest the bit tip, if within reach.

    ``argmin_k |h_k - tip|``, or None when that distance exceeds
    :data:`DRILLED_HOLE_MAX_DISTANCE_M` (or there are no holes). Ties go to the lower index.
    """
    holes = np.asarray(holes_world_m, dtype=float).reshape(-1, 3)
    if holes.shape[0] == 0:
        return None
    distances = np.linalg.norm(holes - np.asarray(tip_world_m, dtype=float), axis=1)
    k = int(np.argmin(distances))
    if not math.isfinite(float(distances[k])) or distances[k] > DRILLED_HOLE_MAX_DISTANCE_M:
        return None
    return k


__all__ = [
    "DRILLED_HOLE_MAX_DISTANCE_M",
    "FUSELAGE_RADIUS_M",
    "HOLE_ARC_DEG",
    "HOLE_RADIUS_M",
    "HOLE_SPACING_DEG",
    "SKIN_THICKNESS_M",
    "drilled_hole",
    "hole_angles_deg",
    "hole_normals_local",
    "hole_numbers",
    "hole_positions_local",
    "to_world",
]
