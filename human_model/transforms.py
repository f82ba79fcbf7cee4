"""Quaternion order conversions, written once.

viser uses ``wxyz``; Pinocchio's configuration vector and ``pin.Quaternion.coeffs()`` use
``xyzw``. Every conversion in the project goes through these helpers.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def xyzw_to_wxyz(q_xyzw: np.ndarray) -> np.ndarray:
    """Reorder a quaternion from Pinocchio's ``(x, y, z, w)`` to viser's ``(w, x, y, z)``."""
    x, y, z, w = np.asarray(q_xyzw, dtype=float)
    return np.array([w, x, y, z])


def wxyz_to_xyzw(q_wxyz: np.ndarray) -> np.ndarray:
    """Reorder a quaternion from viser's ``(w, x, y, z)`` to Pinocchio's ``(x, y, z, w)``."""
    w, x, y, z = np.asarray(q_wxyz, dtype=float)
    return np.array([x, y, z, w])


def rotation_to_wxyz(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(w, x, y, z)`` of a rotation matrix, with ``w >= 0``."""
    quat = pin.Quaternion(np.asarray(rotation, dtype=float))
    quat.normalize()
    out = xyzw_to_wxyz(quat.coeffs())
    return out if out[0] >= 0 else -out


def wxyz_to_rotation(q_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix of a ``(w, x, y, z)`` quaternion (normalised first)."""
    w, x, y, z = np.asarray(q_wxyz, dtype=float)
    quat = pin.Quaternion(w, x, y, z)  # Pinocchio's constructor takes w first
    quat.normalize()
    return np.array(quat.toRotationMatrix())
