"""The foot as a shoe standing on the floor.

In the foot's body frame (origin at the heel on the sole, ``+x`` toward the toes, ``z`` up), the
shoe is a loft along ``x`` of superellipse sections (``n = 3.5``) whose lowest point is ``z = 0``,
the sole (the foot effector's sole point lies on it). It runs from 1.2 cm behind the heel over the
longer of the ANSUR and the de Leva foot length plus 2 cm. Stations as fractions of that length:

- 0 (heel): half of ``heel_breadth`` plus 6 mm wide, a collar 1.9 ankle heights high;
- 0.28 (ankle): 0.45 ``foot_breadth`` + 6 mm, the same collar (it holds the ankle joint);
- 0.5 (instep): 0.5 ``foot_breadth`` + 6 mm, 1.35 ankle heights; 0.72 (ball): 0.52 + 6 mm,
  0.8 ankle heights; 0.92 (toes): 0.4 ``foot_breadth``, 0.6 ankle heights; a rounded toe cap.
"""

from __future__ import annotations

from collections.abc import Mapping

import trimesh

from ..body_shape import BodyShape
from .loft import sample_sections, stations_between
from .parts import forward_part, joined
from .sections import Section

N_AROUND = 24
HEEL_BACK_M = 0.012
EXPONENT = 3.5


def shoe_mesh(shape: BodyShape, lengths_m: Mapping[str, float]) -> trimesh.Trimesh:
    """The shoe in the foot frame (formulas in the module docstring)."""
    length = max(shape.foot_length_m, lengths_m["foot_length"]) + 0.02
    x0 = -HEEL_BACK_M
    ah, fb = lengths_m["ankle_height"], shape.foot_breadth_m
    collar = 1.9 * ah

    def sec(f: float, half_width_m: float, height_m: float) -> Section:
        return Section(x0 + f * length, half_width_m, 0.5 * height_m, EXPONENT, 0.5 * height_m)

    stations = [
        sec(0.0, 0.5 * shape.heel_breadth_m + 0.006, collar),
        sec(0.28, 0.45 * fb + 0.006, collar),
        sec(0.5, 0.5 * fb + 0.006, 1.35 * ah),
        sec(0.72, 0.52 * fb + 0.006, 0.8 * ah),
        sec(0.92, 0.4 * fb, 0.6 * ah),
    ]
    rings = sample_sections(stations, stations_between(x0, x0 + 0.92 * length, 0.015))
    return joined([forward_part(rings, N_AROUND, 0.01, 0.08 * length)])
