"""Parameter tables (CSV with source and confidence columns) and the documented defaults.

Files live in the top-level ``assets/data`` directory shipped with the wheel:
``fatigue_parameters.csv`` (model parameters) and ``ansur2_population.csv`` (ANSUR II, shared
with the human model).
Every row carries a ``source`` and a ``confidence`` tag (P/S/C/D/U as in biomech-data.md, or
``paper`` / ``assumption``), so a user interface can show which numbers are assumptions.
"""

from __future__ import annotations

import csv
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

from .errors import UnknownParameterError

DATA_DIR = Path(__file__).resolve().parent.parent / "assets" / "data"
FATIGUE_PARAMETERS_CSV = DATA_DIR / "fatigue_parameters.csv"
ANTHROPOMETRY_CSV = DATA_DIR / "ansur2_population.csv"


class Parameter(NamedTuple):
    """One row of ``fatigue_parameters.csv``."""

    model: str
    joint: str
    parameter: str
    value: float
    sd: float | None
    unit: str
    source: str
    confidence: str
    note: str

    @property
    def is_assumption(self) -> bool:
        """True when the value is a project assumption rather than a published figure."""
        return self.confidence == "assumption"


class AnthropometryRow(NamedTuple):
    """One ANSUR II row (stature in mm, mass in kg)."""

    population: str
    variable: str
    mean: float
    sd: float
    unit: str
    source: str
    confidence: str


def _opt_float(text: str) -> float | None:
    return float(text) if text.strip() else None


@lru_cache(maxsize=1)
def load_parameters() -> tuple[Parameter, ...]:
    """Read every row of ``fatigue_parameters.csv``."""
    with FATIGUE_PARAMETERS_CSV.open(newline="", encoding="utf-8") as fh:
        return tuple(
            Parameter(
                model=row["model"],
                joint=row["joint"],
                parameter=row["parameter"],
                value=float(row["value"]),
                sd=_opt_float(row["sd"]),
                unit=row["unit"],
                source=row["source"],
                confidence=row["confidence"],
                note=row["note"],
            )
            for row in csv.DictReader(fh)
        )


def get_parameter(model: str, joint: str, parameter: str) -> Parameter:
    """Look up one parameter row.

    Raises:
        UnknownParameterError: With the available choices, if no row matches.
    """
    for row in load_parameters():
        if (row.model, row.joint, row.parameter) == (model, joint, parameter):
            return row
    choices = sorted({f"{r.model}/{r.joint}/{r.parameter}" for r in load_parameters()})
    raise UnknownParameterError(
        f"no fatigue parameter {model}/{joint}/{parameter} in {FATIGUE_PARAMETERS_CSV.name}; "
        f"available: {', '.join(choices)}"
    )


@lru_cache(maxsize=1)
def load_anthropometry() -> tuple[AnthropometryRow, ...]:
    """ANSUR II stature (mm) and mass (kg) per sex, from ``ansur2_population.csv``.

    The table is shared with the human model (which reads stature in metres); populations are
    named ``ansur2_<sex>`` here and stature is converted to millimetres.
    """
    rows = []
    with ANTHROPOMETRY_CSV.open(newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            scale = 1000.0 if row["unit"] == "m" else 1.0
            rows.append(
                AnthropometryRow(
                    population=f"ansur2_{row['sex']}",
                    variable=row["variable"],
                    mean=float(row["mean"]) * scale,
                    sd=float(row["sd"]) * scale,
                    unit="mm" if row["unit"] == "m" else row["unit"],
                    source=row["source"],
                    confidence=row["confidence"],
                )
            )
    return tuple(rows)


def get_anthropometry(population: str, variable: str) -> AnthropometryRow:
    """Look up one anthropometry row (e.g. ``("ansur2_male", "stature")``).

    Raises:
        UnknownParameterError: With the available choices, if no row matches.
    """
    for row in load_anthropometry():
        if (row.population, row.variable) == (population, variable):
            return row
    choices = sorted({f"{r.population}/{r.variable}" for r in load_anthropometry()})
    raise UnknownParameterError(
        f"no anthropometry row {population}/{variable}; available: {', '.join(choices)}"
    )


RECOVERY_RATE_DEFAULT: Parameter = get_parameter("ma", "all", "recovery_rate_R")
"""The default recovery rate row (an **assumption**: fitted to Ma et al. 2010 Table 2)."""

DEFAULT_R_PER_MIN: float = RECOVERY_RATE_DEFAULT.value
"""Default Ma-model recovery rate R, 1/min. Assumption; see ``RECOVERY_RATE_DEFAULT.source``."""

SHOULDER_M_THEORETICAL: Parameter = get_parameter("ma", "shoulder", "fatigue_resistance_m")
"""Shoulder fatigue resistance m (min), mean 0.7562, SD 0.4347 (the paper's theoretical value)."""

SHOULDER_M_INDUSTRIAL: Parameter = get_parameter(
    "ma", "shoulder", "fatigue_resistance_m_industrial"
)
"""Shoulder fatigue resistance m (min) measured on industrial workers: mean 1.32, SD 0.62."""

SHOULDER_STRENGTH_CV: float = get_parameter("ma", "shoulder", "strength_cv").value
"""σ/S of shoulder strength implied by Ma et al. 2010 Table 1 (derived)."""
