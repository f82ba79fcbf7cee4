"""Independent geometry helpers for the body-surface tests (numpy only)."""

import numpy as np


def winding_numbers(vertices: np.ndarray, faces: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Generalised winding number of each point (1 inside a closed outward mesh, 0 outside).

    Van Oosterom & Strackee solid angle per triangle:
    ``tan(omega / 2) = det[a b c] / (|a||b||c| + (a.b)|c| + (b.c)|a| + (c.a)|b|)``.
    """
    if len(points) == 0:
        return np.zeros(0)
    tri = vertices[faces]  # (F, 3, 3)
    a, b, c = (tri[None, :, k] - points[:, None, :] for k in range(3))  # (P, F, 3)
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    num = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
    den = (
        la * lb * lc
        + np.einsum("pfi,pfi->pf", a, b) * lc
        + np.einsum("pfi,pfi->pf", b, c) * la
        + np.einsum("pfi,pfi->pf", c, a) * lb
    )
    return 2.0 * np.arctan2(num, den).sum(axis=1) / (4.0 * np.pi)


def distance_to_segment(points: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Distance of each point to the line segment from ``start`` to ``end``."""
    d = end - start
    t = np.clip((points - start) @ d / max(float(d @ d), 1e-18), 0.0, 1.0)
    return np.linalg.norm(points - (start + t[:, None] * d), axis=1)


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    v0, v1, v2 = (vertices[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", v0, np.cross(v1, v2)).sum() / 6.0)
