"""Limb and neck radii of the display surface, from ANSUR II girths (metres).

Each girth ``C`` becomes an ellipse with a chosen aspect ``a / b`` whose Ramanujan perimeter is
``C`` (:func:`~human_model.surface.sections.ellipse_for_girth`); a circle is ``r = C / (2 pi)``.
Assumptions (display only): the relaxed upper arm is 0.92 of ANSUR's flexed biceps girth and the
relaxed forearm 0.95 of its flexed girth; the knee is 0.92 of the lower-thigh radius; the elbow
is 0.85 of the mean of the arm and forearm radii; the deltoid ball reaches half the bideltoid
breadth from the shoulder joint centre, within 1.05 to 1.7 arm radii.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from ..body_shape import BodyShape
from .sections import ellipse_for_girth

RELAXED_ARM = 0.92
RELAXED_FOREARM = 0.95
THIGH_TOP_ASPECT = 0.85
"""Breadth / depth of the upper thigh (deeper than broad at the gluteal furrow)."""
WRIST_ASPECT = 1.4
"""Breadth / depth of the wrist."""


@dataclass(frozen=True)
class LimbRadii:
    """Half-axes of the limb sections, metres (``(a, b)`` = half-width, half-depth)."""

    thigh_top_m: tuple[float, float]
    thigh_m: tuple[float, float]
    lower_thigh_m: float
    knee_m: float
    calf_m: tuple[float, float]
    ankle_m: float
    deltoid_m: float
    upper_arm_m: float
    elbow_m: float
    forearm_m: float
    wrist_m: tuple[float, float]
    """Wrist half-axes across (radius-ulna) and through (palm-back) the wrist."""
    neck_m: float

    @classmethod
    def from_shape(cls, shape: BodyShape, lengths_m: Mapping[str, float]) -> LimbRadii:
        """Radii from the girths (formulas and assumptions in the module docstring)."""
        tau = 2.0 * math.pi
        lower_thigh = shape.lower_thigh_circumference_m / tau
        arm = RELAXED_ARM * shape.upper_arm_circumference_m / tau
        forearm = RELAXED_FOREARM * shape.forearm_circumference_m / tau
        deltoid = 0.5 * shape.bideltoid_breadth_m - lengths_m["shoulder_half_width"]
        wrist_across, wrist_through = ellipse_for_girth(shape.wrist_circumference_m, WRIST_ASPECT)
        return cls(
            thigh_top_m=ellipse_for_girth(shape.thigh_circumference_m, THIGH_TOP_ASPECT),
            thigh_m=ellipse_for_girth(0.93 * shape.thigh_circumference_m, 0.92),
            lower_thigh_m=lower_thigh,
            knee_m=0.92 * lower_thigh,
            calf_m=ellipse_for_girth(shape.calf_circumference_m, 0.9),
            ankle_m=shape.ankle_circumference_m / tau,
            deltoid_m=min(max(deltoid, 1.05 * arm), 1.7 * arm),
            upper_arm_m=arm,
            elbow_m=0.85 * 0.5 * (arm + forearm),
            forearm_m=forearm,
            wrist_m=(wrist_across, wrist_through),
            neck_m=shape.neck_circumference_m / tau,
        )
