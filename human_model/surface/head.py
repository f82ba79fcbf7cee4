"""Head and neck: an egg-shaped skull with a face forward (``+x``, the gaze), a nose, a neck.

In the head's body frame (origin at the vertex, ``z`` up, ``x`` the gaze), with ``E`` the eye
depth below the vertex and ``F`` the eye point ahead of the neck axis (the model's head
effector), head length ``HL`` and breadth ``HB`` (ANSUR II):

- skull: sections centred ``F + 12 mm - HL / 2`` along ``x`` (so the forehead lies 12 mm ahead
  of the eyes): 0.72 / 0.75 of the half-axes 3.5 cm below the vertex, the full half-axes at
  7.5 cm, 0.96 / 0.97 at the eyes, 0.82 / 0.8 at the mouth (``E + 4.5 cm``, shifted forward) and
  0.55 at the chin (``E - 8 mm + menton-sellion length``, its front 5 mm behind the eyes);
- nose: a tapering tube 2 to 3.8 cm below the eyes, out of the face by 2.2 cm;
- neck: a tube of the ANSUR neck girth from under the skull to the neck joint, with a ball
  around the joint that reaches into the trunk.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import trimesh

from ..body_shape import BodyShape
from .girths import LimbRadii
from .loft import sample_sections, stations_between
from .parts import joined, tube_between, vertical_part
from .sections import Section

N_AROUND = 28
SPACING_M = 0.017


def head_mesh(
    shape: BodyShape, lengths_m: Mapping[str, float], radii: LimbRadii
) -> trimesh.Trimesh:
    """Head and neck in the head frame (formulas in the module docstring)."""
    eye = lengths_m["head_neck"] - lengths_m["eye_above_neck"]
    fwd = lengths_m["eye_forward"]
    a, b = 0.5 * shape.head_breadth_m, 0.5 * shape.head_length_m
    cx = fwd + 0.012 - b
    chin = eye - 0.008 + shape.menton_sellion_length_m
    stations = [
        Section(0.035, 0.72 * a, 0.75 * b, 2.0, cx),
        Section(0.075, a, b, 2.0, cx),
        Section(eye, 0.96 * a, 0.97 * b, 2.0, cx),
        Section(eye + 0.045, 0.82 * a, 0.8 * b, 2.0, cx + 0.12 * b),
        Section(chin - 0.015, 0.55 * a, 0.55 * b, 2.0, fwd - 0.005 - 0.55 * b),
    ]
    rings = sample_sections(stations, stations_between(0.035, chin - 0.015, SPACING_M))
    skull = vertical_part(rings, N_AROUND, 0.035, 0.015)
    face_x = fwd + 0.012 - 0.03 * b  # the face a little behind the forehead
    nose = tube_between(
        np.array([face_x - 0.012, 0.0, -(eye + 0.02)]),
        np.array([face_x + 0.022, 0.0, -(eye + 0.038)]),
        0.011,
        0.006,
        12,
    )
    r_n = radii.neck_m
    joint = lengths_m["head_neck"]
    neck_top = eye + 0.03
    neck_rings = [
        Section(neck_top, r_n, r_n, 2.0, -0.2 * r_n),
        Section(joint, r_n, r_n, 2.0, 0.0),
    ]
    neck_rings = sample_sections(neck_rings, stations_between(neck_top, joint, 0.02))
    neck = vertical_part(neck_rings, 24, 0.5 * r_n, r_n)
    return joined([skull, nose, neck])
