"""The ANSUR II body-dimension regressions of ``assets/data/ansur2_body_dimensions.csv``.

Each row holds, for one sex and one dimension (a girth, breadth, depth, length or landmark
height, metres), the sample mean and SD and the least-squares fit on stature and mass::

    y = intercept_m + per_stature_m_per_m * stature_m + per_mass_m_per_kg * mass_kg

(derived by :mod:`human_model._ansur_derivation`; residual SD and R^2 kept for reference).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from types import MappingProxyType

from ._tables import read_table
from .errors import DataTableError

BODY_DIMENSION_TABLE = "ansur2_body_dimensions.csv"
SEXES = ("male", "female")
NUMERIC_COLUMNS = (
    "mean_m",
    "sd_m",
    "intercept_m",
    "per_stature_m_per_m",
    "per_mass_m_per_kg",
    "residual_sd_m",
    "r_squared",
)
"""The table's numeric columns, metres (or 1 for ``r_squared``), in file order."""
COLUMNS = (
    "dimension",
    "sex",
    "ansur_variable",
    "n",
    *NUMERIC_COLUMNS,
    "description",
    "source",
    "confidence",
)
"""Every column of the table, in file order (the derivation writes them)."""


class BodyDimensionTableError(DataTableError):
    """A row of the body-dimension table is malformed (names the line, the column, the rule)."""


@dataclass(frozen=True)
class DimensionRegression:
    """One ANSUR II dimension for one sex: population figures and the fit on stature and mass."""

    dimension: str
    """Table name, e.g. ``"chest_circumference"``."""
    sex: str
    """``"male"`` or ``"female"``."""
    mean_m: float
    """Sample mean, metres."""
    sd_m: float
    """Sample SD, metres."""
    intercept_m: float
    """Fit intercept, metres."""
    per_stature_m_per_m: float
    """Fit coefficient of stature, metres per metre."""
    per_mass_m_per_kg: float
    """Fit coefficient of body mass, metres per kilogram."""
    residual_sd_m: float
    """SD of the fit's residuals, metres."""
    r_squared: float
    """Share of the variance the fit explains."""

    def predict_m(self, stature_m: float, mass_kg: float) -> float:
        """The fitted value, ``b0 + b_H * stature_m + b_M * mass_kg``, metres."""
        return (
            self.intercept_m
            + self.per_stature_m_per_m * stature_m
            + self.per_mass_m_per_kg * mass_kg
        )


def parse_row(row: Mapping[str, str], line: int) -> DimensionRegression:
    """One CSV row as a :class:`DimensionRegression`.

    Args:
        row: The row's cells by column name.
        line: Its line number in the file (the header is line 1), for the message.

    Raises:
        BodyDimensionTableError: A cell is missing or not a finite number, the sex is unknown,
            the mean or SD is not positive, or R^2 is outside 0 to 1.
    """
    where = f"{BODY_DIMENSION_TABLE} line {line}"
    name = (row.get("dimension") or "").strip()
    sex = (row.get("sex") or "").strip()
    if not name:
        raise BodyDimensionTableError(f"{where}: the 'dimension' cell is empty")
    if sex not in SEXES:
        raise BodyDimensionTableError(f"{where} ({name}): sex must be one of {SEXES}, got {sex!r}")
    values: dict[str, float] = {}
    for column in NUMERIC_COLUMNS:
        cell = row.get(column)
        try:
            value = float(cell) if cell is not None else math.nan
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise BodyDimensionTableError(
                f"{where} ({name}, {sex}): column {column!r} must be a finite number, got {cell!r}"
            )
        values[column] = value
    for column in ("mean_m", "sd_m"):
        if values[column] <= 0.0:
            raise BodyDimensionTableError(
                f"{where} ({name}, {sex}): {column} must be positive, got {values[column]}"
            )
    if not 0.0 <= values["r_squared"] <= 1.0:
        raise BodyDimensionTableError(
            f"{where} ({name}, {sex}): r_squared must be from 0 to 1, got {values['r_squared']}"
        )
    return DimensionRegression(dimension=name, sex=sex, **values)


def parse_rows(
    rows: tuple[Mapping[str, str], ...],
) -> Mapping[tuple[str, str], DimensionRegression]:
    """Every row keyed by ``(sex, dimension)``.

    Raises:
        BodyDimensionTableError: A bad row, or the same (sex, dimension) twice.
    """
    out: dict[tuple[str, str], DimensionRegression] = {}
    for index, row in enumerate(rows):
        reg = parse_row(row, index + 2)
        key = (reg.sex, reg.dimension)
        if key in out:
            raise BodyDimensionTableError(
                f"{BODY_DIMENSION_TABLE} line {index + 2}: {reg.dimension} for {reg.sex} "
                "appears twice"
            )
        out[key] = reg
    return MappingProxyType(out)


@cache
def body_dimension_regressions() -> Mapping[tuple[str, str], DimensionRegression]:
    """The shipped table, keyed by ``(sex, dimension)`` (read once).

    Raises:
        BodyDimensionTableError: The table has a bad row.
    """
    return parse_rows(read_table(BODY_DIMENSION_TABLE))
