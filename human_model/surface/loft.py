"""Closed lofted surfaces: rings of superellipse sections joined into a watertight mesh.

Sections are interpolated along the axis with monotone cubic (PCHIP) curves per parameter, so a
profile never overshoots its stations (no bulges between them). Each end is closed with a
rounded cap: rings ``k = 1 .. K-1`` at ``phi_k = (pi / 2) k / K`` scaled by ``cos(phi_k)`` and
moved ``depth * sin(phi_k)`` past the end, then a pole (an ellipsoidal cap of that depth).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.interpolate import PchipInterpolator

from .sections import Section

N_CAP_RINGS = 4
"""Rings per rounded cap (the pole excluded)."""


def sample_sections(stations: Sequence[Section], s_values: np.ndarray) -> list[Section]:
    """Sections at ``s_values`` interpolated between ``stations`` (PCHIP per parameter).

    Outside the stations' span the nearest station is held.
    """
    ordered = sorted(stations, key=lambda sec: sec.s_m)
    s = np.array([sec.s_m for sec in ordered])
    fields = np.array(
        [
            [sec.half_width_m, sec.half_depth_m, sec.exponent, sec.centre_u_m, sec.centre_v_m]
            for sec in ordered
        ]
    )
    q = np.clip(np.asarray(s_values, dtype=float), s[0], s[-1])
    if len(ordered) == 1:
        values = np.repeat(fields, q.size, axis=0)
    else:
        values = PchipInterpolator(s, fields, axis=0)(q)
    return [Section(float(si), *map(float, row)) for si, row in zip(s_values, values, strict=True)]


def stations_between(s_start_m: float, s_end_m: float, spacing_m: float) -> np.ndarray:
    """Evenly spaced positions from start to end (both included), at most ``spacing_m`` apart."""
    n = max(2, math.ceil(abs(s_end_m - s_start_m) / spacing_m) + 1)
    return np.linspace(s_start_m, s_end_m, n)


def _cap(end: Section, direction: float, depth_m: float) -> list[Section]:
    out = []
    for k in range(1, N_CAP_RINGS):
        phi = 0.5 * math.pi * k / N_CAP_RINGS
        out.append(end.scaled(math.cos(phi)).at(end.s_m + direction * depth_m * math.sin(phi)))
    return out


def loft(
    rings: Sequence[Section], n_around: int, cap_start_m: float, cap_end_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """A closed mesh through ``rings`` (ordered along the axis), capped at both ends.

    Args:
        rings: At least two sections, in order along the axis (either direction).
        n_around: Points per ring.
        cap_start_m: Depth of the cap beyond the first ring, metres (> 0).
        cap_end_m: Depth of the cap beyond the last ring, metres (> 0).

    Returns:
        ``(vertices, faces)``: vertices ``(V, 3)`` as ``(u, v, s)``, faces ``(F, 3)`` oriented
        with outward normals (positive signed volume).
    """
    first, last = rings[0], rings[-1]
    d_start = math.copysign(1.0, first.s_m - rings[1].s_m)
    d_end = math.copysign(1.0, last.s_m - rings[-2].s_m)
    all_rings = (
        list(reversed(_cap(first, d_start, cap_start_m)))
        + list(rings)
        + _cap(last, d_end, cap_end_m)
    )
    params = np.array(
        [
            [r.half_width_m, r.half_depth_m, r.exponent, r.centre_u_m, r.centre_v_m, r.s_m]
            for r in all_rings
        ]
    )
    a, b, n, cu, cv, sv = (params[:, k : k + 1] for k in range(6))
    t = np.linspace(0.0, 2.0 * math.pi, n_around, endpoint=False)[None, :]
    c, s = np.cos(t), np.sin(t)
    e = 2.0 / n  # the superellipse_ring formula, every ring at once
    u = cu + b * np.sign(c) * np.abs(c) ** e
    v = cv + a * np.sign(s) * np.abs(s) ** e
    ring_pts = np.stack([u, v, np.broadcast_to(sv, u.shape)], axis=2).reshape(-1, 3)
    pole_start = [first.centre_u_m, first.centre_v_m, first.s_m + d_start * cap_start_m]
    pole_end = [last.centre_u_m, last.centre_v_m, last.s_m + d_end * cap_end_m]
    vertices = np.vstack([ring_pts, [pole_start, pole_end]])
    n_rings = len(all_rings)
    j = np.arange(n_around)
    jn = (j + 1) % n_around
    faces = []
    for i in range(n_rings - 1):
        a, b = i * n_around + j, (i + 1) * n_around + j
        an, bn = i * n_around + jn, (i + 1) * n_around + jn
        faces.append(np.column_stack([a, b, bn]))
        faces.append(np.column_stack([a, bn, an]))
    p0, p1 = n_rings * n_around, n_rings * n_around + 1
    faces.append(np.column_stack([np.full(n_around, p0), j, jn]))
    last_ring = (n_rings - 1) * n_around
    faces.append(np.column_stack([np.full(n_around, p1), last_ring + jn, last_ring + j]))
    f = np.vstack(faces).astype(np.int64)
    if signed_volume_m3(vertices, f) < 0.0:
        f = f[:, ::-1].copy()
    return vertices, f


def signed_volume_m3(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Signed volume of a closed mesh, ``sum(v0 . (v1 x v2)) / 6`` (positive: normals outward)."""
    v0, v1, v2 = (vertices[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", v0, np.cross(v1, v2)).sum() / 6.0)
