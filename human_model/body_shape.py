"""A worker's body dimensions (girths, breadths, landmark heights) from ANSUR II regressions.

For a worker's sex, stature ``H`` (m) and mass ``M`` (kg) every dimension is the ANSUR II
least-squares fit (:mod:`human_model.body_dimension_table`)::

    y = b0 + b_H * H + b_M * M

Outside the sample the linear fit can run to absurd or negative values (a 2.3 m, 30 kg worker
is allowed by the schema), so each value is then kept within a display guard band around the
stature-scaled mean::

    y = clip(y, GUARD_LOW * ybar * H / Hbar, GUARD_HIGH * ybar * H / Hbar)

with ``ybar`` the sex's sample mean of the dimension and ``Hbar`` its mean stature. Inside the
sample's range the band never binds. These dimensions shape the display surface only; the
inertial properties stay de Leva's.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .anthropometry import Anthropometry, population_stats
from .body_dimension_table import BodyDimensionTableError, body_dimension_regressions

GUARD_LOW = 0.55
"""Lowest value, as a fraction of the stature-scaled sample mean (display guard)."""
GUARD_HIGH = 2.6
"""Highest value, as a multiple of the stature-scaled sample mean (display guard)."""


@dataclass(frozen=True)
class BodyShape:
    """Body dimensions of one worker, metres (ANSUR II definitions; all fitted, see module).

    Example:
        >>> shape = BodyShape.from_anthropometry(Anthropometry(sex="male", stature_m=1.75, mass_kg=85.0))
        >>> round(shape.chest_circumference_m, 2)
        1.06
    """

    sex: str
    """``"male"`` or ``"female"``."""
    stature_m: float
    """Stature the dimensions were fitted for, metres."""
    mass_kg: float
    """Body mass the dimensions were fitted for, kilograms."""
    chest_circumference_m: float
    """Chest girth at the nipples, under the arms (ANSUR II ``chestcircumference``)."""
    chest_breadth_m: float
    """Chest breadth at the nipples (ANSUR II ``chestbreadth``)."""
    chest_depth_m: float
    """Chest depth at the nipples (ANSUR II ``chestdepth``)."""
    chest_height_m: float
    """Height of the chest (nipple) level above the floor (ANSUR II ``chestheight``)."""
    waist_circumference_m: float
    """Waist girth at the omphalion (ANSUR II ``waistcircumference``)."""
    waist_breadth_m: float
    """Waist breadth at the omphalion (ANSUR II ``waistbreadth``)."""
    waist_depth_m: float
    """Waist depth at the omphalion (ANSUR II ``waistdepth``)."""
    waist_height_m: float
    """Height of the omphalion above the floor (ANSUR II ``waistheightomphalion``)."""
    hip_circumference_m: float
    """Hip girth at the buttocks' greatest protrusion (ANSUR II ``buttockcircumference``)."""
    hip_breadth_m: float
    """Hip breadth at the buttocks, standing (ANSUR II ``hipbreadth``)."""
    buttock_depth_m: float
    """Hip depth at the buttocks (ANSUR II ``buttockdepth``)."""
    buttock_height_m: float
    """Height of the buttocks' greatest protrusion (ANSUR II ``buttockheight``)."""
    crotch_height_m: float
    """Height of the crotch above the floor (ANSUR II ``crotchheight``)."""
    thigh_circumference_m: float
    """Thigh girth at the gluteal furrow (ANSUR II ``thighcircumference``)."""
    lower_thigh_circumference_m: float
    """Thigh girth just above the knee (ANSUR II ``lowerthighcircumference``)."""
    calf_circumference_m: float
    """Greatest calf girth (ANSUR II ``calfcircumference``)."""
    ankle_circumference_m: float
    """Least girth above the malleoli (ANSUR II ``anklecircumference``)."""
    upper_arm_circumference_m: float
    """Biceps girth, flexed (ANSUR II ``bicepscircumferenceflexed``)."""
    forearm_circumference_m: float
    """Greatest forearm girth, flexed (ANSUR II ``forearmcircumferenceflexed``)."""
    wrist_circumference_m: float
    """Wrist girth at the styloid processes (ANSUR II ``wristcircumference``)."""
    neck_circumference_m: float
    """Neck girth below the larynx (ANSUR II ``neckcircumference``)."""
    biacromial_breadth_m: float
    """Distance between the acromion tips (ANSUR II ``biacromialbreadth``)."""
    bideltoid_breadth_m: float
    """Breadth across the deltoids (ANSUR II ``bideltoidbreadth``)."""
    head_length_m: float
    """Glabella to the back of the head (ANSUR II ``headlength``)."""
    head_breadth_m: float
    """Greatest head breadth above the ears (ANSUR II ``headbreadth``)."""
    menton_sellion_length_m: float
    """Chin (menton) to the nasal root (sellion) (ANSUR II ``mentonsellionlength``)."""
    hand_length_m: float
    """Wrist crease to the tip of the middle finger (ANSUR II ``handlength``)."""
    hand_breadth_m: float
    """Breadth across the metacarpal heads (ANSUR II ``handbreadth``)."""
    foot_length_m: float
    """Heel to the tip of the longest toe (ANSUR II ``footlength``)."""
    foot_breadth_m: float
    """Greatest foot breadth (ANSUR II ``footbreadthhorizontal``)."""
    heel_breadth_m: float
    """Heel breadth (ANSUR II ``heelbreadth``)."""

    @classmethod
    def from_anthropometry(cls, anthropometry: Anthropometry) -> BodyShape:
        """Every dimension from the regressions at the worker's stature and mass (guarded).

        Raises:
            BodyDimensionTableError: The table lacks a dimension for the worker's sex.
        """
        sex, h, m = anthropometry.sex, anthropometry.stature_m, anthropometry.mass_kg
        mean_stature_m = population_stats("stature", sex)[0]
        table = body_dimension_regressions()
        values: dict[str, float] = {}
        for name in dimension_names():
            reg = table.get((sex, name))
            if reg is None:
                raise BodyDimensionTableError(
                    f"ansur2_body_dimensions.csv has no row for {name!r} and sex {sex!r}"
                )
            scaled_mean = reg.mean_m * h / mean_stature_m
            fitted = reg.predict_m(h, m)
            values[f"{name}_m"] = min(
                max(fitted, GUARD_LOW * scaled_mean), GUARD_HIGH * scaled_mean
            )
        return cls(sex=sex, stature_m=h, mass_kg=m, **values)


def dimension_names() -> tuple[str, ...]:
    """The table dimensions a :class:`BodyShape` holds (its fields without ``_m``)."""
    return tuple(
        f.name[:-2]
        for f in dataclasses.fields(BodyShape)
        if f.name.endswith("_m") and f.name != "stature_m"
    )
