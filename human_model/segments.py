"""Body dimensions and segment inertial parameters scaled from stature and mass.

Lengths: de Leva (1996) reference segment lengths divided by the reference stature (male
1741 mm, female 1735 mm), times the worker's stature; landmarks that de Leva lacks (ankle,
shoulder and hip joint-centre positions) come from ``assets/data/body_proportions.csv``, each
row with its source. Head-and-neck length is what remains of the stature, so that the vertex
sits exactly at ``stature_m`` in the neutral posture.

Masses: ``m_seg = mass_pct / 100 * body_mass``; centres of mass at ``com_pct`` of the segment
length from its origin landmark; inertia about the centre of mass
``I = m_seg * (r_pct / 100 * L_seg)**2`` per principal axis (de Leva 1996, Table 4).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from types import MappingProxyType

from ._tables import as_float, read_table
from .anthropometry import Anthropometry
from .errors import DataTableError

SEGMENT_TABLE = "deleva_1996_segments.csv"
REFERENCE_TABLE = "deleva_1996_reference_subjects.csv"
PROPORTION_TABLE = "body_proportions.csv"

SEGMENT_NAMES = (
    "head",
    "upper_trunk",
    "mid_trunk",
    "lower_trunk",
    "upper_arm",
    "forearm",
    "hand",
    "thigh",
    "shank",
    "foot",
)
"""de Leva segments; limbs appear once per side in the model."""

BILATERAL = frozenset({"upper_arm", "forearm", "hand", "thigh", "shank", "foot"})


@dataclass(frozen=True)
class SegmentRow:
    """One de Leva (1996) Table 4 row, as fractions (not percent)."""

    segment: str
    """Segment name, e.g. ``"upper_arm"``."""
    length_ratio: float
    """Reference segment length / reference stature."""
    mass_fraction: float
    """Segment mass / body mass."""
    com_fraction: float
    """Centre of mass from the origin landmark, as a fraction of segment length."""
    r_sagittal: float
    """Radius of gyration about the anterior-posterior axis / segment length."""
    r_transverse: float
    """Radius of gyration about the medio-lateral axis / segment length."""
    r_longitudinal: float
    """Radius of gyration about the long axis / segment length."""


@cache
def segment_rows(sex: str) -> Mapping[str, SegmentRow]:
    """The de Leva rows for one sex, keyed by segment name.

    Raises:
        DataTableError: A segment is missing or the table is malformed.
    """
    ref = {
        r["sex"]: as_float(r, "stature_mm", REFERENCE_TABLE) for r in read_table(REFERENCE_TABLE)
    }
    if sex not in ref:
        raise DataTableError(f"{REFERENCE_TABLE} has no reference subject for sex {sex!r}")
    rows: dict[str, SegmentRow] = {}
    for r in read_table(SEGMENT_TABLE):
        if r["sex"] != sex:
            continue
        rows[r["segment"]] = SegmentRow(
            segment=r["segment"],
            length_ratio=as_float(r, "length_mm", SEGMENT_TABLE) / ref[sex],
            mass_fraction=as_float(r, "mass_pct", SEGMENT_TABLE) / 100.0,
            com_fraction=as_float(r, "com_pct_from_origin", SEGMENT_TABLE) / 100.0,
            r_sagittal=as_float(r, "r_sagittal_pct", SEGMENT_TABLE) / 100.0,
            r_transverse=as_float(r, "r_transverse_pct", SEGMENT_TABLE) / 100.0,
            r_longitudinal=as_float(r, "r_longitudinal_pct", SEGMENT_TABLE) / 100.0,
        )
    missing = set(SEGMENT_NAMES) - set(rows)
    if missing:
        raise DataTableError(f"{SEGMENT_TABLE} lacks segments {sorted(missing)} for sex {sex!r}")
    return MappingProxyType(rows)


@cache
def _proportions(sex: str) -> Mapping[str, float]:
    out = {
        r["quantity"]: as_float(r, "fraction_of_stature", PROPORTION_TABLE)
        for r in read_table(PROPORTION_TABLE)
        if r["sex"] == sex
    }
    if not out:
        raise DataTableError(f"{PROPORTION_TABLE} has no rows for sex {sex!r}")
    return MappingProxyType(out)


@dataclass(frozen=True)
class BodyDimensions:
    """Named body dimensions in metres, the symbols of the skeleton tables.

    Keys include the de Leva segment lengths (``upper_arm``, ``thigh``, ...), landmark heights
    and widths (``ankle_height``, ``shoulder_half_width``, ...) and derived distances
    (``hip_height``, ``shoulder_above_hip``, ``head_neck``, ...).
    """

    stature_m: float
    """Standing height the dimensions were scaled to, metres."""
    lengths_m: Mapping[str, float]
    """Symbol to length, metres."""

    @classmethod
    def from_anthropometry(cls, anthropometry: Anthropometry) -> BodyDimensions:
        """Scale every dimension from stature, ``L = ratio * stature_m``."""
        h = anthropometry.stature_m
        seg = segment_rows(anthropometry.sex)
        prop = _proportions(anthropometry.sex)
        d: dict[str, float] = {name: row.length_ratio * h for name, row in seg.items()}
        d["foot_length"] = d.pop("foot")
        d["head_cerv"] = d.pop("head")
        for name in (
            "ankle_height",
            "shoulder_half_width",
            "hip_half_width",
            "foot_width",
            "heel_behind_ankle",
            "eye_forward",
        ):
            d[name] = prop[name] * h
        d["hip_height"] = d["ankle_height"] + d["shank"] + d["thigh"]
        d["thorax_top_above_hip"] = d["lower_trunk"] + d["mid_trunk"] + d["upper_trunk"]
        d["head_neck"] = h - d["hip_height"] - d["thorax_top_above_hip"]
        d["shoulder_above_hip"] = prop["shoulder_height"] * h - d["hip_height"]
        d["toe_ahead_of_ankle"] = d["foot_length"] - d["heel_behind_ankle"]
        d["eye_above_neck"] = d["head_neck"] - prop["eye_below_vertex"] * h
        for name, value in d.items():
            if value <= 0.0:
                raise DataTableError(f"body dimension {name} came out non-positive ({value} m)")
        return cls(stature_m=h, lengths_m=MappingProxyType(d))
