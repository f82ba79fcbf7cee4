"""Support polygon and point-in-polygon tests on the floor plane (z = 0)."""

from __future__ import annotations

import numpy as np


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull of 2-D points (Andrew's monotone chain)."""
    pts = sorted({(float(x), float(y)) for x, y in np.asarray(points)[:, :2]})
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def inside_convex(polygon_ccw: np.ndarray, point: np.ndarray, margin_m: float = 0.0) -> bool:
    """Whether a 2-D point lies inside a counter-clockwise convex polygon (``margin_m`` inset)."""
    if len(polygon_ccw) < 3:
        return False
    p = np.asarray(point, dtype=float)[:2]
    for i in range(len(polygon_ccw)):
        a, b = polygon_ccw[i], polygon_ccw[(i + 1) % len(polygon_ccw)]
        edge = b - a
        cross = edge[0] * (p[1] - a[1]) - edge[1] * (p[0] - a[0])
        if cross < margin_m * float(np.linalg.norm(edge)):
            return False
    return True
