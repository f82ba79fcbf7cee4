"""The trunk's three segments: one continuous torso profile, cut at the spinal joints.

Stations, as heights ``h`` above the hip joint centres in the zero posture (from ANSUR II landmark
heights minus the model's hip height, ordered and kept inside the trunk):

- buttocks (``buttock_height``): hip breadth, buttock depth, hip girth (:func:`fit_section`);
- hip joints (``h = 0``): at least the hip joint centre plus the upper thigh half-width (the
  thigh's ball at the hip stays inside the pelvis);
- waist (omphalion): waist breadth, depth and girth; chest (nipples): chest breadth, depth, girth;
- shoulder joints: at least half the biacromial breadth (0.97) and the joint plus 0.35 deltoid;
- top (suprasternale, or 4.5 cm above the shoulder joints if that is higher): the neck base,
  1.8 x 1.3 neck radii.

Each segment covers its own span plus an overlap past each spinal joint of 0.6 of the local
half-depth (at least 3 cm), drawn at 0.97 of the profile so it hides inside the neighbour when
straight and fills the wedge when the spine bends; the pelvis closes at the crotch, the top with
a dome into the neck.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import trimesh

from ..body_shape import BodyShape
from .girths import LimbRadii
from .loft import sample_sections, stations_between
from .parts import joined, vertical_part
from .sections import Section, fit_section

N_AROUND = 48
SPACING_M = 0.015
OVERLAP_SCALE = 0.97


def torso_stations(
    shape: BodyShape, lengths_m: Mapping[str, float], radii: LimbRadii
) -> list[Section]:
    """The torso stations, ``s_m`` = height above the hip joint centres (zero posture)."""
    hip_h = lengths_m["hip_height"]
    lt, mt = lengths_m["lower_trunk"], lengths_m["mid_trunk"]
    top = lengths_m["thorax_top_above_hip"]
    h_sh = lengths_m["shoulder_above_hip"]
    h_top = max(top, h_sh + 0.045)  # the shoulders slope up to the neck base
    h_bu = min(max(shape.buttock_height_m - hip_h, -0.12 * lt - 0.05), -0.02)
    h_w = min(max(shape.waist_height_m - hip_h, 0.3 * lt), lt + 0.6 * mt)
    h_ch = min(max(shape.chest_height_m - hip_h, h_w + 0.06), h_sh - 0.05)
    buttock = fit_section(
        h_bu, shape.hip_breadth_m, shape.buttock_depth_m, shape.hip_circumference_m
    )
    buttock = Section(
        h_bu,
        buttock.half_width_m,
        buttock.half_depth_m,
        buttock.exponent,
        -0.12 * buttock.half_depth_m,
    )
    hip_a = max(0.98 * buttock.half_width_m, lengths_m["hip_half_width"] + radii.thigh_top_m[0])
    hips = Section(
        0.0, hip_a, 0.95 * buttock.half_depth_m, buttock.exponent, -0.08 * buttock.half_depth_m
    )
    waist = fit_section(
        h_w, shape.waist_breadth_m, shape.waist_depth_m, shape.waist_circumference_m
    )
    chest = fit_section(
        h_ch, shape.chest_breadth_m, shape.chest_depth_m, shape.chest_circumference_m
    )
    sh_a = max(
        0.97 * 0.5 * shape.biacromial_breadth_m,
        lengths_m["shoulder_half_width"] + 0.35 * radii.deltoid_m,
    )
    shoulders = Section(h_sh, sh_a, 0.85 * chest.half_depth_m, 2.6, -0.05 * chest.half_depth_m)
    neck_base = Section(h_top, 1.8 * radii.neck_m, 1.3 * radii.neck_m, 2.3, -0.15 * radii.neck_m)
    return [buttock, hips, waist, chest, shoulders, neck_base]


def _segment(
    stations: list[Section],
    origin_h: float,
    own: tuple[float, float],
    span: tuple[float, float],
    cap_bottom_m: float | None,
    cap_top_m: float | None,
) -> trimesh.Trimesh:
    lo, hi = own
    below = stations_between(span[0], lo, SPACING_M) if span[0] < lo else np.array([])
    above = stations_between(hi, span[1], SPACING_M) if span[1] > hi else np.array([])
    rings = (
        [s.scaled(OVERLAP_SCALE) for s in sample_sections(stations, above[::-1])]
        + sample_sections(stations, stations_between(hi, lo, SPACING_M))
        + [s.scaled(OVERLAP_SCALE) for s in sample_sections(stations, below[::-1])]
    )
    top, bottom = rings[0], rings[-1]
    cap_t = cap_top_m if cap_top_m is not None else 0.5 * min(top.half_width_m, top.half_depth_m)
    cap_b = (
        cap_bottom_m
        if cap_bottom_m is not None
        else 0.5 * min(bottom.half_width_m, bottom.half_depth_m)
    )
    local = [r.at(origin_h - r.s_m) for r in rings]  # s = distance below the segment origin
    return joined([vertical_part(local, N_AROUND, cap_t, cap_b)])


def trunk_meshes(
    shape: BodyShape, lengths_m: Mapping[str, float], radii: LimbRadii
) -> dict[str, trimesh.Trimesh]:
    """``lower_trunk``, ``mid_trunk`` and ``upper_trunk`` meshes in their body frames."""
    st = torso_stations(shape, lengths_m, radii)
    lt, mt = lengths_m["lower_trunk"], lengths_m["mid_trunk"]
    top = lengths_m["thorax_top_above_hip"]
    by_h = sample_sections(st, np.array([lt, lt + mt]))
    e1 = max(0.03, 0.6 * by_h[0].half_depth_m)
    e2 = max(0.03, 0.6 * by_h[1].half_depth_m)
    h_bu, h_cr = st[0].s_m, shape.crotch_height_m - lengths_m["hip_height"]
    crotch_cap = max(h_bu - h_cr, 0.02)
    return {
        "lower_trunk": _segment(st, lt, (h_bu, lt), (h_bu, lt + e1), crotch_cap, None),
        "mid_trunk": _segment(st, lt + mt, (lt, lt + mt), (lt - e1, lt + mt + e2), None, None),
        "upper_trunk": _segment(
            st, top, (lt + mt, st[-1].s_m), (lt + mt - e2, st[-1].s_m), None, 0.7 * radii.neck_m
        ),
    }
