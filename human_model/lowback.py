r"""L4/L5 compression from the static low-back moment: a single-equivalent-muscle model.

Model (Chaffin 1969; Chaffin, Andersson & Martin, *Occupational Biomechanics*): the back
extensors act parallel to the trunk with a moment arm ``d = 5 cm`` and alone balance the
bending moment at the lumbar joint, so

.. math::
    F_c = \frac{\sqrt{M_{flex}^2 + M_{lat}^2}}{d} + F \cdot u

with ``M_flex`` and ``M_lat`` the flexion and lateral components of the low-back moment about
the trunk's own axes, ``F`` the force the lower body supplies to hold the upper body and ``u``
the trunk axis. Abdominal pressure and antagonists are ignored, so the estimate is
conservative for lifting and crude for twisting. The lumbar joint of this model sits at the
omphalion, near L3/L4 to L4/L5; the result is reported as the L4/L5 estimate.
NIOSH (1981) action limit 3400 N; maximum permissible limit 6400 N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dynamics import StaticAnalysis

EXTENSOR_MOMENT_ARM_M = 0.05
"""Back-extensor moment arm about the lumbar joint (assumption of the single-muscle model)."""
NIOSH_ACTION_LIMIT_N = 3400.0
"""NIOSH 1981 action limit for L5/S1 compression."""
NIOSH_MAXIMUM_LIMIT_N = 6400.0
"""NIOSH 1981 maximum permissible limit."""
MODEL_NAME = "single equivalent extensor muscle, 5 cm moment arm (Chaffin 1969)"


@dataclass(frozen=True)
class LowBackLoad:
    """Low-back moment and the estimated L4/L5 compression."""

    moment_Nm: np.ndarray
    """Moment at the lumbar joint, world axes."""
    flexion_moment_Nm: float
    """Component about the trunk's flexion axis (negative: the extensors must act)."""
    lateral_moment_Nm: float
    """Component about the trunk's lateral-bend axis."""
    twist_moment_Nm: float
    """Component about the trunk axis."""
    compression_N: float
    """Estimated L4/L5 compression, newtons."""
    shear_N: float
    """Force across the trunk axis, newtons."""
    model: str
    """The model used, in words."""

    @property
    def above_action_limit(self) -> bool:
        """Compression above the NIOSH action limit (3400 N)."""
        return self.compression_N > NIOSH_ACTION_LIMIT_N


def low_back_load(static: StaticAnalysis) -> LowBackLoad:
    """Estimate L4/L5 compression from a :class:`StaticAnalysis`."""
    u = static.trunk_axis / np.linalg.norm(static.trunk_axis)
    m = static.low_back_moment_Nm
    twist = float(m @ u)
    bending = m - twist * u
    # flexion axis: the trunk's lateral (y) direction, orthogonalised against the trunk axis
    lateral_dir = np.cross(u, [1.0, 0.0, 0.0])
    if np.linalg.norm(lateral_dir) < 1e-6:
        lateral_dir = np.cross(u, [0.0, 0.0, 1.0])
    flex_axis = lateral_dir / np.linalg.norm(lateral_dir)
    flexion = float(bending @ flex_axis)
    lateral = float(np.linalg.norm(bending - flexion * flex_axis))
    axial = float(static.low_back_force_N @ u)
    shear = float(np.linalg.norm(static.low_back_force_N - axial * u))
    compression = float(np.linalg.norm(bending)) / EXTENSOR_MOMENT_ARM_M + max(axial, 0.0)
    return LowBackLoad(m.copy(), flexion, lateral, twist, compression, shear, MODEL_NAME)
