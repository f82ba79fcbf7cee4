r"""The 28-DOF skeleton: anatomical description, joint limits, MDH table and effectors.

The model builder reads ``assets/data/skeleton_mdh.csv``: one row per revolute DOF in
modified Denavit-Hartenberg form (Khalil & Kleinfinger 1986), which places joint ``j`` in the
frame of its parent joint ``i`` as

.. math::
    {}^{i}T_{j} = R_z(\gamma_j)\,T_z(b_j)\,R_x(\alpha_j)\,T_x(d_j)\,R_z(\theta_j + q_j)\,T_z(r_j)

with ``b``, ``d``, ``r`` given as linear expressions of the body dimensions, so that one table
serves every stature. The table is derived from ``skeleton_anatomy.csv`` (joint centres and
axes in the neutral frame) by :mod:`human_model._mdh_derivation`; a test keeps them equal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np

from . import linexpr
from ._tables import as_float, read_table
from .errors import DataTableError

ANATOMY_TABLE = "skeleton_anatomy.csv"
LIMITS_TABLE = "joint_limits.csv"
MDH_TABLE = "skeleton_mdh.csv"
EFFECTOR_TABLE = "effectors.csv"

PELVIS = "pelvis"
"""Name of the free-flyer root (its joint, body and frame)."""

_AXES = {
    "+x": (1.0, 0.0, 0.0),
    "-x": (-1.0, 0.0, 0.0),
    "+y": (0.0, 1.0, 0.0),
    "-y": (0.0, -1.0, 0.0),
    "+z": (0.0, 0.0, 1.0),
    "-z": (0.0, 0.0, -1.0),
}


@dataclass(frozen=True)
class DofSpec:
    """One revolute DOF as the anatomy table describes it (neutral frame, zero angles)."""

    name: str
    """DOF name, e.g. ``"r_shoulder_flexion"``."""
    group: str
    """Anatomical joint it belongs to, e.g. ``"r_shoulder"``."""
    parent: str
    """Parent DOF, or ``"pelvis"``."""
    origin: tuple[linexpr.LinExpr, linexpr.LinExpr, linexpr.LinExpr]
    """Joint centre relative to the mid-hip point, world axes, as length expressions."""
    axis: tuple[float, float, float]
    """Unit rotation axis in the world frame at zero angles; positive angles turn about it."""
    positive_direction: str
    """What a positive angle does, in words."""
    neutral_rad: float
    """Angle in the standing neutral posture, radians."""
    lower_rad: float
    """Lower joint limit, radians."""
    upper_rad: float
    """Upper joint limit, radians."""
    limit_source: str
    """Where the limits come from."""
    limit_confidence: str
    """Confidence tag of the limits (P, S, C, D, U as in biomech-data.md)."""


@dataclass(frozen=True)
class MdhRow:
    """One modified-DH row (angles in radians, lengths as expressions)."""

    dof: str
    """DOF name."""
    parent: str
    """Parent DOF or ``"pelvis"``."""
    gamma_rad: float
    """Rotation about the parent z before the offset ``b``."""
    b: linexpr.LinExpr
    """Offset along the parent z, metres."""
    alpha_rad: float
    """Rotation about the common normal x."""
    d: linexpr.LinExpr
    """Offset along the common normal x, metres."""
    theta_rad: float
    """Constant angle added to the joint coordinate."""
    r: linexpr.LinExpr
    """Offset along the joint axis z, metres."""


@dataclass(frozen=True)
class EffectorSpec:
    """An effector frame fixed to a DOF's body, world-aligned in the zero posture."""

    name: str
    """Effector name, e.g. ``"right_hand"``."""
    parent_dof: str
    """The DOF whose body carries it."""
    offset: tuple[linexpr.LinExpr, linexpr.LinExpr, linexpr.LinExpr]
    """Offset from the parent joint centre, world axes at zero angles."""
    description: str
    """What the frame marks."""


def _axis(text: str, where: str) -> tuple[float, float, float]:
    if text not in _AXES:
        raise DataTableError(f"{where}: axis {text!r} is not one of {sorted(_AXES)}")
    return _AXES[text]


