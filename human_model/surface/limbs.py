"""Thigh, shank, upper arm and forearm: tubes from joint centre to joint centre.

Stations as fractions of the segment length ``L`` below its proximal joint (zero posture):

- thigh: upper-thigh girth at the hip joint and at the gluteal furrow (hip height minus crotch
  height), 0.93 of it at ``L/2``, the lower-thigh girth at ``0.85 L``, the knee at ``L``;
- shank: the knee, the calf girth at ``0.3 L`` (its centre 0.15 half-depth behind the bone), the
  ankle girth at ``0.85 L`` and ``L``;
- upper arm: the deltoid ball at the shoulder joint, 0.9 of it at ``0.18 L``, the arm at
  ``0.55 L``, the elbow at ``L``; forearm: the elbow, its greatest girth at ``0.28 L``, the wrist.

Every end at a joint is closed by a cap as deep as the section is wide: a ball centred on the
joint centre, so the two neighbours overlap in every joint angle (the sections are round there);
the lower segment's ball is 0.95 of the upper one's, inside it.
"""

from __future__ import annotations

from collections.abc import Mapping

import trimesh

from ..body_shape import BodyShape
from .girths import LimbRadii
from .loft import sample_sections, stations_between
from .parts import joined, vertical_part
from .sections import Section

N_AROUND = 24
SPACING_M = 0.026
CHILD_INSET = 0.95
"""The shank's ball at the knee and the forearm's at the elbow, as a fraction of the upper
segment's ball there: two equal balls on one centre would flicker (z-fighting)."""


def _tube(stations: list[Section], length_m: float, cap_top_m: float, cap_bottom_m: float):
    rings = sample_sections(stations, stations_between(0.0, length_m, SPACING_M))
    return joined([vertical_part(rings, N_AROUND, cap_top_m, cap_bottom_m)])


def _round(s_m: float, r_m: float) -> Section:
    return Section(s_m, r_m, r_m)


def _oval(s_m: float, ab_m: tuple[float, float], centre_u_m: float = 0.0) -> Section:
    return Section(s_m, ab_m[0], ab_m[1], 2.0, centre_u_m)


def thigh_mesh(shape: BodyShape, lengths_m: Mapping[str, float], r: LimbRadii) -> trimesh.Trimesh:
    """The thigh, hip joint centre (frame origin) to the knee at ``z = -thigh``."""
    length = lengths_m["thigh"]
    furrow = min(max(lengths_m["hip_height"] - shape.crotch_height_m, 0.08 * length), 0.3 * length)
    top = r.thigh_top_m
    stations = [
        _oval(0.0, top, -0.05 * top[1]),
        _oval(furrow, top, -0.05 * top[1]),
        _oval(0.5 * length, r.thigh_m),
        _round(0.85 * length, r.lower_thigh_m),
        _round(length, r.knee_m),
    ]
    return _tube(stations, length, max(top), r.knee_m)


def shank_mesh(lengths_m: Mapping[str, float], r: LimbRadii) -> trimesh.Trimesh:
    """The shank, knee joint centre (frame origin) to the ankle at ``z = -shank``."""
    length = lengths_m["shank"]
    stations = [
        _round(0.0, CHILD_INSET * r.knee_m),
        _oval(0.3 * length, r.calf_m, -0.15 * r.calf_m[1]),
        _round(0.85 * length, r.ankle_m),
        _round(length, r.ankle_m),
    ]
    return _tube(stations, length, CHILD_INSET * r.knee_m, r.ankle_m)


def upper_arm_mesh(lengths_m: Mapping[str, float], r: LimbRadii) -> trimesh.Trimesh:
    """The upper arm, shoulder joint centre (frame origin) to the elbow at ``z = -upper_arm``."""
    length = lengths_m["upper_arm"]
    stations = [
        _round(0.0, r.deltoid_m),
        _round(0.18 * length, 0.9 * r.deltoid_m),
        _round(0.55 * length, r.upper_arm_m),
        _round(length, r.elbow_m),
    ]
    return _tube(stations, length, r.deltoid_m, r.elbow_m)


def forearm_mesh(lengths_m: Mapping[str, float], r: LimbRadii) -> trimesh.Trimesh:
    """The forearm, elbow joint centre (frame origin) to the wrist at ``z = -forearm``.

    At the wrist the broad axis runs along ``x`` (thumb forward, palm facing the body's midline
    in the zero posture).
    """
    length = lengths_m["forearm"]
    across, through = r.wrist_m
    stations = [
        _round(0.0, CHILD_INSET * r.elbow_m),
        _round(0.28 * length, r.forearm_m),
        Section(length, through, across),
    ]
    return _tube(stations, length, CHILD_INSET * r.elbow_m, 0.6 * through)
