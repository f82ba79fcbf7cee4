"""The hand as a fist closed around the grip cylinder (:mod:`human_model.grip`).

In the hand's body frame (origin at the wrist joint centre, ``-z`` toward the fingers) the handle
axis runs along ``x`` through ``(0, 0, -L)``, ``L`` the de Leva wrist-to-3rd-metacarpal length
(the hand effector's grip centre). Three closed parts:

- fingers: a band around the handle, ``hand_breadth`` long along ``x``, with the handle radius
  plus a finger thickness of 0.2 ``hand_breadth`` on every side (superellipse, ``n = 2.6``,
  0.1 finger thickness toward the back of the hand), tapering to 0.85 at the little finger,
  with rounded ends half a finger thick;
- palm: from the wrist section to ``0.47 hand_breadth`` by the handle radius plus 0.6 finger
  thickness at ``0.55 L``, ending inside the finger band;
- thumb: a tube from the palm's index side across the palm side of the index and middle
  fingers, radius 0.12 ``hand_breadth`` tapering to 0.09.

The palm faces the body's midline in the zero posture: ``+y`` for the right hand, ``-y`` for
the left.
"""

from __future__ import annotations

import numpy as np
import trimesh

from ..body_shape import BodyShape
from ..grip import GRIP_DIAMETER_M
from .girths import LimbRadii
from .loft import sample_sections, stations_between
from .parts import forward_part, joined, tube_between, vertical_part
from .sections import Section

N_AROUND = 18


def fist_mesh(
    shape: BodyShape, hand_length_m: float, radii: LimbRadii, palm_sign: float
) -> trimesh.Trimesh:
    """The fist in the hand frame; ``palm_sign`` is +1 (right hand) or -1 (left)."""
    hb = shape.hand_breadth_m
    r_h = 0.5 * GRIP_DIAMETER_M
    finger = 0.2 * hb
    z_c = -hand_length_m
    band = [
        Section(x, r_h + finger, r_h + finger, 2.6, z_c, -palm_sign * 0.1 * finger).scaled(
            0.85 + 0.15 * (x / hb + 0.5)  # the little finger's end is smaller
        )
        for x in stations_between(-0.5 * hb, 0.5 * hb, 0.012)
    ]
    fingers = forward_part(band, N_AROUND, 0.5 * finger, 0.5 * finger)
    across, through = radii.wrist_m
    palm_stations = [
        Section(0.0, through, across),
        Section(0.55 * hand_length_m, r_h + 0.6 * finger, 0.47 * hb),
        Section(hand_length_m, r_h + 0.6 * finger, 0.47 * hb),
    ]
    rings = sample_sections(palm_stations, stations_between(0.0, hand_length_m, 0.015))
    palm = vertical_part(rings, N_AROUND, 0.3 * through, 0.3 * hand_length_m)
    thumb = tube_between(
        np.array([0.45 * hb, palm_sign * 0.3 * r_h, -0.45 * hand_length_m]),
        np.array([0.2 * hb, palm_sign * (r_h + 0.9 * finger), z_c - 0.2 * r_h]),
        0.12 * hb,
        0.09 * hb,
        16,
    )
    return joined([fingers, palm, thumb])