@cache
def dof_specs() -> tuple[DofSpec, ...]:
    """The 28 DOF in model order, with limits merged in.

    Raises:
        DataTableError: Missing limits, unknown parents, or a limit range that excludes the
            neutral angle.
    """
    limits = {r["dof"]: r for r in read_table(LIMITS_TABLE)}
    specs: list[DofSpec] = []
    seen = {PELVIS}
    for row in read_table(ANATOMY_TABLE):
        name = row["dof"]
        where = f"{ANATOMY_TABLE} row {name}"
        if row["parent"] not in seen:
            raise DataTableError(f"{where}: parent {row['parent']!r} is not defined above it")
        if name not in limits:
            raise DataTableError(f"{LIMITS_TABLE} has no row for DOF {name!r}")
        lim = limits[name]
        lower = math.radians(as_float(lim, "lower_deg", LIMITS_TABLE))
        upper = math.radians(as_float(lim, "upper_deg", LIMITS_TABLE))
        neutral = math.radians(as_float(row, "neutral_deg", ANATOMY_TABLE))
        if not lower <= neutral <= upper:
            raise DataTableError(f"{where}: neutral angle lies outside the joint limits")
        specs.append(
            DofSpec(
                name=name,
                group=row["group"],
                parent=row["parent"],
                origin=(
                    linexpr.parse(row["origin_x"]),
                    linexpr.parse(row["origin_y"]),
                    linexpr.parse(row["origin_z"]),
                ),
                axis=_axis(row["axis"], where),
                positive_direction=row["positive_direction"],
                neutral_rad=neutral,
                lower_rad=lower,
                upper_rad=upper,
                limit_source=lim["source"],
                limit_confidence=lim["confidence"],
            )
        )
        seen.add(name)
    if len(specs) != 28:
        raise DataTableError(f"{ANATOMY_TABLE} must hold exactly 28 DOF, found {len(specs)}")
    return tuple(specs)


@cache
def mdh_rows() -> tuple[MdhRow, ...]:
    """The modified-DH table the model builder reads, in model order."""
    rows = []
    for r in read_table(MDH_TABLE):
        rows.append(
            MdhRow(
                dof=r["dof"],
                parent=r["parent"],
                gamma_rad=math.radians(as_float(r, "gamma_deg", MDH_TABLE)),
                b=linexpr.parse(r["b"]),
                alpha_rad=math.radians(as_float(r, "alpha_deg", MDH_TABLE)),
                d=linexpr.parse(r["d"]),
                theta_rad=math.radians(as_float(r, "theta_deg", MDH_TABLE)),
                r=linexpr.parse(r["r"]),
            )
        )
    names = [s.name for s in dof_specs()]
    if [r.dof for r in rows] != names:
        raise DataTableError(f"{MDH_TABLE} rows must list the DOF of {ANATOMY_TABLE} in order")
    return tuple(rows)


@cache
def effector_specs() -> tuple[EffectorSpec, ...]:
    """Effector frames: hands, feet and head."""
    dofs = {s.name for s in dof_specs()}
    out = []
    for r in read_table(EFFECTOR_TABLE):
        if r["parent_dof"] not in dofs:
            raise DataTableError(f"{EFFECTOR_TABLE}: unknown parent DOF {r['parent_dof']!r}")
        out.append(
            EffectorSpec(
                name=r["effector"],
                parent_dof=r["parent_dof"],
                offset=(
                    linexpr.parse(r["offset_x"]),
                    linexpr.parse(r["offset_y"]),
                    linexpr.parse(r["offset_z"]),
                ),
                description=r["description"],
            )
        )
    return tuple(out)


def mdh_transform(
    gamma: float, b: float, alpha: float, d: float, theta: float, r: float
) -> np.ndarray:
    """Homogeneous 4x4 ``Rz(gamma) Tz(b) Rx(alpha) Tx(d) Rz(theta) Tz(r)``."""

    def rz(a: float) -> np.ndarray:
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def rx(a: float) -> np.ndarray:
        c, s = math.cos(a), math.sin(a)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def tz(v: float) -> np.ndarray:
        t = np.eye(4)
        t[2, 3] = v
        return t

    def tx(v: float) -> np.ndarray:
        t = np.eye(4)
        t[0, 3] = v
        return t

    return rz(gamma) @ tz(b) @ rx(alpha) @ tx(d) @ rz(theta) @ tz(r)
