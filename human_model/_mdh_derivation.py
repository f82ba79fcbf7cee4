"""Derive the modified-DH table from the anatomical description.

Each joint ``j`` with parent frame ``i`` (rotation ``R_i``, a signed permutation in the zero
posture, and origin ``o_i``) and joint centre ``p_j`` on axis ``a_j`` gets:

- ``b = (p_j - o_i) . z_i``;
- if ``a_j`` is perpendicular to ``z_i``: common normal ``u = z_i x a_j``, ``gamma`` turns
  ``x_i`` onto ``u``, ``alpha`` turns ``z_i`` onto ``a_j`` about ``u``,
  ``d = (p_j - o_i) . u`` and ``r = (p_j - o_i) . a_j``;
- if ``a_j`` is parallel to ``z_i``: ``u`` follows the in-plane offset (which must lie along one
  axis), ``alpha`` is 0 or 180 degrees, ``d`` is the in-plane distance and ``r = 0``;
- ``theta = 0``, so the child frame is ``R_i Rz(gamma) Rx(alpha)``.

Because every axis and offset is along a world axis in the zero posture, ``b``, ``d``, ``r`` stay
linear expressions of the body dimensions and the angles are multiples of 90 degrees.
Run ``python -m human_model._mdh_derivation`` to rewrite ``assets/data/skeleton_mdh.csv``.
"""

from __future__ import annotations

import csv
import io
import math

import numpy as np

from . import linexpr
from ._tables import DATA_DIR
from .errors import DataTableError
from .skeleton import MDH_TABLE, PELVIS, DofSpec, dof_specs

HEADER = ["dof", "parent", "gamma_deg", "b", "alpha_deg", "d", "theta_deg", "r", "source"]
SOURCE = "derived from skeleton_anatomy.csv by human_model/_mdh_derivation.py"


def _dot(vec: tuple[linexpr.LinExpr, ...], axis: np.ndarray) -> linexpr.LinExpr:
    out: linexpr.LinExpr = {}
    for comp, w in zip(vec, axis, strict=True):
        if w != 0.0:
            out = linexpr.add(out, comp, float(w))
    return out


def _rot_z(a: float) -> np.ndarray:
    c, s = round(math.cos(a)), round(math.sin(a))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=float)


def _rot_x(a: float) -> np.ndarray:
    c, s = round(math.cos(a)), round(math.sin(a))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)


def derive_rows(specs: tuple[DofSpec, ...]) -> list[dict[str, str]]:
    """The MDH rows (as CSV cells) for the given anatomy, in the same order."""
    frames: dict[str, tuple[np.ndarray, tuple[linexpr.LinExpr, ...]]] = {
        PELVIS: (np.eye(3), ({}, {}, {}))
    }
    rows = []
    for spec in specs:
        rot_i, org_i = frames[spec.parent]
        delta_world = tuple(
            linexpr.add(p, o, -1.0) for p, o in zip(spec.origin, org_i, strict=True)
        )
        x_i, y_i, z_i = rot_i[:, 0], rot_i[:, 1], rot_i[:, 2]
        a = np.array(spec.axis)
        b = _dot(delta_world, z_i)
        a_dot_z = float(a @ z_i)
        if abs(a_dot_z) < 1e-9:
            u = np.cross(z_i, a)
            gamma = math.atan2(float(u @ y_i), float(u @ x_i))
            y_mid = np.cross(z_i, u)
            alpha = math.atan2(-float(a @ y_mid), float(a @ z_i))
            d = _dot(delta_world, u)
            r = _dot(delta_world, a)
        else:
            comp_x, comp_y = _dot(delta_world, x_i), _dot(delta_world, y_i)
            if comp_x and comp_y:
                raise DataTableError(
                    f"{spec.name}: offset from a parallel parent axis must lie along one axis"
                )
            if comp_y:
                gamma, d = math.pi / 2, comp_y
            else:
                gamma, d = 0.0, comp_x
            alpha = 0.0 if a_dot_z > 0 else math.pi
            r = {}
        rot_j = rot_i @ _rot_z(gamma) @ _rot_x(alpha)
        if not np.allclose(rot_j[:, 2], a):
            raise DataTableError(f"{spec.name}: derived frame z does not match the axis")
        frames[spec.name] = (rot_j, spec.origin)
        rows.append(
            {
                "dof": spec.name,
                "parent": spec.parent,
                "gamma_deg": f"{math.degrees(gamma):g}",
                "b": linexpr.format_expr(b),
                "alpha_deg": f"{math.degrees(alpha):g}",
                "d": linexpr.format_expr(d),
                "theta_deg": "0",
                "r": linexpr.format_expr(r),
                "source": SOURCE,
            }
        )
    return rows


def render_table() -> str:
    """The CSV text of the derived MDH table."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=HEADER, lineterminator="\n")
    writer.writeheader()
    writer.writerows(derive_rows(dof_specs()))
    return buf.getvalue()


if __name__ == "__main__":
    (DATA_DIR / MDH_TABLE).write_text(render_table(), encoding="utf-8")
    print(f"wrote {DATA_DIR / MDH_TABLE}")
