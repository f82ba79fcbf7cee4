"""Cross-sections of the body surface: superellipses fitted to a breadth, a depth and a girth.

A section is the superellipse ``|u - cu|^n / b^n + |v - cv|^n / a^n = 1`` (``a`` the half-width,
``b`` the half-depth, ``n = 2`` an ellipse, larger ``n`` a rounder box). Its perimeter is
Ramanujan's second approximation for the ellipse::

    P = pi (a + b) (1 + 3 h / (10 + sqrt(4 - 3 h))),   h = ((a - b) / (a + b))^2

and the length of a fine polygon for ``n != 2``. :func:`fit_section` keeps a measured breadth
exactly and matches the girth with the exponent (or, where the depth does not fit, the depth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

EXPONENT_RANGE = (2.0, 3.0)
"""Superellipse exponents a fitted section may take: ellipse to rounded box."""
_FINE = 720


@dataclass(frozen=True)
class Section:
    """One cross-section of a lofted part, at ``s_m`` along the part's axis (metres)."""

    s_m: float
    """Position along the loft axis, metres."""
    half_width_m: float
    """Half-width ``a`` along the section's ``v`` axis (the body's y for vertical parts), metres."""
    half_depth_m: float
    """Half-depth ``b`` along the section's ``u`` axis (the body's x for vertical parts), metres."""
    exponent: float = 2.0
    """Superellipse exponent ``n`` (2 = ellipse)."""
    centre_u_m: float = 0.0
    """Centre offset along ``u``, metres."""
    centre_v_m: float = 0.0
    """Centre offset along ``v``, metres."""

    def scaled(self, factor: float) -> Section:
        """The same section with both half-axes times ``factor`` (same centre)."""
        return Section(
            self.s_m,
            self.half_width_m * factor,
            self.half_depth_m * factor,
            self.exponent,
            self.centre_u_m,
            self.centre_v_m,
        )

    def at(self, s_m: float) -> Section:
        """The same section moved to ``s_m``."""
        return Section(
            s_m,
            self.half_width_m,
            self.half_depth_m,
            self.exponent,
            self.centre_u_m,
            self.centre_v_m,
        )


def ramanujan_perimeter_m(a_m: float, b_m: float) -> float:
    """Ellipse perimeter, Ramanujan's second approximation (formula in the module docstring)."""
    h = ((a_m - b_m) / (a_m + b_m)) ** 2
    return math.pi * (a_m + b_m) * (1.0 + 3.0 * h / (10.0 + math.sqrt(4.0 - 3.0 * h)))


def superellipse_perimeter_m(a_m: float, b_m: float, exponent: float) -> float:
    """Perimeter of ``|u/b|^n + |v/a|^n = 1``: Ramanujan for ``n = 2``, else a 720-gon."""
    if exponent == 2.0:
        return ramanujan_perimeter_m(a_m, b_m)
    ring = superellipse_ring(a_m, b_m, exponent, _FINE)
    return float(np.linalg.norm(np.diff(ring, axis=0, append=ring[:1]), axis=1).sum())


def superellipse_ring(a_m: float, b_m: float, exponent: float, n_points: int) -> np.ndarray:
    """``(n_points, 2)`` points ``(u, v)`` on the superellipse, counter-clockwise from ``+u``.

    ``u = b sgn(cos t) |cos t|^(2/n)``, ``v = a sgn(sin t) |sin t|^(2/n)``.
    """
    t = np.linspace(0.0, 2.0 * math.pi, n_points, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    e = 2.0 / exponent
    return np.column_stack([b_m * np.sign(c) * np.abs(c) ** e, a_m * np.sign(s) * np.abs(s) ** e])


def ellipse_for_girth(girth_m: float, aspect: float = 1.0) -> tuple[float, float]:
    """Half-axes ``(a, b)`` with ``a / b = aspect`` whose Ramanujan perimeter is ``girth_m``."""
    b = girth_m / ramanujan_perimeter_m(aspect, 1.0)
    return aspect * b, b


def _solve_depth(a_m: float, girth_m: float, exponent: float) -> float:
    lo, hi = 1e-4, girth_m
    for _ in range(36):
        mid = 0.5 * (lo + hi)
        if superellipse_perimeter_m(a_m, mid, exponent) < girth_m:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def fit_section(
    s_m: float, breadth_m: float, depth_m: float, girth_m: float, centre_u_m: float = 0.0
) -> Section:
    """The section with the measured breadth whose perimeter equals the girth.

    The exponent ``n`` in :data:`EXPONENT_RANGE` is solved for the measured depth; where even
    the ellipse is too long (``P(a, b, 2) > girth``) or the roundest box too short
    (``P(a, b, 3) < girth``), the exponent stays at that bound and the depth is solved instead.
    """
    a, b = 0.5 * breadth_m, 0.5 * depth_m
    lo_n, hi_n = EXPONENT_RANGE
    if superellipse_perimeter_m(a, b, lo_n) >= girth_m:
        return Section(s_m, a, _solve_depth(a, girth_m, lo_n), lo_n, centre_u_m)
    if superellipse_perimeter_m(a, b, hi_n) <= girth_m:
        return Section(s_m, a, _solve_depth(a, girth_m, hi_n), hi_n, centre_u_m)
    for _ in range(30):
        mid = 0.5 * (lo_n + hi_n)
        if superellipse_perimeter_m(a, b, mid) < girth_m:
            lo_n = mid
        else:
            hi_n = mid
    return Section(s_m, a, b, 0.5 * (lo_n + hi_n), centre_u_m)
